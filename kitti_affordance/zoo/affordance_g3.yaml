name: affordance_g3
file: affordance_g3.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s sixth CPU step, set G3; an option beyond the paper, docs/driving.md ''Gated outputs''):
  17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each regression trained only
  where its truth is a value, with the absolute loss (configs/affordance_gated_l1_finetune.yaml). Set
  E (zoo:affordance_e) fine-tuned on drv100''s 70,339 training frames, each also mirrored (140,678 samples;
  drv100''s first 252 roads are drv50''s, so drv50''s val and test roads stay val and test), 8,000 iterations
  of 64 with a fresh Adam (lr 3e-4, cosine to 0); best.pt picked on val by Table 1''s mean ratio to the
  paper''s row (0.898 at 7,000 on 2,000 of drv100''s val samples). On drv50''s val it is under G (the
  Euclidean gated run) and E on all 13 columns, so it replaced E as zoo:affordance on 2026-12-19; replaced
  the same day by G4 (its continuation, configs/affordance_gated_l1_continue.yaml) and kept as G4''s starting
  weights. Test: 8 of 13 columns at or under the paper''s ConvNet (mean ratio 0.981); 200 km of evaluation
  roads 1000-1009: 0 collisions, 0 s off road, p95 centre offset 0.108-0.227 m. Its record: docs/results.md.'
data:
  command: collect_driving --out drv100 --frames 100000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    221.8 s on 2026-12-18 with a test run beside it); its first 50,000 frames are drv50's (collect_driving
    --out drv50 --frames 50000 --seed 31 --workers 2)
  seed: 31
  frames:
    train: 70339
    val: 10000
    test: 19661
  roads: 'train 352 roads, val 50, test 100: collect report.json; scored on drv50''s 9,844 test frames
    (its 50 test roads, 4 ... 249)'
training:
  command: OMP_NUM_THREADS=2 train configs/affordance_gated_l1_finetune.yaml --data drv100 --work-dir
    aff_g3
  config: configs/affordance_gated_l1_finetune.yaml
  init_from: zoo:affordance_e (set E, sha256 7acba70d0abb8de46057ac11580eeb59a28d331f02f9bf4fc496d16eaf9799fa)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU; four closed-loop drives of another
    net ran beside its first 8 minutes (23:58-00:22 UTC)
  iterations: 8000
  best_iteration: 7000
  minutes: 24.0
  stopped: iterations done
  best_val: 0.8975974389166923
metrics:
  split: test
  values:
    mae_angle: 0.0148
    mae_toMarking_LL: 0.2497
    mae_toMarking_ML: 0.1044
    mae_toMarking_MR: 0.1153
    mae_toMarking_RR: 0.2733
    mae_dist_LL: 4.7021
    mae_dist_MM: 3.6534
    mae_dist_RR: 4.5919
    mae_toMarking_L: 0.4939
    mae_toMarking_M: 0.2711
    mae_toMarking_R: 0.4335
    mae_dist_L: 9.5231
    mae_dist_R: 8.7443
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.227
    drive_min_gap_m: 2.58
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_g3/best.pt --data drv50 --out eval_G3_test; drive --perception convnet
    --checkpoint aff_g3/best.pt --km 20 --seeds 1000-1004 --out drive_G3_a/drive.json (and 1005-1009 into
    drive_G3_b, beside it)
code: main 8f9c864 (gated outputs), configs/affordance_gated_l1_finetune.yaml committed after
size_bytes: 787319
sha256: 5559aaa498e868f249dbf19c87c464f6421cd67f898c56b15e6c482ebe684cfe
