name: affordance_g5
file: affordance_g5.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s eighth CPU step, set G5; an option beyond the paper, docs/driving.md ''Gated outputs''):
  17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each regression trained only
  where its truth is a value, with the absolute loss. Set G4 (zoo:affordance_g4) trained further with
  configs/affordance_gated_l1_200k.yaml (a fresh Adam at lr 1e-4, cosine to 0 over 8,000 iterations) on
  drv200''s 140,008 training frames, each also mirrored (twice drv100''s roads; the split is by road,
  so drv50''s val and test roads stay val and test); best.pt picked on val by Table 1''s mean ratio to
  the paper''s row (0.883 at 3,000 on 2,000 of drv200''s val samples; G4 there 0.934). On drv50''s val
  mean ratio 0.823 (G4 0.830), better on 8 columns and worse on 4 (to_RR and the on-marking system); development
  roads 0-4: 0 collisions, p95 centre offset <= 0.155 m, smallest gap 9.03 m (G4 2.40 m); so it replaced
  G4 as zoo:affordance on 2026-12-21 (until later that day: set G6, its continuation on drv50 with
  configs/affordance_appearance_control.yaml, replaced it and starts from these weights). Test: 9 of 13 columns at or under the paper''s ConvNet (mean ratio
  0.897); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset 0.114-0.189
  m, smallest gap 6.80 m. Its record: docs/results.md.'
data:
  command: collect_driving --out drv200 --frames 200000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    13 min 45 s on 2026-12-21, OMP_NUM_THREADS=1); its first 50,000 frames are drv50's (collect_driving
    --out drv50 --frames 50000 --seed 31 --workers 2; labels checked equal)
  seed: 31
  frames:
    train: 140008
    val: 20200
    test: 39792
  roads: 'train 705 roads, val 101, test 201: collect report.json; scored on drv50''s 9,844 test frames
    (its 50 test roads)'
training:
  command: OMP_NUM_THREADS=2 train configs/affordance_gated_l1_200k.yaml --data drv200 --work-dir aff_g5
  config: configs/affordance_gated_l1_200k.yaml
  init_from: zoo:affordance_g4 (set G4, sha256 304a8695e972f9888b23224ec21b0a3050ea5383aa8a8301408f89aa1bdd9dcd)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU; nothing beside it but one `duplicates`
    scan of the tree in its first ten minutes (2.1-3.9 it/s, the machine's speed varied)
  iterations: 8000
  best_iteration: 3000
  minutes: 53.1
  stopped: iterations done
  best_val: 0.8832234460094722
metrics:
  split: test
  values:
    mae_angle: 0.0146
    mae_toMarking_LL: 0.2426
    mae_toMarking_ML: 0.0952
    mae_toMarking_MR: 0.1066
    mae_toMarking_RR: 0.2563
    mae_dist_LL: 4.4212
    mae_dist_MM: 3.5186
    mae_dist_RR: 4.5142
    mae_toMarking_L: 0.4584
    mae_toMarking_M: 0.2264
    mae_toMarking_R: 0.3725
    mae_dist_L: 8.1544
    mae_dist_R: 7.3972
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.189
    drive_min_gap_m: 6.8
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_g5/best.pt --data drv50 --out eval_G5_test; drive --perception convnet
    --checkpoint aff_g5/best.pt --km 20 --seeds 1000-1004 --out drive_G5_a/drive.json (and 1005-1009 into
    drive_G5_b, beside it)
code: main 938e9f5
size_bytes: 787319
sha256: 1abcba9f8766f7c807a8ce4160efb79e8261c4c58b79e102358c4b500fcfd209
