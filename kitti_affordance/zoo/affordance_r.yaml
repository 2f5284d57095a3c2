name: affordance_r
file: affordance_r.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs
  (issue 17''s fifteenth CPU step, set R; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Weight averaging'', ''Column focus'' and ''Widening a trained net''): 17 state logits (12 active,
  5 car within 60 m) beside the 13 regressions, each regression trained only where its truth is a value,
  with the absolute loss. Set P (zoo:affordance_p) trained 6,000 iterations more with its recipe but to_LL,
  to_RR, to_L and to_R''s loss terms (their regressions and the logits deciding their state) weighted
  4x, not 2x, configs/affordance_width1_focus4.yaml (drv200''s 140,008 training frames, each also mirrored;
  a fresh Adam at lr 1e-4, cosine to 0, the weights'' moving average at decay 0.999). These are the averaged
  weights at 5,000 iterations, picked on val by Table 1''s mean ratio to the paper''s row (0.762 on 2,000
  of drv200''s val samples; P 0.771 there). By the rule written before scoring (docs/results.md ''Issue
  17, fifteenth CPU step''): the lowest mean ratio on drv50''s whole val of P, R and the unweighted arm
  (0.669; P 0.684, the other arm 0.679) and 0 collisions on development roads 0-4 (smallest gap 7.17 m);
  N''s architecture, so N''s closed-loop speed (32.8x real time on one core, benchmarks/drive.py). It
  replaced P as zoo:affordance on 2026-12-21 (until the sixteenth step''s average of two nets, now
  zoo:affordance_r). Test: 9 of 13 columns at or under the paper''s ConvNet (mean
  ratio 0.757, P 0.766; 0.716 read with --mirror-tta); 200 km of evaluation roads 1000-1009: 0 collisions,
  0 s off road, p95 centre offset 0.088-0.135 m, smallest gap 4.31 m (road 1001; P 4.96 m, N 6.65 m, gt
  8.48 m), smallest time to contact 0.94 s (road 1000; gt 1.45 s). The starting weights of the sixteenth step''s seed runs,
  configs/affordance_width1_focus4_seed1.yaml and _seed2.yaml (docs/results.md).'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_width1_focus4.yaml --data drv200 --work-dir aff_R
  config: configs/affordance_width1_focus4.yaml
  init_from: zoo:affordance_p (set P, sha256 b53ccacf525e...; zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; the other arm (aff_P2) trained on the
    other core beside it, and P''s evaluation drives and clip for about its first 15 minutes; no GPU
  iterations: 6000
  best_iteration: 5000
  minutes: 34.4
  stopped: iterations done
  best_val: 0.7617772111545207
metrics:
  split: test
  values:
    mae_angle: 0.0127
    mae_toMarking_LL: 0.1973
    mae_toMarking_ML: 0.0793
    mae_toMarking_MR: 0.087
    mae_toMarking_RR: 0.2062
    mae_dist_LL: 4.0626
    mae_dist_MM: 2.9204
    mae_dist_RR: 3.8411
    mae_toMarking_L: 0.3814
    mae_toMarking_M: 0.2032
    mae_toMarking_R: 0.3071
    mae_dist_L: 6.8316
    mae_dist_R: 6.8068
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.135
    drive_min_gap_m: 4.31
    drive_min_ttc_s: 0.94
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_R/best.pt --data drv50 --split test --out eval_aff_R_test; OMP_NUM_THREADS=1
    drive --perception convnet --checkpoint aff_R/best.pt --km 20 --seeds 1000-1004 --out ev_aff_R_a/drive.json
    (and 1005-1009 into ev_aff_R_b, beside it)
code: main 097428e (configs/affordance_width1_focus4.yaml as committed there, its init_from then zoo:affordance
  = P)
size_bytes: 1702007
sha256: e9416cb26896f44f2412d89598b32feb1b89cf4a0659c149c3a7194f6ffaf0e1
