# DPM-style car detector (issue 5): `train configs/dpm_car.yaml --data R --work-dir W`.
# Flat keys of kitti_affordance.ranging.baselines.dpm.train.DPMTrainConfig (defaults live there).
kind: dpm
cls: Car
n_components: 2            # by aspect ratio: front/rear and side views
root_height_cells: 4       # root filters are 4 cells (32 px at scale 1) high
n_parts: 6
part_size_cells: 3         # square parts, cells at twice the root resolution
sbin: 8
interval: 4                # pyramid levels per octave
max_scale: 1.0             # finest root level (1.0: native; smallest car found ≈ 32 px high)
min_scale: 0.12            # coarsest root level (largest car ≈ 270 px high)
deform_radius: 3           # part displacement bound, part cells
svm_c: 0.01
pos_min_height_px: 20
pos_max_truncation: 0.3
pos_max_occlusion: 2
mirror: true
use_image_3: true          # both cameras where the folder has image_3, as the ConvNets (image_3 boxes moved by the calibration)
random_negatives_per_frame: 20
hard_negatives_per_frame: 20
negative_cache_max: 20000
negative_max_iou: 0.3
root_mining_rounds: 1
latent_rounds: 2
positive_overlap: 0.6
max_train_frames: 0        # 0: the whole train split
max_val_frames: 0
detect_threshold: -0.8     # stored in the model: candidates kept before NMS
seed: 0
