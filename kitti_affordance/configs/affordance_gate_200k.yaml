# train: issue 17's fourteenth CPU step, the state-gate lever: set N (zoo:affordance when the run started, width 1.0)
# trained 6,000 iterations more with its recipe (drv200, a fresh Adam at lr 1e-4, cosine to 0, the weights' moving
# average at 0.999, to_LL / to_RR / to_L / to_R weighted 2x) but the logits' cross-entropy weighted 5x (gate_weight
# 0.25, N's 0.05). Why: on val 61.3 % of N's to_L error is in the 5.3 % of active frames its gate reads inactive,
# most within 0.1 m of the 1.2 m on-marking boundary. Its control run, the same with N's 0.05, is
# configs/affordance_gate_200k_control.yaml; both selected on val. This arm did worse on val than its control and
# than N (drv50 whole val 0.712 / 0.684 / 0.696): not shipped. Recorded run: docs/results.md ("Issue 17, fourteenth CPU step").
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
gate_weight: 0.25
select_by: table1
max_minutes: 60
ema_decay: 0.999
init_from: zoo:affordance_n  # set N (zoo:affordance when the run started), width 1.0
focus: [toMarking_LL, toMarking_RR, toMarking_L, toMarking_R]
focus_weight: 2.0
