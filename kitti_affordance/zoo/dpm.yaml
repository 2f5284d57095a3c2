name: dpm
file: dpm.npz
kind: dpm
description: 'The DPM-style car detector (2 components, 6 parts) of configs/dpm_light.yaml with max_train_frames
  300, max_val_frames 100: the first 300 of the 3,000 train frames the zoo:near / zoo:far nets were trained
  on (seed-11 set). Use it with --score-threshold 0.7, the threshold picked on that set''s val split (min
  Table 4 d); the config default 0 keeps far too many detections of this model. Table 4: docs/results.md.'
data:
  command: make_synthetic_kitti --out synth --frames 5000 --seed 11 --workers 1 (reads synth/ImageSets/train.txt,
    val.txt)
  seed: 11
  frames:
    train: 300
    val: 100
training:
  command: OMP_NUM_THREADS=1 nice -n 19 train dpm300.yaml --data synth --work-dir dpm300
  config: configs/dpm_light.yaml with max_train_frames 300, max_val_frames 100
  machine: 2-core AMD EPYC VM (Linux); the two lanes of this pipeline ran side by side, one core each
    (OMP_NUM_THREADS=1, nice -n 19)
  iterations: 1 root-mining + 1 latent rounds on 300 train frames
  minutes: 6.2
  stopped: null
  best_val: null
metrics:
  split: test
  values:
    ap_moderate_val: 0.5763
    ap_easy_val: 0.3157
    ap_hard_val: 0.5184
    score_threshold: 0.7
    val_d_at_threshold: 1.2393
    proj_d: 1.102
    proj_d_no_fp: 3.021
  note: 'ap_*_val: KITTI AP (R40) on the first 100 val frames (train report.json); score_threshold picked
    on the 1,000 val frames (evaluate --split val --sweep-threshold: lowest d); proj_*: DPM + projection
    (camera ground) at that threshold on the 1,000 test frames (m)'
  command: evaluate --data prepared --baseline proj --detector hog --model dpm300/model.npz --ground camera
    --score-threshold 0.7 --out eval/dpm300_camera
code: main 32668ee (each step imports the code of main when it starts)
size_bytes: 25854
sha256: 057ee705a921f77d4ad916a990cd75f13d47222ffeb357ab19ee1d75df0edb6c
