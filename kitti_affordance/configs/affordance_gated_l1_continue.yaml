# train: issue 17's seventh CPU step: the training length. Set G3 (zoo:affordance) trained 8,000
# iterations more with the same recipe (affordance_gated_l1_finetune.yaml) from a third of its
# learning rate (a fresh Adam at lr 1e-4, cosine to 0); selection on val by Table 1 as before.
# Recorded run: docs/results.md ("Issue 17, seventh CPU step").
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
init_from: zoo:affordance_g3  # set G3 (zoo:affordance on 2026-12-19 until G4)
