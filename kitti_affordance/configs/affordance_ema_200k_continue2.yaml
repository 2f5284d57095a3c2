# train: issue 17's eleventh CPU step: G9 (zoo:affordance when the run started: configs/affordance_ema_200k_continue.yaml's
# best.pt) trained 12,000 iterations more with the same recipe on drv200 (a fresh Adam at lr 1e-4, cosine to 0 over
# the longer run, the weights' moving average at 0.999); selection on val by Table 1 as before. The two 8,000-iteration
# steps before it lowered test's mean ratio 0.896 -> 0.869 -> 0.851: does a third, longer one still pay?
# Recorded run: docs/results.md ("Issue 17, eleventh CPU step").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 12000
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
init_from: zoo:affordance_g9  # set G9 (zoo:affordance when the run started)
