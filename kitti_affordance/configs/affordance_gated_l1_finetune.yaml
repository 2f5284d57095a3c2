# train: issue 17's sixth CPU step, third run: affordance_gated_finetune.yaml with the absolute loss
# on the regressions (loss: l1), the one change. Gated, the regressions never see a sentinel, so the
# absolute loss's median no longer falls on one (what hurt D's Table 1); on the values themselves it
# is Table 1's own error, and D's in-lane offsets kept the lane best (docs/results.md).
# Same data (drv100), net, mirror, schedule, gate weight and selection (select_by: table1 on val).
# Recorded run: docs/results.md ("Issue 17, sixth CPU step").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0003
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
init_from: zoo:affordance_e  # set E (zoo:affordance until 2026-12-19)
