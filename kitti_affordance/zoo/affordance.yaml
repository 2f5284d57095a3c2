name: affordance
file: affordance.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) of configs/affordance_mirror.yaml
  (issue 17): 16,000 iterations of 64 on 35,156 collected frames, each also mirrored (70,312 samples;
  roads disjoint from val and test), best.pt picked on val (the last validation, 16,000). The default
  of drive --perception convnet and perceive. Table 1 on the test roads (4 of 13 indicators at or under
  the paper) and a 200 km drive on the evaluation roads 1000-1009 (1 collision) are in docs/results.md.'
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
  config: configs/affordance_mirror.yaml
  machine: '2-core AMD EPYC VM (Linux, torch 2.15 CPU), 2 threads; stopped (SIGSTOP) for 15.6 min of benchmarks,
    and a test suite (12 min, nice 10) ran beside it: the minutes below are wall-clock including the stop'
  iterations: 16000
  minutes: 64.8
  stopped: iterations done
  best_val: 1.3279887809293967
metrics:
  split: test
  values:
    mae_angle: 0.0216
    mae_toMarking_LL: 0.3637
    mae_toMarking_ML: 0.1517
    mae_toMarking_MR: 0.1557
    mae_toMarking_RR: 0.3626
    mae_dist_LL: 7.3824
    mae_dist_MM: 4.819
    mae_dist_RR: 6.617
    mae_toMarking_L: 0.7239
    mae_toMarking_M: 0.4294
    mae_toMarking_R: 0.6221
    mae_dist_L: 13.2934
    mae_dist_R: 11.5083
    drive_km: 200.01
    drive_collisions: 1
    drive_collisions_per_100km: 0.5
    drive_offroad_s: 0.0
  note: Table 1 layout (angle rad, the rest m) on the 9,844 test frames (50 test roads); drive on evaluation
    roads 1000-1009, 20 km each
  command: evaluate --affordance aff_m/best.pt --data drv50 --out eval_B50; drive --perception convnet
    --checkpoint aff_m/best.pt --km 20 --seeds 1000-1004 --out drive_B_a/drive.json (and 1005-1009 into
    drive_B_b, side by side, one thread each)
code: main c689c59 (training; evaluation and drives with 8621fb3, which adds the drive video window and changes docs and benchmarks only)
size_bytes: 769085
sha256: a2919a61a09ba041b9e93d78d75bb22f7e3710fea68ad05e55b19d03b3eeab3d
