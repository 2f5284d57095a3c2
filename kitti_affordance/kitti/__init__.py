"""The KITTI object format and its frames: calibration, labels and results, LiDAR, images."""
