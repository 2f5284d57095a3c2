name: far
file: far.pt
kind: far
description: 'The light CPU far-range ConvNet (small net, width 0.5, input_scale 0.5) of configs/far_light.yaml
  with 4000 iterations, on the 3,000 train frames of the seed-11 synthetic set (12,000 samples: image_2
  + image_3, each mirrored, labels exact for each image), best.pt picked on val. Fused with zoo:near:
  Table 4 in docs/results.md.'
data:
  command: make_synthetic_kitti --out synth --frames 5000 --seed 11 --workers 1; prepare_kitti --root
    synth --out prepared --workers 1
  seed: 11
  frames:
    train: 3000
    val: 1000
    test: 1000
training:
  command: OMP_NUM_THREADS=1 nice -n 19 train far4k.yaml --data prepared --work-dir far
  config: configs/far_light.yaml (set to this run's iterations 4000, val_every 500, workers 0, max_minutes 40 right after it)
  machine: 2-core AMD EPYC VM (Linux, torch 2.15 CPU); the two lanes of this pipeline ran side by side,
    one core each (OMP_NUM_THREADS=1, nice -n 19), with a developer running tests at times
  iterations: 4000
  best_iteration: 4000
  minutes: 18.2
  stopped: iterations done
  best_val: 0.7774006128311157
metrics:
  split: test
  values:
    fused_d: 0.4969
    fused_y: 0.4402
    fused_x: 0.156
    fused_d_no_fp: 1.3743
    fused_n: 2883
    fused_n_no_fp: 991
  note: 'fused_*: zoo:near + zoo:far in the paper''s Table 4 scoring on the 1,000 test frames of the seed-11
    set (m)'
  command: evaluate --data prepared --near near/best.pt --far far/best.pt --out eval/convnet
code: main 32668ee (each step imports the code of main when it starts; later steps with 48da95b / a57c86d,
  which change videos, config cross-field checks and docs only)
size_bytes: 1148597
sha256: 94810c18bf9d0ea30eb90b45c4d87786dc78ac818b38893d56fb3ff3c2deb379
