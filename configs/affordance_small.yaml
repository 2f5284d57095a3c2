# train: the light CPU affordance net (5 strided conv-BN layers, FC 256, 13) at 280x210
kind: affordance
model: small
width: 1.0
dropout: 0.3
optimizer: adam
lr: 0.001
lr_schedule: cosine
batch_size: 64
iterations: 1500        # ~10 min of a shared 2-core CPU at batch 64
val_every: 500
max_minutes: 10.0       # stop (and save) after this wall-clock time
workers: 0
device: auto
