name: affordance_c32
file: affordance_c32.pt
kind: affordance
description: 'Set C of issue 17 (zoo:affordance from 2026-12-17 to 2026-12-18; kept under this name as
  the starting weights of configs/affordance_l1_finetune.yaml and affordance_2x_data_finetune.yaml). The
  light affordance ConvNet (small net, width 0.5, input_scale 0.5) of configs/affordance_mirror.yaml continued
  to 32,000 iterations with configs/affordance_mirror_32k.yaml (issue 17): the 16,000-iteration run on
  35,156 collected frames, each also mirrored (70,312 samples; roads disjoint from val and test), resumed
  with the longer cosine schedule (a warm restart at lr 0.5e-3, annealed to 0); best.pt picked on val
  (the lowest val MAE, 1.229 at 31,000; 1.328 at 16,000). The default of drive --perception convnet and
  perceive. Table 1 on the test roads (5 of 13 indicators at or under the paper) and a 200 km drive on
  the evaluation roads 1000-1009 (0 collisions, 0 s off road) are in docs/results.md.'
data:
  command: collect_driving --out drv50 --frames 50000 --seed 31 --workers 2 (configs/collect_driving.yaml;
    148.6 s)
  seed: 31
  frames:
    train: 35156
    val: 5000
    test: 9844
  roads: 'train 177 roads, val 25 (3, 13, ..., 243), test 50 (4, 9, 14, ..., 249): collect report.json;
    the first 127 are the roads of the earlier 25,000-frame set'
training:
  command: OMP_NUM_THREADS=2 nice -n 5 train configs/affordance_mirror.yaml --data drv50 --work-dir aff_m
    (16,000 it.); cp -r aff_m aff_m32; OMP_NUM_THREADS=2 nice -n 5 train configs/affordance_mirror_32k.yaml
    --data drv50 --work-dir aff_m32 --resume (16,000 -> 32,000 it.)
  config: configs/affordance_mirror_32k.yaml
  machine: 2-core AMD EPYC VM (Linux, torch CPU), 2 threads; no GPU. The second half (07:57-09:19 UTC,
    82 min) shared the machine with short profiling runs and a 6-minute test suite (its minutes are an
    upper bound)
  iterations: 32000
  best_iteration: 31000
  minutes: 82.3
  stopped: iterations done
  best_val: 1.2289820852430422
metrics:
  split: test
  values:
    mae_angle: 0.0203
    mae_toMarking_LL: 0.357
    mae_toMarking_ML: 0.1445
    mae_toMarking_MR: 0.1497
    mae_toMarking_RR: 0.3611
    mae_dist_LL: 7.0624
    mae_dist_MM: 4.6283
    mae_dist_RR: 6.4423
    mae_toMarking_L: 0.7366
    mae_toMarking_M: 0.4345
    mae_toMarking_R: 0.6287
    mae_dist_L: 12.9585
    mae_dist_R: 11.1144
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
  note: Table 1 layout (angle rad, the rest m) on the 9,844 test frames (50 test roads); drive on evaluation
    roads 1000-1009, 20 km each
  command: evaluate --affordance aff_m32/best.pt --data drv50 --out eval_C32; drive --perception convnet
    --checkpoint aff_m32/best.pt --km 20 --seeds 1000-1004 --out drive_C_a/drive.json (and 1005-1009 into
    drive_C_b, side by side, one thread each)
code: main f0532c8 (training began at 72f384b; the changes between touch prepare_kitti, the LiDAR and
  calibration readers, not training, evaluation or driving)
size_bytes: 769085
sha256: dbaa01321d4b722d648843e04db83aff702d89d3ef9ccd175dc347f4e59142a6
