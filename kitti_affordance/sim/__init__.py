"""The bundled highway simulator: road (Frenet frame), scene, camera, LiDAR and KITTI exporter.

Modules: ``road`` (Road, Section), ``scene`` (Vehicles, Scene, Frenet placement), ``camera``
(pinhole cameras, torcs / kitti presets), ``textures``, ``render`` (Renderer, Jitter), ``lidar``
(Lidar, LidarSpec), ``export`` (make_synthetic_kitti); traffic and host dynamics live in
``traffic`` and ``vehicle``.
"""
