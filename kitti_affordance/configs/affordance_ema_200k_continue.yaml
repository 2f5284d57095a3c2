# train: issue 17's tenth CPU step, third run: G8 (zoo:affordance_g8, zoo:affordance when the run started:
# configs/affordance_ema_200k.yaml's best.pt) trained 8,000 iterations more with the same recipe on
# drv200 (a fresh Adam at lr 1e-4, cosine to 0, the weights' moving average at 0.999); selection on
# val by Table 1 as before: does the second 8,000 iterations on drv200 give what the first gave?
# Its best.pt (the average at 5,000) is set G9: zoo:affordance on 2026-12-21 until G10, now zoo:affordance_g9.
# Recorded run: docs/results.md ("Issue 17, tenth CPU step").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 8000
mirror: true
val_every: 1000
val_max_samples: 2000
workers: 0
device: auto
loss: l1
gated: true
gate_weight: 0.05
select_by: table1
max_minutes: 85
ema_decay: 0.999
init_from: zoo:affordance_g8  # set G8 (zoo:affordance when the run started)
