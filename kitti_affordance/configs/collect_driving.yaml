# collect_driving settings (kitti_affordance.driving.collect.CollectConfig; SI units, every key optional)
episode_steps: 600          # control steps per road (60 s at 10 Hz)
record_every: 3             # keep every n-th control step
split_cycle: [train, train, train, val, test, train, train, train, train, test]  # split of episode e: [e % 10]; road e from default_rng([seed, e])
density_max: 20.0           # traffic density drawn uniform in [0, this] cars/km/lane
drift_prob: 0.01            # per step: start a steering drift
drift_steer: [0.01, 0.03]   # rad, either side
drift_s: [1.0, 3.0]
close_prob: 0.03            # per step: start a close approach
close_factor: 2.5           # distances fed to the controller are multiplied by this
close_s: [3.0, 6.0]
jitter: 0.5
test_textures_mod: 8        # texture ids ≡ 7 (mod 8) are test-only
test_shapes: [4]            # coupe: test-only body shape
test_colours: 4             # the last 4 palette colours are test-only
val_held_out: false         # true: val roads hold out textures ≡ 6 (mod 8) and val_colours of their own too
val_colours: 2              # with val_held_out: the 2 palette colours before the test-only ones (val and test only)
view_prob: 0.5              # share of recorded frames rendered from a turned and shifted pose (0: none)
view_angle: 0.3             # rad: heading offset uniform in ±this
view_shift: 1.2             # m: lateral offset uniform in ±this (kept on the road)
