name: affordance_l1
file: affordance_l1.pt
kind: affordance
description: 'zoo:affordance (set C) fine-tuned with the absolute loss (configs/affordance_l1_finetune.yaml,
  issue 17): the same light net (small, width 0.5, input_scale 0.5), the same 35,156 collected frames,
  each also mirrored (70,312 samples; roads disjoint from val and test), 8,000 iterations of 64 from C''s
  weights with a fresh Adam (lr 3e-4, cosine to 0); best.pt picked on val by the training''s val MAE (0.943
  at 7,000; C 1.229). Worse than C on Table 1 (10 of 13 columns on val, so not the default), better at
  keeping its lane: picked for driving on the development roads 0-4 (p95 centre offset 0.154-0.232 m against
  C''s 0.222-0.292 m); on the evaluation roads 1000-1009, 200 km, 0 collisions, 0 s off road, p95 centre
  offset 0.132-0.259 m (docs/results.md). Use it with drive --perception convnet --checkpoint zoo:affordance_l1.'
data:
  command: collect_driving --out drv50 --frames 50000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    76.8 s on 2026-12-18, the same frames as C's set)
  seed: 31
  frames:
    train: 35156
    val: 5000
    test: 9844
  roads: 'train 177 roads, val 25 (3, 13, ..., 243), test 50 (4, 9, 14, ..., 249): collect report.json'
training:
  command: OMP_NUM_THREADS=2 train configs/affordance_l1_finetune.yaml --data drv50 --work-dir aff_l1
  config: configs/affordance_l1_finetune.yaml
  init_from: zoo:affordance_c32, then named zoo:affordance (sha256 dbaa01321d4b722d648843e04db83aff702d89d3ef9ccd175dc347f4e59142a6)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU; nothing else running (20:39-20:52
    UTC)
  iterations: 8000
  best_iteration: 7000
  minutes: 12.8
  stopped: iterations done
  best_val: 0.9426176933212749
metrics:
  split: test
  values:
    mae_angle: 0.0177
    mae_toMarking_LL: 0.3469
    mae_toMarking_ML: 0.1202
    mae_toMarking_MR: 0.1305
    mae_toMarking_RR: 0.3619
    mae_dist_LL: 7.4484
    mae_dist_MM: 5.0051
    mae_dist_RR: 7.0299
    mae_toMarking_L: 0.8389
    mae_toMarking_M: 0.4963
    mae_toMarking_R: 0.7105
    mae_dist_L: 14.5242
    mae_dist_R: 12.7646
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.259
  note: Table 1 layout (angle rad, the rest m) on the 9,844 test frames (50 test roads); drive on evaluation
    roads 1000-1009, 20 km each
  command: evaluate --affordance aff_l1/best.pt --data drv50 --out eval_D_test; drive --perception convnet
    --checkpoint aff_l1/best.pt --km 20 --seeds 1000-1004 --out drive_D_a/drive.json (and 1005-1009 into
    drive_D_b, side by side, one thread each)
code: main f9b251c
size_bytes: 769149
sha256: 9866953a119b99349b500f95f481921fc75d1bb5260606dc6a316e8092c24ca5
