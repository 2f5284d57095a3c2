name: affordance_g11
file: affordance_g11.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s twelfth CPU step, set G11; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Weight averaging'' and ''Column focus''): 17 state logits (12 active, 5 car within 60 m) beside the
  13 regressions, each regression trained only where its truth is a value, with the absolute loss. Set
  G10 (zoo:affordance_g10) trained 8,000 iterations more with the same recipe, configs/affordance_focus_200k_continue.yaml
  (drv200''s 140,008 training frames, each also mirrored; a fresh Adam at lr 1e-4, cosine to 0, the weights''
  moving average at decay 0.999, to_LL, to_RR, to_L, to_R''s loss terms weighted 2x); these are the averaged
  weights at 8000 iterations, picked on val by Table 1''s mean ratio to the paper''s row (0.816 on 2,000
  of drv200''s val samples). By the rule written before scoring (docs/results.md ''Issue 17, twelfth CPU
  step''): under G10''s mean ratio on drv50''s whole val (0.729 against 0.734) and 0 collisions on development
  roads 0-4 (smallest gap 5.94 m), so it replaced G10 as zoo:affordance on 2026-12-21 (until set N of the thirteenth step, now zoo:affordance_g11). Test: 9 of 13 columns
  at or under the paper''s ConvNet (mean ratio 0.808, G10 0.821; 0.767 read with --mirror-tta); 200 km
  of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset 0.101-0.158 m, smallest
  gap 5.31 m (road 1003; G10 5.27 m). Set N''s starting weights (configs/affordance_widen_200k.yaml, widened to width 1.0; docs/results.md).'
data:
  command: collect_driving --out drv200 --frames 200000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    22 min 43 s on 2026-12-21 beside drives); its first 50,000 rows equal drv50's (checked), split by
    road
  seed: 31
  frames:
    train: 140008
    val: 20200
    test: 39792
  roads: 'train 705 roads, val 101, test 201 (1,007 episodes): collect report.json; scored on drv50''s
    9,844 test frames (its 50 test roads), as every earlier set'
training:
  command: OMP_NUM_THREADS=1 train configs/affordance_focus_200k_continue.yaml --data drv200 --work-dir
    aff_W2
  config: configs/affordance_focus_200k_continue.yaml
  init_from: zoo:affordance_g10 (set G10, sha256 fe877bdb4912...; zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; the fresh-clone CI run (10 min) and scoring
    on the other core for part of the run; no GPU
  iterations: 8000
  best_iteration: 8000
  minutes: 32.2
  stopped: iterations done
  best_val: 0.8159921104715936
metrics:
  split: test
  values:
    mae_angle: 0.0129
    mae_toMarking_LL: 0.2126
    mae_toMarking_ML: 0.0845
    mae_toMarking_MR: 0.0935
    mae_toMarking_RR: 0.2254
    mae_dist_LL: 4.2975
    mae_dist_MM: 3.0828
    mae_dist_RR: 4.0382
    mae_toMarking_L: 0.3979
    mae_toMarking_M: 0.2172
    mae_toMarking_R: 0.3455
    mae_dist_L: 7.3192
    mae_dist_R: 6.9486
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.158
    drive_min_gap_m: 5.31
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_W2/best.pt --data drv50 --out eval_W2_test; OMP_NUM_THREADS=1 drive
    --perception convnet --checkpoint aff_W2/best.pt --km 20 --seeds 1000-1004 --out drive_W2_a/drive.json
    (and 1005-1009 into drive_W2_b, beside it)
code: main d04e713 (configs/affordance_focus_200k_continue.yaml as committed there, its init_from then
  zoo:affordance = G10)
size_bytes: 787511
sha256: 6d2d12d82de09e1038ea4ee16bdd403238211f7d05e0aa6637a6473b5f0531d8
