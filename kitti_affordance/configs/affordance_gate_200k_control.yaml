# train: the control run of configs/affordance_gate_200k.yaml (issue 17's fourteenth CPU step): set N
# (zoo:affordance when the run started) trained 6,000 iterations more with N's recipe unchanged (gate_weight 0.05), so
# the state-gate lever's effect is told apart from that of training longer. Selection on val.
# Its best.pt (the average at 5,000) is set P: zoo:affordance on 2026-12-21 until set R, now zoo:affordance_p
# (N zoo:affordance_n).
# Recorded run: docs/results.md ("Issue 17, fourteenth CPU step").
kind: affordance
model: small
width: 1.0
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 6000
mirror: true
val_every: 1000
val_max_samples: 2000
workers: 0
device: auto
loss: l1
gated: true
gate_weight: 0.05
select_by: table1
max_minutes: 60
ema_decay: 0.999
init_from: zoo:affordance_n  # set N (zoo:affordance when the run started), width 1.0
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
