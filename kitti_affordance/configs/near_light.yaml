# The shipped (zoo:near) light CPU near-range net: the small net at half width reading the input at half
# resolution (configs/near_demo.yaml's net), 4000 iterations of 32: the run of docs/results.md's headline
# Table 4 (about 17 minutes on one core). max_minutes bounds the wall clock (the run stops and saves; --resume continues).
kind: near
model: small
width: 0.5
input_scale: 0.5
dropout: 0.3
optimizer: adam
lr: 0.002
weight_decay: 0.0001
lr_schedule: cosine
warmup_iterations: 100
batch_size: 32
iterations: 4000
val_every: 500
log_every: 25
val_max_samples: 400
workers: 0
seed: 0
max_minutes: 40.0
