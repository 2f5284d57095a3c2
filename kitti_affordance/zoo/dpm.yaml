name: dpm
file: dpm.npz
kind: dpm
description: 'The DPM-style car detector (2 components, 6 parts) of configs/dpm_full.yaml: the whole 3,000-frame
  train split that the zoo:near / zoo:far nets were trained on (seed-11 set), both cameras (6,000 images),
  hard negatives mined over every image in the ground band. Use it with --score-threshold 0.7, the threshold
  picked on that set''s val split (lowest Table 4 d). Table 4: docs/results.md.'
data:
  command: make_synthetic_kitti --out synth --frames 5000 --seed 11 --workers 1 (reads synth/ImageSets/train.txt,
    val.txt)
  seed: 11
  frames:
    train: 3000
    train_images: 6000
    val: 1000
training:
  command: OMP_NUM_THREADS=2 nice -n 10 train configs/dpm_full.yaml --data synth --work-dir dpm_full
  config: configs/dpm_full.yaml
  machine: '2-core AMD EPYC VM (Linux), 2 threads, no other training (short test runs took about one CPU-minute
    beside it, so the minutes are an upper bound)'
  iterations: 1 root-mining + 1 latent rounds on 3000 train frames
  best_iteration: null
  minutes: 24.7
  stopped: null
  best_val: null
metrics:
  split: test
  values:
    ap_moderate_val: 0.4812
    ap_moderate_val_r11: 0.5072
    ap_easy_val: 0.4114
    ap_hard_val: 0.4441
    score_threshold: 0.7
    val_d_at_threshold: 1.0871
    proj_d: 1.085
    proj_d_no_fp: 2.734
  note: 'ap_*_val: KITTI AP (official R40 unless _r11) on the 1,000 val frames (train report.json, ground
    band on); score_threshold picked on the same val frames (evaluate --split val --sweep-threshold: lowest
    d); proj_*: DPM + projection (camera ground) at that threshold on the 1,000 test frames (m)'
  command: evaluate --data prepared --baseline proj --detector hog --model dpm_full/model.npz --ground
    camera --score-threshold 0.7 --out eval/dpm_camera
code: main 2181bbc (the commit the training and Table 4 ran on was d7b4904; 9074737 and 2181bbc touch
  neither)
size_bytes: 26738
sha256: 51accbfdb6b57f50251d9ade8f9e3e34b38806fb44a0f971793c2f60a07a4018
