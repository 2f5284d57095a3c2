name: affordance_n
file: affordance_n.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs
  (issue 17''s thirteenth CPU step, set N; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Weight averaging'', ''Column focus'' and ''Widening a trained net''): 17 state logits (12 active,
  5 car within 60 m) beside the 13 regressions, each regression trained only where its truth is a value,
  with the absolute loss. Set G11 (zoo:affordance_g11, width 0.5) widened to width 1.0 with its function
  kept (Net2WiderNet: channels copied, outgoing weights split with zero-sum noise), then trained 12,000
  iterations with G11''s recipe, configs/affordance_widen_200k.yaml (drv200''s 140,008 training frames,
  each also mirrored; a fresh Adam at lr 1e-4, cosine to 0, the weights'' moving average at decay 0.999,
  to_LL, to_RR, to_L, to_R''s loss terms weighted 2x); these are the averaged weights at 8,000 iterations,
  picked on val by Table 1''s mean ratio to the paper''s row (0.772 on 2,000 of drv200''s val samples;
  G11''s own run 0.816 there). By the rule written before scoring (docs/results.md ''Issue 17, thirteenth
  CPU step''): under G11''s mean ratio on drv50''s whole val (0.696 against 0.729), 0 collisions on development
  roads 0-4 (smallest gap 5.91 m) and the closed loop at 32.8x real time on one core (benchmarks/drive.py),
  so it replaced G11 as zoo:affordance on 2026-12-21 (until set P of the fourteenth step, now zoo:affordance_n). Test: 9 of 13 columns at or under the paper''s ConvNet
  (mean ratio 0.782, G11 0.808; 0.733 read with --mirror-tta); 200 km of evaluation roads 1000-1009: 0
  collisions, 0 s off road, p95 centre offset 0.062-0.153 m, smallest gap 6.65 m (road 1001; G11 5.31
  m). P''s starting weights (docs/results.md).'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_widen_200k.yaml --data drv200 --work-dir aff_N
  config: configs/affordance_widen_200k.yaml
  init_from: zoo:affordance_g11 (set G11, sha256 6d2d12d82de0...; zoo:affordance when the run started),
    widened from width 0.5 to 1.0 (widen true)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; drv50's collection on the other core
    for its first 2 minutes, nothing else after; no GPU
  iterations: 12000
  best_iteration: 8000
  minutes: 74.2
  stopped: iterations done
  best_val: 0.7721608446976245
metrics:
  split: test
  values:
    mae_angle: 0.0125
    mae_toMarking_LL: 0.2036
    mae_toMarking_ML: 0.0809
    mae_toMarking_MR: 0.0879
    mae_toMarking_RR: 0.2128
    mae_dist_LL: 4.1351
    mae_dist_MM: 2.971
    mae_dist_RR: 3.8252
    mae_toMarking_L: 0.4003
    mae_toMarking_M: 0.2111
    mae_toMarking_R: 0.336
    mae_dist_L: 6.9975
    mae_dist_R: 6.8576
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.153
    drive_min_gap_m: 6.65
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_N/best.pt --data drv50 --split test --out eval_aff_N_test; OMP_NUM_THREADS=1
    drive --perception convnet --checkpoint aff_N/best.pt --km 20 --seeds 1000-1004 --out ev_aff_N_a/drive.json
    (and 1005-1009 into ev_aff_N_b, beside it)
code: main d7c8936 (configs/affordance_widen_200k.yaml as committed there, its init_from then zoo:affordance
  = G11)
size_bytes: 1702007
sha256: de88285998feb02e133bedacefcf89669f2735fd7176654475eebbd042d9f597
