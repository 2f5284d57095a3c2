name: affordance_g9
file: affordance_g9.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s tenth CPU step, set G9; options beyond the paper, docs/driving.md ''Gated outputs'' and
  ''Weight averaging''): 17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each
  regression trained only where its truth is a value, with the absolute loss. Set G8 (zoo:affordance_g8)
  trained 8,000 iterations more with the same recipe, configs/affordance_ema_200k_continue.yaml (a fresh
  Adam at lr 1e-4, cosine to 0, the weights'' moving average at decay 0.999), on drv200''s 140,008 training
  frames, each also mirrored (705 roads; drv50''s val and test roads stay val and test); these are the
  averaged weights at 5,000 iterations, picked on val by Table 1''s mean ratio to the paper''s row (0.868
  on 2,000 of drv200''s val samples; G8 there 0.879). By the rule written before scoring (docs/results.md
  ''Issue 17, tenth CPU step''): under G8''s mean ratio on drv50''s whole val (0.778 against 0.791) and
  0 collisions on development roads 0-4 (smallest gap 9.33 m), so it replaced G8 as zoo:affordance on
  2026-12-21 (until the next session that day: set G10, its continuation with configs/affordance_focus_200k.yaml,
  replaced it). Test: 9 of 13 columns at or under the paper''s ConvNet (mean ratio 0.851, G8 0.869; 0.815
  read with --mirror-tta); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre
  offset 0.076-0.174 m, smallest gap 7.61 m (G8 5.39 m). Its record: docs/results.md.'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_ema_200k_continue.yaml --data drv200 --work-dir
    aff_E3
  config: configs/affordance_ema_200k_continue.yaml
  init_from: zoo:affordance_g8 (set G8, sha256 cfab3b5519b0...; zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; unit tests (4 min) and the fresh-clone
    CI run (7 min) on the other core for part of the run; no GPU
  iterations: 8000
  best_iteration: 5000
  minutes: 30.9
  stopped: iterations done
  best_val: 0.867864137684588
metrics:
  split: test
  values:
    mae_angle: 0.0132
    mae_toMarking_LL: 0.2283
    mae_toMarking_ML: 0.0892
    mae_toMarking_MR: 0.0986
    mae_toMarking_RR: 0.2424
    mae_dist_LL: 4.4019
    mae_dist_MM: 3.2035
    mae_dist_RR: 4.1607
    mae_toMarking_L: 0.419
    mae_toMarking_M: 0.2245
    mae_toMarking_R: 0.3729
    mae_dist_L: 7.5038
    mae_dist_R: 7.34
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.174
    drive_min_gap_m: 7.61
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_E3/best.pt --data drv50 --out eval_E3_test; OMP_NUM_THREADS=1 drive
    --perception convnet --checkpoint aff_E3/best.pt --km 20 --seeds 1000-1004 --out drive_E3_a/drive.json
    (and 1005-1009 into drive_E3_b, beside it)
code: main 0e8b23b (configs/affordance_ema_200k_continue.yaml as committed there, its init_from then zoo:affordance
  = G8)
size_bytes: 787383
sha256: 30750fd85ab7c385d8b64c932691d30a374c98e1c3389fb58d8f83cdb7c25330
