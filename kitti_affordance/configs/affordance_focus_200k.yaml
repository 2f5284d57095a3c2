# train: issue 17's eleventh CPU step, its second arm: configs/affordance_ema_200k_continue2.yaml (G9 + 12,000
# iterations on drv200) with the four Table 1 columns still over the paper weighted 2x in the loss
# (focus: their regression terms and the logits that decide their state; driving/gates.py). The same
# start, data, schedule and seed as that run, this one change: does weighting the columns that miss
# move them under the paper, and what does it cost the nine that pass? Selection on val as before.
# Its best.pt (the average at 10,000) is set G10: zoo:affordance on 2026-12-21 until G11, now zoo:affordance_g10.
# Recorded run: docs/results.md ("Issue 17, eleventh CPU step").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.0001
lr_schedule: cosine
batch_size: 64
iterations: 12000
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
init_from: zoo:affordance_g9  # set G9 (zoo:affordance when the run started)
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
