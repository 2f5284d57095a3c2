# train: the behaviour-reflex baseline (image -> steering), light net, same collected data
kind: reflex
model: small
dropout: 0.3
optimizer: adam
lr: 0.001
lr_schedule: cosine
batch_size: 64
iterations: 3000
val_every: 500
workers: 0
device: auto
