name: affordance_p
file: affordance_p.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs
  (issue 17''s fourteenth CPU step, set P; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Weight averaging'', ''Column focus'' and ''Widening a trained net''): 17 state logits (12 active,
  5 car within 60 m) beside the 13 regressions, each regression trained only where its truth is a value,
  with the absolute loss. Set N (zoo:affordance_n) trained 6,000 iterations more with its recipe unchanged,
  configs/affordance_gate_200k_control.yaml (drv200''s 140,008 training frames, each also mirrored; a
  fresh Adam at lr 1e-4, cosine to 0, the weights'' moving average at decay 0.999, to_LL, to_RR, to_L,
  to_R''s loss terms weighted 2x): the control arm of the state-gate experiment, whose other arm (the
  logits'' cross-entropy weighted 5x) did worse. These are the averaged weights at 5,000 iterations, picked
  on val by Table 1''s mean ratio to the paper''s row (0.771 on 2,000 of drv200''s val samples; N 0.772
  there). By the rule written before scoring (docs/results.md ''Issue 17, fourteenth CPU step''): the
  lowest mean ratio on drv50''s whole val of N, P and the other arm (0.684; N 0.696, the other arm 0.712)
  and 0 collisions on development roads 0-4 (smallest gap 9.09 m); N''s architecture, so N''s closed-loop
  speed (32.8x real time on one core, benchmarks/drive.py). It replaced N as zoo:affordance on 2026-12-21 (until set R of the
  fifteenth step, now zoo:affordance_p).
  Test: 9 of 13 columns at or under the paper''s ConvNet (mean ratio 0.766, N 0.782; 0.724 read with --mirror-tta);
  200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset 0.082-0.144 m, smallest
  gap 4.96 m (road 1009, a late read of a car cutting in 16 m ahead; N 6.65 m, gt 8.48 m). R''s starting weights (docs/results.md).'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_gate_200k_control.yaml --data drv200 --work-dir
    aff_P
  config: configs/affordance_gate_200k_control.yaml
  init_from: zoo:affordance_n (set N, sha256 de88285998fe...; zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; the other arm (aff_Q) trained on the
    other core beside it; no GPU
  iterations: 6000
  best_iteration: 5000
  minutes: 30.5
  stopped: iterations done
  best_val: 0.7706451318946063
metrics:
  split: test
  values:
    mae_angle: 0.0124
    mae_toMarking_LL: 0.2047
    mae_toMarking_ML: 0.0797
    mae_toMarking_MR: 0.088
    mae_toMarking_RR: 0.2106
    mae_dist_LL: 4.0732
    mae_dist_MM: 2.9184
    mae_dist_RR: 3.8472
    mae_toMarking_L: 0.3884
    mae_toMarking_M: 0.2064
    mae_toMarking_R: 0.3193
    mae_dist_L: 6.7298
    mae_dist_R: 6.8282
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.144
    drive_min_gap_m: 4.96
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_P/best.pt --data drv50 --split test --out eval_aff_P_test; OMP_NUM_THREADS=1
    drive --perception convnet --checkpoint aff_P/best.pt --km 20 --seeds 1000-1004 --out ev_aff_P_a/drive.json
    (and 1005-1009 into ev_aff_P_b, beside it)
code: main 3f0d67c (configs/affordance_gate_200k_control.yaml as committed there, its init_from then zoo:affordance
  = N)
size_bytes: 1702007
sha256: b53ccacf525e429f05e98a4a22524031e50a0377f9dea8b61cf09ba920e5a4df
