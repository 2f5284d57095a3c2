name: affordance_e
file: affordance_e.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) of issue 17''s fourth
  CPU step: set C (zoo:affordance_c32: configs/affordance_mirror.yaml continued to 32,000 iterations)
  fine-tuned with the paper''s Euclidean loss on twice the data (configs/affordance_2x_data_finetune.yaml):
  the 70,339 training frames of drv100, each also mirrored (140,678 samples; drv100''s first 252 roads
  are drv50''s, so drv50''s val and test roads stay val and test), 8,000 iterations of 64 with a fresh
  Adam (lr 3e-4, cosine to 0); best.pt picked on val (the training''s val MAE, 1.312 at 7,000 on drv100''s
  val). On drv50''s val its Table 1 row is under C''s on all 13 columns, so it replaced C as zoo:affordance
  on 2026-12-18; zoo:affordance until 2026-12-19 (then the gated set G3 fine-tuned from it), kept as
  the starting weights of the gated fine-tune configs. Table 1 on the test roads and
  a 200 km drive on the evaluation roads 1000-1009 are in docs/results.md.'
data:
  command: collect_driving --out drv100 --frames 100000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    161 s); its first 50,000 frames are drv50's (collect_driving --out drv50 --frames 50000 --seed 31
    --workers 2)
  seed: 31
  frames:
    train: 70339
    val: 10000
    test: 19661
  roads: 'train 352 roads, val 50 (3, 13, ..., 493), test 100 (4, 9, 14, ..., 499): collect report.json;
    scored on drv50''s 9,844 test frames (its 50 test roads, 4 ... 249)'
training:
  command: OMP_NUM_THREADS=2 train configs/affordance_2x_data_finetune.yaml --data drv100 --work-dir aff_2x
  config: configs/affordance_2x_data_finetune.yaml
  init_from: zoo:affordance_c32 (set C, sha256 dbaa01321d4b722d648843e04db83aff702d89d3ef9ccd175dc347f4e59142a6)
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU; nothing else running (21:27-21:41
    UTC)
  iterations: 8000
  best_iteration: 7000
  minutes: 13.2
  stopped: iterations done
  best_val: 1.3124518955117674
metrics:
  split: test
  values:
    mae_angle: 0.0189
    mae_toMarking_LL: 0.3348
    mae_toMarking_ML: 0.1418
    mae_toMarking_MR: 0.1461
    mae_toMarking_RR: 0.3466
    mae_dist_LL: 6.6606
    mae_dist_MM: 4.7007
    mae_dist_RR: 5.8686
    mae_toMarking_L: 0.6868
    mae_toMarking_M: 0.3962
    mae_toMarking_R: 0.5765
    mae_dist_L: 12.0905
    mae_dist_R: 10.738
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.366
    drive_min_gap_m: 3.89
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads); drive on
    evaluation roads 1000-1009, 20 km each
  command: evaluate --affordance aff_2x/best.pt --data drv50 --out eval_E_test; drive --perception convnet
    --checkpoint aff_2x/best.pt --km 20 --seeds 1000-1004 --out drive_E_a/drive.json (and 1005-1009 into
    drive_E_b, side by side, one thread each)
code: main 01f8325 (with configs/affordance_2x_data_finetune.yaml, committed after)
size_bytes: 769149
sha256: 7acba70d0abb8de46057ac11580eeb59a28d331f02f9bf4fc496d16eaf9799fa
