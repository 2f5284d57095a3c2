# train: issue 17's eighth CPU step: more data. Set G4 (zoo:affordance_g4) trained 8,000 iterations
# more with the same recipe on drv200 (collect_driving --out drv200 --frames 200000 --seed 31:
# twice drv100's roads; its first 100,000 frames are drv100's, so drv50's val and test roads stay
# val and test) from a fresh Adam at lr 1e-4, cosine to 0; selection on val by Table 1 as before.
# 8,000 iterations fit a session on the slower 2-core machine of 2026-12-21 (~2 it/s); a first
# run of 16,000 was cut off at 7,000 by a machine restart (its val scores: docs/results.md).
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
init_from: zoo:affordance_g4  # set G4 (zoo:affordance on 2026-12-19 until G5)
