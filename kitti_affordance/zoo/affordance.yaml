name: affordance
file: affordance.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 0.5, input_scale 0.5) of configs/affordance_light.yaml,
  6000 iterations of 64 on 17,556 collected frames (roads disjoint from val and test), best.pt picked
  on val. The default of drive --perception convnet and perceive. Table 1 on the test roads and a 200
  km drive on the evaluation roads 1000-1009 are in docs/results.md (15 collisions in 200 km: not yet
  the paper''s standard).'
data:
  command: collect_driving --out drv --frames 25000 --seed 31 --workers 1 (configs/collect_driving.yaml)
  seed: 31
  frames:
    train: 17556
    val: 2600
    test: 4844
  roads: 'train 89 roads, val 13 (3, 13, ..., 123), test 25 (4, 9, 14, ...): collect report.json'
training:
  command: OMP_NUM_THREADS=1 nice -n 19 train configs/affordance_light.yaml --data drv --work-dir aff
  config: configs/affordance_light.yaml
  machine: 2-core AMD EPYC VM (Linux, torch 2.15 CPU); the two lanes of this pipeline ran side by side,
    one core each (OMP_NUM_THREADS=1, nice -n 19), with a developer running tests at times
  iterations: 6000
  minutes: 25.8
  stopped: iterations done
  best_val: 1.7623799837961753
metrics:
  split: test
  values:
    mae_angle: 0.0322
    mae_toMarking_LL: 0.4474
    mae_toMarking_ML: 0.1854
    mae_toMarking_MR: 0.2061
    mae_toMarking_RR: 0.4411
    mae_dist_LL: 8.6999
    mae_dist_MM: 6.3731
    mae_dist_RR: 8.6545
    mae_toMarking_L: 1.162
    mae_toMarking_M: 0.6638
    mae_toMarking_R: 0.8937
    mae_dist_L: 17.7307
    mae_dist_R: 16.2595
    drive_km: 200.0
    drive_collisions: 15
    drive_collisions_per_100km: 7.5
    drive_offroad_s: 0.0
  note: Table 1 layout (angle rad, the rest m) on the 4,844 test frames (25 test roads); drive on evaluation
    roads 1000-1009, 20 km each
  command: evaluate --affordance aff/best.pt --data drv --out eval_aff; drive --perception convnet --checkpoint
    aff/best.pt --km 20 --seeds 1000-1009 --out drive_cnn/drive.json
code: main 32668ee (each step imports the code of main when it starts; later steps with 48da95b / a57c86d,
  which change videos, config cross-field checks and docs only)
size_bytes: 769085
sha256: c5cceee57c02d05027d785d512347b3ad3ef744fb1811f17acba7956c8fb02eb
