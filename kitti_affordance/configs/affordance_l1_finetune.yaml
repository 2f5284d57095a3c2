# train: issue 17's third CPU step: zoo:affordance (set C, Euclidean loss) fine-tuned with the
# absolute loss. On val, C's errors lean towards each indicator's sentinel (bias 55-78 % of the
# MAE on to_LL/RR, to_L/M/R, dist_*: evaluate --affordance --split val), the mark of a squared
# loss averaging an uncertain state's active value with its sentinel; the absolute loss's
# minimiser is the median instead. Same data (drv50), mirror, net; a fresh Adam and cosine schedule.
# Outcome (docs/results.md, "Issue 17, third CPU step"): val Table 1 worse than C on 10 of 13 columns
# (more on-marking states read inactive), lane keeping better on the development roads: shipped as
# zoo:affordance_l1, for driving; zoo:affordance stays C.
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
loss: l1
init_from: zoo:affordance_c32  # set C (zoo:affordance until 2026-12-18)
