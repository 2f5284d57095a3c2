# drive: closed-loop highway driving (kitti_affordance.driving.drive.DriveConfig)
n_lanes: 3
traffic_density: 12.0        # cars per km per lane around the host
traffic_speed_min_kmh: 40.0  # per-car desired speed, uniform (the host cruises at 72 km/h)
traffic_speed_max_kmh: 62.0
start_speed_kmh: 54.0
control_hz: 10.0             # perception + controller rate (the paper's 10 Hz)
physics_hz: 50.0
camera: torcs                # 280x210, the affordance net's view
max_sim_s_per_km: 600.0
device: cpu
torch_threads: 0             # CPU threads of the net (0: torch's default, one per core; benchmarks/README.md)
video_every: 1
video_from_s: 0.0          # video only from this simulated second ...
video_to_s: 0.0            # ... to this one (0: to the end): a clip of one moment
angle_smoothing: 0.0         # convnet: EMA weight of the previous `angle` estimate (0: none; docs/driving.md)
mirror_tta: null             # beyond the paper: the net also reads each frame flipped, outputs mirrored back and averaged (docs/driving.md); null: as the net was shipped (its checkpoint says), true / false: always / never
blind_spot: false            # beyond the paper: a blind-spot sensor vetoes lane changes into an occupied side
blind_spot_behind_m: 10.0    # its zone along the road: from this far behind the host's rear ...
blind_spot_ahead_m: 2.0      # ... to this far ahead of its front (m)
