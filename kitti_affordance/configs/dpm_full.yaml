# The Table 4 DPM (issue 15): `train configs/dpm_full.yaml --data R --work-dir W` on the whole train
# split that the ConvNets train on, both cameras (image_3 boxes moved by the calibration), hard
# negatives mined over every image, only where a vehicle on the ground can stand (the ground band that
# detection uses); val AP on the whole val split. Sized to train within an hour on 2 cores
# (docs/baseline.md records the minutes): no mirrored copies, one latent round.
kind: dpm
cls: Car
n_components: 2
root_height_cells: 4
n_parts: 6
part_size_cells: 3
sbin: 8
interval: 4
max_scale: 1.0
min_scale: 0.12
deform_radius: 3
svm_c: 0.01
pos_min_height_px: 20
pos_max_truncation: 0.3
pos_max_occlusion: 2
mirror: false
use_image_3: true
random_negatives_per_frame: 20
random_negative_frames: 1000
hard_negatives_per_frame: 20
negative_cache_max: 20000
negative_max_iou: 0.3
root_mining_rounds: 1
latent_rounds: 1
positive_overlap: 0.6
max_train_frames: 0
max_val_frames: 0
ground_band: true
detect_threshold: -0.8
seed: 0
