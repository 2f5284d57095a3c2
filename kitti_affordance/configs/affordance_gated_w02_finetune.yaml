# train: issue 17's sixth CPU step, second run: affordance_gated_finetune.yaml with four times the
# weight on the state logits' cross-entropy (gate_weight 0.2 against 0.05), the one change: the
# first run's on-marking error came mostly from active states read inactive (driving/gates.py).
# Same data (drv100), net, mirror, schedule and selection (select_by: table1 on val).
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
gated: true
gate_weight: 0.2
select_by: table1
init_from: zoo:affordance_e  # set E (zoo:affordance until 2026-12-19)
