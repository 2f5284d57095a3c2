# train: issue 17's fifteenth CPU step, the column weight: set P (zoo:affordance when the run started, width 1.0)
# trained 6,000 iterations more with its recipe but the four columns with P's highest val ratios to the paper (to_LL /
# to_RR / to_L / to_R: their regressions and the logits deciding their state) weighted 4x, not 2x: the nine others are
# at 0.76x or less on val (angle 0.36x, dist_RR 0.41x). Its other arm, the recipe unchanged, is configs/affordance_width1_continue.yaml.
# Selection on val. Its best.pt (the average at 5,000) is set R: zoo:affordance since 2026-12-21 (P now
# zoo:affordance_p). Recorded run: docs/results.md ("Issue 17, fifteenth CPU step").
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
focus_weight: 4.0
