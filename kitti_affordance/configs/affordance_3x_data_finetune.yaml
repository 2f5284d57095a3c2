# train: issue 17's fifth CPU step: set C fine-tuned on three times the data with the
# paper's Euclidean loss: `collect_driving --out drv150 --frames 150000 --seed 31 --workers 2`, whose
# first 252 roads are drv50's (same seed: a road depends only on (seed, episode)), so drv50's val
# and test roads stay val and test; its train split has about three times drv50's frames. Same net and
# mirror; a fresh Adam at lr 3e-4, cosine to 0 over 8,000 iterations (as the absolute-loss step).
# Recorded run: docs/results.md ("Issue 17, fifth CPU step").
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
init_from: zoo:affordance_c32  # set C (zoo:affordance until 2026-12-18)
