"""An HDL-64E-like LiDAR ray-cast against the ground plane and the vehicles' boxes.

LiDAR frame (SPEC §1): x forward, y left, z up (m), origin ``height`` m above the host origin
(the host frame's origin is the LiDAR origin dropped to the ground). 64 beams evenly spaced
from +2° to −24.8° elevation, one column every ``azimuth_step_deg`` over 360°, returns up to
``max_range`` m. Ground: ray/plane z = 0. Vehicles: ray/oriented-box slab test against each
vehicle's full box (the labelled box), only for the azimuth columns the box covers. Range noise
is Gaussian, clipped to ``±noise_clip`` m along the ray. Intensity (0–1): asphalt ≈ 0.2 and
vehicles 0.3–0.9 by paint brightness and incidence, both falling with range. Guard rails and
markings are not seen by the LiDAR.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kitti_affordance.sim.scene import Scene


@dataclass(frozen=True)
class LidarSpec:
    """Beam layout and noise of the simulated LiDAR (degrees, metres)."""

    n_beams: int = 64
    elevation_max_deg: float = 2.0
    elevation_min_deg: float = -24.8
    azimuth_step_deg: float = 0.2
    max_range: float = 120.0
    height: float = 1.73
    range_noise: float = 0.008
    noise_clip: float = 0.02


class Lidar:
    """Casts a :class:`LidarSpec`'s rays into scenes; ray directions are precomputed."""

    def __init__(self, spec: LidarSpec = LidarSpec()) -> None:
        self.spec = spec
        elev = np.deg2rad(np.linspace(spec.elevation_max_deg, spec.elevation_min_deg, spec.n_beams))
        n_az = int(round(360.0 / spec.azimuth_step_deg))
        self.azimuth = np.arange(n_az) * (2 * np.pi / n_az) - np.pi  # rad, CCW from LiDAR x
        ce, se = np.cos(elev), np.sin(elev)
        self.dirs = np.stack([ce[:, None] * np.cos(self.azimuth)[None, :],
                              ce[:, None] * np.sin(self.azimuth)[None, :],
                              np.repeat(se[:, None], n_az, axis=1)], axis=-1)  # beams × az × 3

    def scan(self, scene: Scene, rng: np.random.Generator, return_hits: bool = False):
        """N×4 float32 ``(x, y, z, intensity)`` in the LiDAR frame (m).

        With ``return_hits`` also the N int array of what each return hit: vehicle index
        ``k`` of ``scene.vehicles``, or −1 for the ground.
        """
        spec = self.spec
        d = self.dirs
        t_best = np.full(d.shape[:2], np.inf)
        hit = np.full(d.shape[:2], -2, np.int64)
        cos_inc = np.zeros(d.shape[:2])
        down = -d[..., 2]
        ground = down > 1e-9
        t_ground = np.where(ground, spec.height / np.where(ground, down, 1.0), np.inf)
        t_best[ground] = t_ground[ground]
        hit[ground] = -1
        cos_inc[ground] = down[ground]
        veh = scene.vehicles
        hx, hy, hyaw = scene.host_pose
        ch, sh = np.cos(hyaw), np.sin(hyaw)
        if len(veh):
            # vehicles in the LiDAR frame: centre, yaw
            dx, dy = veh.xy[:, 0] - hx, veh.xy[:, 1] - hy
            cx, cy = ch * dx + sh * dy, -sh * dx + ch * dy
            vyaw = veh.yaw - hyaw
            foot = veh.footprints()
            fx = ch * (foot[..., 0] - hx) + sh * (foot[..., 1] - hy)
            fy = -sh * (foot[..., 0] - hx) + ch * (foot[..., 1] - hy)
            centre_az = np.arctan2(cy, cx)
            rel = np.angle(np.exp(1j * (np.arctan2(fy, fx) - centre_az[:, None])))
            for k in range(len(veh)):  # one vectorised slab test per vehicle
                if np.hypot(cx[k], cy[k]) - veh.lwh[k, :2].max() > spec.max_range:
                    continue
                lo, hi = rel[k].min() - 1e-3, rel[k].max() + 1e-3
                col_rel = np.angle(np.exp(1j * (self.azimuth - centre_az[k])))
                cols = np.flatnonzero((col_rel >= lo) & (col_rel <= hi))
                if not len(cols):
                    continue
                dk = d[:, cols]
                c, s = np.cos(vyaw[k]), np.sin(vyaw[k])
                # ray origin and direction in the box frame (x along l, y along w, z up from ground)
                ox, oy, oz = c * (0 - cx[k]) + s * (0 - cy[k]), -s * (0 - cx[k]) + c * (0 - cy[k]), spec.height
                bx = c * dk[..., 0] + s * dk[..., 1]
                by = -s * dk[..., 0] + c * dk[..., 1]
                bz = dk[..., 2]
                l, w, h = veh.lwh[k]
                t_near = np.zeros(bx.shape)
                t_far = np.full(bx.shape, np.inf)
                normal_axis = np.zeros(bx.shape, np.int64)
                for axis, (o, b, lo_b, hi_b) in enumerate(((ox, bx, -l / 2, l / 2), (oy, by, -w / 2, w / 2),
                                                           (oz, bz, 0.0, h))):
                    with np.errstate(divide="ignore", invalid="ignore"):
                        inv = 1.0 / b
                        t1, t2 = (lo_b - o) * inv, (hi_b - o) * inv
                    parallel = np.abs(b) < 1e-12
                    outside = parallel & ((o < lo_b) | (o > hi_b))
                    tn = np.where(parallel, -np.inf, np.minimum(t1, t2))
                    tf = np.where(parallel, np.inf, np.maximum(t1, t2))
                    tf = np.where(outside, -np.inf, tf)
                    normal_axis = np.where(tn > t_near, axis, normal_axis)
                    t_near = np.maximum(t_near, tn)
                    t_far = np.minimum(t_far, tf)
                ok = (t_far >= t_near) & (t_near > 0)
                sub_t = t_best[:, cols]
                better = ok & (t_near < sub_t)
                if better.any():
                    sub_t[better] = t_near[better]
                    t_best[:, cols] = sub_t
                    sub_hit = hit[:, cols]
                    sub_hit[better] = k
                    hit[:, cols] = sub_hit
                    comp = np.choose(normal_axis, (np.abs(bx), np.abs(by), np.abs(bz)))
                    sub_ci = cos_inc[:, cols]
                    sub_ci[better] = comp[better]
                    cos_inc[:, cols] = sub_ci
        keep = (hit >= -1) & (t_best <= spec.max_range)
        t = t_best[keep]
        what = hit[keep]
        noise = np.clip(rng.standard_normal(t.shape) * spec.range_noise, -spec.noise_clip, spec.noise_clip)
        # ground hits keep z = 0 exactly up to noise along the ray; vehicle hits stay on their faces ± noise
        t = np.maximum(t + noise, 0.0)
        pts = d[keep] * t[:, None]  # the rays start at the LiDAR origin
        inten = np.where(what < 0, 0.2 + 0.1 * cos_inc[keep], 0.0)
        if len(veh):
            bright = veh.colour.astype(np.float64).mean(axis=1) / 255.0
            vsel = what >= 0
            inten[vsel] = 0.3 + 0.6 * bright[what[vsel]] * cos_inc[keep][vsel]
        inten = inten * np.exp(-t / 200.0)
        out = np.column_stack([pts, inten]).astype(np.float32)
        return (out, what) if return_hits else out
