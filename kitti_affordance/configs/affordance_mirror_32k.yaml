# train: issue 17's second CPU step: affordance_mirror.yaml's run continued to 32,000 iterations.
# Used as: copy a finished affordance_mirror.yaml run (16,000 it.) and --resume it with this config;
# the cosine schedule restarts at lr(16000 of 32000) = 0.5e-3 and anneals to 0 (a warm restart).
# Recorded run: docs/results.md ("Issue 17").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.001
lr_schedule: cosine
batch_size: 64
iterations: 32000
mirror: true
val_every: 1000
val_max_samples: 2000
workers: 0
device: auto
