name: affordance_p2s2
file: affordance_p2s2.pt
kind: affordance
description: 'The output average of two light affordance ConvNets of one spec (small net, width 1.0, input_scale
  0.5, gated outputs; issue 17''s sixteenth CPU step; options beyond the paper, docs/driving.md ''Output
  averages'', ''Gated outputs'', ''Weight averaging'', ''Column focus''): both nets read every frame,
  their raw outputs (normalised regressions and state logits) are averaged and decoded once. Member 0
  is P2: set P (zoo:affordance_p) trained 6,000 iterations more with its recipe unchanged (configs/affordance_width1_continue.yaml,
  the weights'' moving average at 4,000; the fifteenth step''s unweighted arm). Member 1 is S2: set R
  (zoo:affordance_r) trained 6,000 iterations more with its own recipe under data-order seed 2 (configs/affordance_width1_focus4_seed2.yaml,
  to_LL / to_RR / to_L / to_R weighted 4x, the weights'' moving average at 2,000). Both on drv200''s 140,008
  training frames, each also mirrored; each member''s best.pt picked on val by Table 1''s mean ratio to
  the paper''s row. By the rule written before the runs (docs/results.md ''Issue 17, sixteenth CPU step''):
  S2 had the lowest whole-val ratio (0.658) but its development roads'' smallest gap (6.96 m) was under
  R''s 7.17 m; then R+S2 (0.657) missed on time to contact (0.93 s, R 1.20 s); this average, third in
  line (0.659 on drv50''s whole val; R 0.670), passed: 0 collisions, smallest gap 10.10 m, time to contact
  1.72 s. It closes the loop at 18.7x real time on one core (0.71x one net''s speed, benchmarks/drive.py).
  It replaced R as zoo:affordance on 2026-12-21 (until the eighteenth step''s T2 read with mirror TTA, now
  zoo:affordance_p2s2). Test: 9 of 13 columns at or under the paper''s ConvNet
  (mean ratio 0.752, R 0.757; 0.712 read with --mirror-tta); 200 km of evaluation roads 1000-1009: 0 collisions,
  0 s off road, p95 centre offset 0.069-0.129 m, smallest gap 5.88 m (road 1003; R 4.31 m, gt 8.48 m),
  smallest time to contact 1.72 s (road 1005; R 0.94 s, gt 1.45 s). On development roads 10-14 (the eighteenth
  step): 0 collisions, smallest gap 1.77 m, time to contact 0.63 s (road 11; gt 9.13 m, 2.17 s) (docs/results.md).'
data:
  command: collect_driving --out drv200 --frames 200000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    7 min 19 s on 2026-12-21, alone); its first 50,000 rows equal drv50's (checked), split by road
  seed: 31
  frames:
    train: 140008
    val: 20200
    test: 39792
  roads: 'train 705 roads, val 101, test 201 (1,007 episodes): collect report.json; scored on drv50''s
    9,844 test frames (its 50 test roads), as every earlier set'
training:
  command: OMP_NUM_THREADS=1 train configs/affordance_width1_continue.yaml --data drv200 --work-dir aff_P2
    (31.5 min, beside the fifteenth step's other arm); OMP_NUM_THREADS=1 train configs/affordance_width1_focus4_seed2.yaml
    --data drv200 --work-dir aff_S2 (26.0 min, beside its seed-1 sibling and, for 7.6 min, a scoring job); zoo average --out aff_P2S2
    aff_P2/best.pt aff_S2/best.pt
  config: configs/affordance_width1_continue.yaml (member 0), configs/affordance_width1_focus4_seed2.yaml
    (member 1)
  init_from: member 0 from zoo:affordance_p (set P, zoo:affordance when it started); member 1 from zoo:affordance_r
    (set R, zoo:affordance when it started)
  members: 'P2: aff_P2/best.pt, iteration 4000, sha256 46267781c260..., best val 0.7641 (2,000 of drv200''s
    val); S2: aff_S2/best.pt, iteration 2000, sha256 88a0a44d51ce..., best val 0.7618'
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread each, two runs side by side; no GPU
  iterations: P2 6,000 from P (best at 4,000), S2 6,000 from R (best at 2,000)
  minutes: 57.5
  best_iteration:
  - 4000
  - 2000
  stopped: null
  best_val:
  - 0.7641428768458586
  - 0.7617554593167176
metrics:
  split: test
  values:
    mae_angle: 0.0125
    mae_toMarking_LL: 0.1973
    mae_toMarking_ML: 0.078
    mae_toMarking_MR: 0.0854
    mae_toMarking_RR: 0.2058
    mae_dist_LL: 4.0917
    mae_dist_MM: 2.9273
    mae_dist_RR: 3.8642
    mae_toMarking_L: 0.3717
    mae_toMarking_M: 0.1992
    mae_toMarking_R: 0.3152
    mae_dist_L: 6.4764
    mae_dist_R: 6.776
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.129
    drive_min_gap_m: 5.88
    drive_min_ttc_s: 1.72
  note: 'Table 1 layout (angle rad, the rest m) on drv50''s 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor, with the controller of a44c6c1 (before
    the brake-release fix bf885aa; under it, re-driven the same day: 0 collisions, 0 s off road, p95 centre
    offset 0.147 m, smallest gap 5.84 m, time to contact 1.08 s, docs/results.md)'
  command: evaluate --affordance aff_P2S2/best.pt --data drv50 --split test --out eval_aff_P2S2_test;
    OMP_NUM_THREADS=1 drive --perception convnet --checkpoint aff_P2S2/best.pt --km 20 --seeds 1000-1004
    --out ev_aff_P2S2_a/drive.json (and 1005-1009 into ev_aff_P2S2_b, beside it)
code: main a44c6c1 (zoo average; configs/affordance_width1_focus4_seed2.yaml as committed in 33f0772,
  its init_from then zoo:affordance = R)
size_bytes: 3401995
sha256: e409deb7ec7b6bb8966bce472b8cad035520f83529aa30b45558a1eac97478ce
