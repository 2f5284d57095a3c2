# The README's main job (make demo): kitti_affordance.demo.run.DemoConfig. Sized to finish in
# under 15 minutes on 2 cores: a small synthetic set, short training runs, the shipped zoo nets
# on the same test frames, and two 1 km drives (true indicators, the shipped affordance ConvNet).
frames: 200                 # synthetic KITTI-layout frames (roads of 10 frames, split by road)
seed: 0
workers: 2
near_config: near_demo.yaml    # relative to this file's folder
far_config: far_demo.yaml
dpm_config: dpm_demo.yaml
drive_km: 1.0                  # both drives (gt and ConvNet) on the same road, each with a video
zoo_near: zoo:near             # shipped nets scored beside the ones trained here ("" = skip)
zoo_far: zoo:far
zoo_dpm: zoo:dpm
zoo_dpm_score_threshold: 0.7     # the shipped detector's threshold, picked on its own val split (zoo show dpm)
drive_checkpoint: zoo:affordance   # the ConvNet drive beside the gt drive ("" = skip)
