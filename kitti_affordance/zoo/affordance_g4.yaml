name: affordance_g4
file: affordance_g4.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) with gated outputs
  (issue 17''s seventh CPU step, set G4; an option beyond the paper, docs/driving.md ''Gated outputs''):
  17 state logits (12 active, 5 car within 60 m) beside the 13 regressions, each regression trained only
  where its truth is a value, with the absolute loss. Set G3 (zoo:affordance_g3: zoo:affordance_e fine-tuned
  with configs/affordance_gated_l1_finetune.yaml) trained 8,000 iterations more (configs/affordance_gated_l1_continue.yaml:
  a fresh Adam at lr 1e-4, cosine to 0) on drv100''s 70,339 training frames, each also mirrored (drv100''s
  first 252 roads are drv50''s, so drv50''s val and test roads stay val and test); best.pt picked on val
  by Table 1''s mean ratio to the paper''s row (0.852 at 8,000 on 2,000 of drv100''s val samples). On
  drv50''s val under G3 on all 13 columns; development roads 0-4: 0 collisions, p95 centre offset <= 0.192
  m; so it replaced G3 as zoo:affordance on 2026-12-19 (until 2026-12-21: G5, its continuation on drv200 with
  configs/affordance_gated_l1_200k.yaml, replaced it and starts from these weights). Test: 9 of 13 columns at or under the paper''s
  ConvNet (mean ratio 0.929); 200 km of evaluation roads 1000-1009: 0 collisions, 0 s off road, p95 centre
  offset 0.087-0.210 m, smallest gap 6.71 m. Its record: docs/results.md.'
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
  command: OMP_NUM_THREADS=2 train configs/affordance_gated_l1_continue.yaml --data drv100 --work-dir
    aff_g4
  config: configs/affordance_gated_l1_continue.yaml
  init_from: zoo:affordance_g3 (set G3, sha256 5559aaa498e868f249dbf19c87c464f6421cd67f898c56b15e6c482ebe684cfe)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU; the fresh-clone CI run beside its
    first 9 minutes (00:46-01:10 UTC)
  iterations: 8000
  best_iteration: 8000
  minutes: 23.5
  stopped: iterations done
  best_val: 0.8520670467321729
metrics:
  split: test
  values:
    mae_angle: 0.0143
    mae_toMarking_LL: 0.2437
    mae_toMarking_ML: 0.1007
    mae_toMarking_MR: 0.1117
    mae_toMarking_RR: 0.2666
    mae_dist_LL: 4.6217
    mae_dist_MM: 3.5932
    mae_dist_RR: 4.5051
    mae_toMarking_L: 0.4485
    mae_toMarking_M: 0.2487
    mae_toMarking_R: 0.4089
    mae_dist_L: 8.476
    mae_dist_R: 7.8073
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.21
    drive_min_gap_m: 6.71
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each, without the blind-spot sensor
  command: evaluate --affordance aff_g4/best.pt --data drv50 --out eval_G4_test; drive --perception convnet
    --checkpoint aff_g4/best.pt --km 20 --seeds 1000-1004 --out drive_G4_a/drive.json (and 1005-1009 into
    drive_G4_b, beside it)
code: main 7f06603
size_bytes: 787319
sha256: 304a8695e972f9888b23224ec21b0a3050ea5383aa8a8301408f89aa1bdd9dcd
