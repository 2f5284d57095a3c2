name: affordance_g10
file: affordance_g10.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s eleventh CPU step, set G10; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Weight averaging'' and ''Column focus''): 17 state logits (12 active, 5 car within 60 m) beside the
  13 regressions, each regression trained only where its truth is a value, with the absolute loss. Set
  G9 (zoo:affordance_g9) trained 12,000 iterations more on drv200''s 140,008 training frames, each also
  mirrored, with configs/affordance_focus_200k.yaml (a fresh Adam at lr 1e-4, cosine to 0, the weights''
  moving average at decay 0.999, and to_LL, to_RR, to_L, to_R''s loss terms weighted 2x); these are the
  averaged weights at 10,000 iterations, picked on val by Table 1''s mean ratio to the paper''s row (0.827
  on 2,000 of drv200''s val samples; G9 there 0.868). By the rule written before scoring (docs/results.md
  ''Issue 17, eleventh CPU step''): of two arms from G9 (the same run without the weighting: whole val
  0.742) the lower mean ratio on drv50''s whole val (0.734), under G9''s 0.778, and 0 collisions on development
  roads 0-4 (smallest gap 10.44 m), so it replaced G9 as zoo:affordance on 2026-12-21 (until later that day: set G11, its continuation with
  configs/affordance_focus_200k_continue.yaml, replaced it). Test: 9 of 13 columns
  at or under the paper''s ConvNet (mean ratio 0.821, G9 0.851, the unweighted arm 0.825; 0.783 read with
  --mirror-tta); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset 0.076-0.176
  m, smallest gap 5.27 m (road 1008, a car cutting in 37 m ahead at 69 km/h; G9 7.61 m). Its record:
  docs/results.md.'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_focus_200k.yaml --data drv200 --work-dir aff_W
  config: configs/affordance_focus_200k.yaml
  init_from: zoo:affordance_g9 (set G9, sha256 30750fd85ab7...; zoo:affordance when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; the unweighted arm (aff_E4) trained on
    the other core for all of the run; no GPU
  iterations: 12000
  best_iteration: 10000
  minutes: 55.1
  stopped: iterations done
  best_val: 0.8268908314781661
metrics:
  split: test
  values:
    mae_angle: 0.0131
    mae_toMarking_LL: 0.2159
    mae_toMarking_ML: 0.0861
    mae_toMarking_MR: 0.0959
    mae_toMarking_RR: 0.2312
    mae_dist_LL: 4.3041
    mae_dist_MM: 3.1508
    mae_dist_RR: 4.0592
    mae_toMarking_L: 0.4021
    mae_toMarking_M: 0.2195
    mae_toMarking_R: 0.3537
    mae_dist_L: 7.3682
    mae_dist_R: 7.0679
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.176
    drive_min_gap_m: 5.27
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_W/best.pt --data drv50 --out eval_W_test; OMP_NUM_THREADS=1 drive
    --perception convnet --checkpoint aff_W/best.pt --km 20 --seeds 1000-1004 --out drive_W_a/drive.json
    (and 1005-1009 into drive_W_b, beside it)
code: main 9a22429 (configs/affordance_focus_200k.yaml as committed there, its init_from then zoo:affordance
  = G9)
size_bytes: 787511
sha256: fe877bdb49120fdf769460cce51e28125eb406c7f82c0e462d74cddcdf62ae8b
