# train: issue 17's twelfth CPU step: G10 (zoo:affordance when the run started: configs/affordance_focus_200k.yaml's
# best.pt) trained 8,000 iterations more with the same recipe (drv200, a fresh Adam at lr 1e-4, cosine to 0, the
# weights' moving average at 0.999, to_LL / to_RR / to_L / to_R weighted 2x); selection on val as before: does a
# fourth continuation still pay?
# Recorded run: docs/results.md ("Issue 17, twelfth CPU step").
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
init_from: zoo:affordance_g10  # set G10 (zoo:affordance when the run started)
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
