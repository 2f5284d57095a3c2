# train: issue 17's seventeenth CPU step, frames near the state steps oversampled: set R (zoo:affordance_r,
# width 1.0) trained 6,000 iterations more with its recipe (configs/affordance_width1_focus4.yaml: to_LL /
# to_RR / to_L / to_R weighted 4x) under data-order seed 4 (the seventeenth step's fourth seed),
# but the training frames whose host centre is within 0.15 m of a state step (0.6 / 1.2 m from the nearest
# marking; driving/sampling.py) drawn 3x as often. Its siblings (_seed1 to _seed4) differ by the seed only.
# Selection on val.
# Recorded run: docs/results.md ("Issue 17, seventeenth CPU step").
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
seed: 4
init_from: zoo:affordance_r  # set R (zoo:affordance when the run started), width 1.0
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 4.0
boundary_weight: 3.0
boundary_band_m: 0.15
