# train: issue 17's eighth CPU step: more data. Set G4 (zoo:affordance) trained 16,000 iterations
# more with the same recipe on drv200 (collect_driving --out drv200 --frames 200000 --seed 31:
# twice drv100's roads; its first 100,000 frames are drv100's, so drv50's val and test roads stay
# val and test) from a fresh Adam at lr 1e-4, cosine to 0; selection on val by Table 1 as before.
# Recorded run: docs/results.md ("Issue 17, eighth CPU step").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 16000
mirror: true
val_every: 1000
val_max_samples: 2000
workers: 0
device: auto
loss: l1
gated: true
gate_weight: 0.05
select_by: table1
max_minutes: 70
init_from: zoo:affordance  # set G4
