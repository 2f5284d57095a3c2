name: affordance_g7
file: affordance_g7.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s tenth CPU step, set G7; options beyond the paper, docs/driving.md ''Gated outputs'' and
  ''Weight averaging''): 17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each
  regression trained only where its truth is a value, with the absolute loss. G6''s recipe run again (set G5, zoo:affordance_g5,
  trained 3,000 iterations more on drv50''s 35,156 training frames, each also mirrored, a fresh Adam at
  lr 1e-4, cosine to 0) with the moving average of its weights (configs/affordance_ema.yaml, ema_decay
  0.999): these are the averaged weights at 2,000 iterations, picked on val by Table 1''s mean ratio to
  the paper''s row (0.817 on 2,000 of drv50''s val samples; the same run''s trained weights scored 0.821
  at best, at 1,000). By the rule written before scoring (docs/results.md ''Issue 17, tenth CPU step''):
  under G6''s whole-val mean ratio (0.806 against 0.821) and 0 collisions on development roads 0-4 (smallest
  gap 9.41 m), so it replaced G6 as zoo:affordance on 2026-12-21 (until later that day:
  set G8, its continuation on drv200 with configs/affordance_ema_200k.yaml, replaced it). Test: 9 of 13 columns at or under the
  paper''s ConvNet (mean ratio 0.896, G6 0.901); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road,
  p95 centre offset 0.109-0.207 m, smallest gap 7.17 m (G6 5.58 m). Its record: docs/results.md.'
data:
  command: collect_driving --out drv50 --frames 50000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    2 min 33 s on 2026-12-21); its rows are drv200's first 50,000 (G5's data), split by road
  seed: 31
  frames:
    train: 35156
    val: 5000
    test: 9844
  roads: 'train 177 roads, val 25, test 50 (252 episodes): collect report.json; scored on its 9,844 test
    frames'
training:
  command: OMP_NUM_THREADS=1 train configs/affordance_ema.yaml --data drv50 --work-dir aff_E
  config: configs/affordance_ema.yaml
  init_from: zoo:affordance_g5 (set G5, sha256 1abcba9f8766f7c807a8ce4160efb79e8261c4c58b79e102358c4b500fcfd209)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread, with unit tests (about 2 min) and small
    scoring scripts on the other core; no GPU
  iterations: 3000
  best_iteration: 2000
  minutes: 12.2
  stopped: iterations done
  best_val: 0.8168992049867094
metrics:
  split: test
  values:
    mae_angle: 0.0137
    mae_toMarking_LL: 0.2361
    mae_toMarking_ML: 0.0947
    mae_toMarking_MR: 0.1055
    mae_toMarking_RR: 0.2537
    mae_dist_LL: 4.4372
    mae_dist_MM: 3.414
    mae_dist_RR: 4.31
    mae_toMarking_L: 0.4445
    mae_toMarking_M: 0.2354
    mae_toMarking_R: 0.3956
    mae_dist_L: 8.1779
    mae_dist_R: 7.839
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.207
    drive_min_gap_m: 7.17
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_E/best.pt --data drv50 --out eval_E_test; OMP_NUM_THREADS=1 drive
    --perception convnet --checkpoint aff_E/best.pt --km 20 --seeds 1000-1004 --out drive_E_a/drive.json
    (and 1005-1009 into drive_E_b, beside it)
code: main 30ebc3e (the weight average as committed there); the shipped file's integer buffers (BatchNorm's
  batch counts, unused at inference) were then set to the trained weights' counts, as c87253f does in
  the loop; no float weight changed
size_bytes: 787383
sha256: e3d0050979721f45421bf76ca3a82536ebe770750ceae25c8a78a97880b0dc29
