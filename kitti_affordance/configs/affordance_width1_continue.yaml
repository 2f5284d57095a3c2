# train: issue 17's fifteenth CPU step, training longer: set P (zoo:affordance when the run started, width 1.0;
# configs/affordance_gate_200k_control.yaml's best.pt) trained 6,000 iterations more with its recipe unchanged (drv200,
# a fresh Adam at lr 1e-4, cosine to 0, the weights' moving average at 0.999, to_LL / to_RR / to_L / to_R weighted 2x).
# The other arm of the step, the same with those four weighted 4x, is configs/affordance_width1_focus4.yaml. Selection on val.
# Whole val 0.679 against the 4x arm's 0.669: not shipped. Recorded run: docs/results.md ("Issue 17, fifteenth CPU step").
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
init_from: zoo:affordance_p  # set P (zoo:affordance when the run started), width 1.0
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
