# train: issue 17's ninth CPU step: appearance augmentation against the held-out textures,
# body shape and colours of the test roads. Set G5 (zoo:affordance_g5) trained 3,000 iterations
# more on drv50 (collect_driving --out drv50 --frames 50000 --seed 31) with each training frame's
# RGB channels permuted (probability 0.5) and its brightness, contrast and saturation scaled by
# U[0.7, 1.3] (driving/appearance.py); selection on val by Table 1 as before. Its control, the same
# run without the augmentation: affordance_appearance_control.yaml. Recorded: docs/results.md
# ("Issue 17, ninth CPU step").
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
init_from: zoo:affordance_g5  # set G5 (zoo:affordance until G6)
colour_jitter: 0.3
channel_shuffle: 0.5
