# train: issue 17's CPU recipe: the light net of affordance_light.yaml on a 50,000-frame set,
# every training frame also mirrored (twice the samples; labels exact, tests/core/test_indicators.py),
# 2.7x the iterations. Recorded run: docs/results.md ("Issue 17").
kind: affordance
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.001
lr_schedule: cosine
batch_size: 64
iterations: 16000
mirror: true
val_every: 1000
val_max_samples: 2000
workers: 0
device: auto
