# train: the control of affordance_appearance.yaml: the same run (set G5 + 3,000 iterations on
# drv50, same seed, schedule and selection) without the appearance augmentation, so that what
# the augmented run gains is told apart from what the extra iterations give. Its best.pt (1,000) is
# set G6, zoo:affordance since 2026-12-21 by the rule of docs/results.md "Issue 17, ninth CPU step".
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
