# train: the behaviour-reflex baseline (image -> steering), light net, same collected data
kind: reflex
model: small
dropout: 0.3
optimizer: adam
lr: 0.001
lr_schedule: cosine
batch_size: 64
iterations: 600         # a few minutes of CPU
val_every: 200
max_minutes: 5.0
workers: 0
device: auto
