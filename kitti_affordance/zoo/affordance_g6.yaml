name: affordance_g6
file: affordance_g6.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s ninth CPU step, set G6; an option beyond the paper, docs/driving.md ''Gated outputs''):
  17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each regression trained only
  where its truth is a value, with the absolute loss. Set G5 (zoo:affordance_g5) trained 3,000 iterations
  more with configs/affordance_appearance_control.yaml (a fresh Adam at lr 1e-4, cosine to 0) on drv50''s
  35,156 training frames, each also mirrored: the control run of the appearance-augmentation experiment
  (configs/affordance_appearance.yaml, which did worse on val and was not shipped). best.pt picked on
  val by Table 1''s mean ratio to the paper''s row (0.824 at 1,000 on 2,000 of drv50''s val samples).
  By the rule written before scoring (docs/results.md ''Issue 17, ninth CPU step''): the lowest mean ratio
  on drv50''s whole val among G5, G6 and the augmented run (G6 0.821, G5 0.823: a margin of 0.002, the
  rule had none), and 0 collisions on development roads 0-4 (smallest gap 5.19 m, G5 9.03 m), so it replaced
  G5 as zoo:affordance on 2026-12-21 (until later that day: set G7, the same run with the weights'' moving
  average, configs/affordance_ema.yaml, replaced it). Test: 9 of 13 columns at or under the paper''s ConvNet (mean ratio
  0.901, G5 0.897); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset
  0.099-0.182 m, smallest gap 5.58 m (G5 6.80 m). Its record: docs/results.md.'
data:
  command: collect_driving --out drv50 --frames 50000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    3 min 51 s on 2026-12-21); its rows are drv200's first 50,000 (G5's data), split by road
  seed: 31
  frames:
    train: 35156
    val: 5000
    test: 9844
  roads: 'train 177 roads, val 25, test 50 (252 episodes): collect report.json; scored on its 9,844 test
    frames'
training:
  command: OMP_NUM_THREADS=1 train configs/affordance_appearance_control.yaml --data drv50 --work-dir
    aff_N
  config: configs/affordance_appearance_control.yaml
  init_from: zoo:affordance_g5 (set G5, sha256 1abcba9f8766f7c807a8ce4160efb79e8261c4c58b79e102358c4b500fcfd209;
    zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 1 thread, beside the augmented run on the other core
    and a few minutes of unit tests; no GPU
  iterations: 3000
  best_iteration: 1000
  minutes: 22.4
  stopped: iterations done
  best_val: 0.8242677557461309
metrics:
  split: test
  values:
    mae_angle: 0.014
    mae_toMarking_LL: 0.2355
    mae_toMarking_ML: 0.0954
    mae_toMarking_MR: 0.1083
    mae_toMarking_RR: 0.2709
    mae_dist_LL: 4.2792
    mae_dist_MM: 3.3778
    mae_dist_RR: 4.2589
    mae_toMarking_L: 0.4421
    mae_toMarking_M: 0.2522
    mae_toMarking_R: 0.395
    mae_dist_L: 7.8661
    mae_dist_R: 7.6906
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.182
    drive_min_gap_m: 5.58
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_N/best.pt --data drv50 --out eval_N_test; drive --perception convnet
    --checkpoint aff_N/best.pt --km 20 --seeds 1000-1004 --out drive_N_a/drive.json (and 1005-1009 into
    drive_N_b, beside it)
code: main e034390 with driving/appearance.py and the two configs as committed in 13357a7 (the control
  run does not use the augmentation)
size_bytes: 787383
sha256: 7c95a1c811cc21153f9bc72486945daeb10b79bc8366b5ba2a5a67947da00232
