# train: issue 17's eighteenth CPU step, second question, a short schedule: set T2 (zoo:affordance_t2,
# configs/affordance_width1_focus4_boundary3_seed2.yaml) trained 2,000 iterations more with the same recipe
# (to_LL / to_RR / to_L / to_R weighted 4x; training frames within 0.15 m of a state step drawn 3x as often)
# from a fresh Adam at lr 1e-4, cosine to 0 over the 2,000, validated every 500, under data-order seed 7
# (every continuation of the recipe peaked on val within 2,000 iterations). Its sibling differs by the
# seed only. Selection on val. Recorded run: docs/results.md ("Issue 17, eighteenth CPU step").
kind: affordance
model: small
width: 1.0
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 2000
mirror: true
val_every: 500
val_max_samples: 2000
workers: 0
device: auto
loss: l1
gated: true
gate_weight: 0.05
select_by: table1
max_minutes: 60
ema_decay: 0.999
seed: 7
init_from: zoo:affordance_t2  # set T2 (seventeenth step), width 1.0
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 4.0
boundary_weight: 3.0
boundary_band_m: 0.15
