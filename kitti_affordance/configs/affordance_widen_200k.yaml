# train: issue 17's thirteenth CPU step, the capacity lever: G11 (zoo:affordance when the run started, the small
# net at width 0.5) widened to width 1.0 with its function kept (Net2WiderNet, driving/widen.py; beyond the paper),
# then trained 12,000 iterations with G11's recipe (drv200, a fresh Adam at lr 1e-4, cosine to 0, the weights'
# moving average at 0.999, to_LL / to_RR / to_L / to_R weighted 2x); selection on val as before. Step 11 found the
# width-0.5 net does not fit to_L / to_RR even on its own training frames: does twice the channels?
# Its best.pt (the average at 8,000) is set N: zoo:affordance since 2026-12-21 (G11 now zoo:affordance_g11).
# Recorded run: docs/results.md ("Issue 17, thirteenth CPU step").
kind: affordance
model: small
width: 1.0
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
max_minutes: 100
ema_decay: 0.999
init_from: zoo:affordance_g11  # set G11 (zoo:affordance when the run started), width 0.5
widen: true  # its channels copied to width 1.0, its function kept (driving/widen.py)
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
