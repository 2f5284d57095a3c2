# train: issue 17's sixth CPU step: zoo:affordance (set E) fine-tuned with gated outputs (an option
# beyond the paper, driving/gates.py): each indicator's state (active; a car within 60 m) is a logit
# of its own, each regression is trained only where its truth is a value, so no estimate leans
# towards its sentinel. Same data as E (`collect_driving --out drv100 --frames 100000 --seed 31
# --workers 2`), same net and mirror; a fresh Adam at lr 3e-4, cosine to 0 over 8,000 iterations;
# best.pt selected on val by Table 1's mean ratio to the paper's row (select_by: table1).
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
gate_weight: 0.05
select_by: table1
init_from: zoo:affordance_e  # set E (zoo:affordance until 2026-12-19)
