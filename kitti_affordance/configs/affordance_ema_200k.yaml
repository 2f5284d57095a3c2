# train: issue 17's tenth CPU step, second run: the weight average over a longer run on more roads.
# Set G7 (zoo:affordance_g7: configs/affordance_ema.yaml's best.pt) trained 8,000 iterations
# more on drv200 (collect_driving --out drv200 --frames 200000 --seed 31: 705 training roads, 4x
# drv50's; drv50's val and test roads stay val and test) from a fresh Adam at lr 1e-4, cosine to 0,
# with the weights' moving average (ema_decay 0.999); selection on val by Table 1 as before. Its
# best.pt (the average at 5,000) is set G8 (zoo:affordance_g8).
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
init_from: zoo:affordance_g7  # set G7 (zoo:affordance when the run started)
