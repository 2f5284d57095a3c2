name: reflex
file: reflex.pt
kind: reflex
description: 'The behaviour-reflex baseline (image -> steering; small net, width 0.5, input_scale 0.5)
  of configs/reflex_light.yaml, 3000 iterations of 64 on the same 17,556 collected frames as zoo:affordance,
  best.pt picked on val. It keeps to the road but knows nothing of cars, as in the paper: 23 collisions
  in 10 km of evaluation roads (docs/results.md).'
data:
  command: collect_driving --out drv --frames 25000 --seed 31 --workers 1 (configs/collect_driving.yaml)
  seed: 31
  frames:
    train: 17556
    val: 2600
    test: 4844
training:
  command: OMP_NUM_THREADS=1 nice -n 19 train configs/reflex_light.yaml --data drv --work-dir rfx
  config: configs/reflex_light.yaml
  machine: 2-core AMD EPYC VM (Linux, torch 2.15 CPU); the two lanes of this pipeline ran side by side,
    one core each (OMP_NUM_THREADS=1, nice -n 19)
  iterations: 3000
  best_iteration: 3000
  minutes: 15.9
  stopped: iterations done
  best_val: 0.010657550136558712
metrics:
  split: val
  values:
    steer_mae_rad: 0.0107
    drive_km: 10.0
    drive_collisions: 23
    drive_offroad_s: 0.0
  note: steering MAE (rad) on the val roads (train best_val_mae); drive on evaluation roads 1000-1001,
    5 km each
  command: train (best_val_mae); drive --perception reflex --checkpoint rfx/best.pt --km 5 --seeds 1000-1001
    --out drive_rfx/drive.json
code: main 32668ee (each step imports the code of main when it starts)
size_bytes: 756797
sha256: 3316fb62dd170d7ca7572fb0a021350bcff2068b3d24112d237e6d075e81ad2e
