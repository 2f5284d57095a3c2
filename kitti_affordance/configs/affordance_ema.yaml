# train: the run of affordance_appearance_control.yaml (set G5 + 3,000 iterations on drv50, same
# seed, data order, schedule and selection: the same trained weights, step for step) with the
# weights' moving average (ema_decay 0.999, an averaging horizon of about 1,000 iterations):
# validation and best.pt read the average (training/loop.py). docs/results.md "Issue 17, tenth CPU step".
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 3000
mirror: true
val_every: 500
val_max_samples: 2000
workers: 0
device: auto
loss: l1
gated: true
gate_weight: 0.05
select_by: table1
max_minutes: 60
ema_decay: 0.999
init_from: zoo:affordance_g5  # set G5, as in the control run
