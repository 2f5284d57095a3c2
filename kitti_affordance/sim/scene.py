"""What the camera and LiDAR see: a road, vehicle boxes and the host pose, plus their palettes.

Vehicle boxes live in the world frame (x, y on the ground, m; z up): centre of the footprint
``xy``, ``yaw`` (rad, CCW from +x, the vehicle's forward direction), size ``l, w, h`` (m; the
box stands on the ground, z from 0 to h), a body shape id into :data:`SHAPES`, an RGB colour
(uint8) and the KITTI class (``Car`` / ``Van``, from the shape). The host pose is the pose of
the host frame of SPEC §1 (the LiDAR origin dropped to the ground) in the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kitti_affordance.sim.road import Road

#: body shapes: name → KITTI class; the renderer's geometry per shape is in render.py
SHAPES: tuple[str, ...] = ("sedan", "hatchback", "estate", "suv", "coupe", "van", "minivan")
SHAPE_CLASS: tuple[str, ...] = ("Car", "Car", "Car", "Car", "Car", "Van", "Van")
#: KITTI-like size ranges per shape, (l_min, l_max, w_min, w_max, h_min, h_max) in m
SHAPE_SIZES: tuple[tuple[float, float, float, float, float, float], ...] = (
    (4.2, 5.0, 1.70, 1.90, 1.40, 1.55),   # sedan
    (3.5, 4.3, 1.60, 1.80, 1.42, 1.60),   # hatchback
    (4.4, 5.0, 1.75, 1.90, 1.45, 1.60),   # estate
    (4.3, 4.9, 1.80, 2.00, 1.60, 1.85),   # suv
    (4.0, 4.6, 1.75, 1.95, 1.40, 1.45),   # coupe
    (4.6, 5.0, 1.85, 2.00, 1.85, 2.00),   # van
    (4.3, 4.9, 1.75, 1.95, 1.65, 1.85),   # minivan
)

#: car paint colours, RGB uint8
PALETTE: np.ndarray = np.array([
    [200, 30, 30], [30, 60, 170], [240, 240, 235], [25, 25, 28], [150, 152, 158], [90, 92, 96],
    [20, 110, 50], [230, 200, 40], [230, 120, 20], [120, 20, 40], [60, 140, 210], [170, 150, 110],
    [100, 60, 30], [80, 30, 120], [200, 80, 150], [20, 150, 150], [190, 190, 200], [140, 20, 20],
    [40, 40, 90], [110, 140, 60], [250, 100, 90], [60, 200, 120], [180, 60, 220], [240, 160, 170],
], dtype=np.uint8)


@dataclass(frozen=True, eq=False)
class Vehicles:
    """N vehicle boxes (world frame): ``xy`` N×2 (m, footprint centre), ``yaw`` N (rad),
    ``lwh`` N×3 (m), ``shape`` N int (index into :data:`SHAPES`), ``colour`` N×3 uint8 RGB."""

    xy: np.ndarray
    yaw: np.ndarray
    lwh: np.ndarray
    shape: np.ndarray
    colour: np.ndarray

    def __post_init__(self) -> None:
        xy = np.asarray(self.xy, dtype=np.float64).reshape(-1, 2)
        n = len(xy)
        object.__setattr__(self, "xy", xy)
        object.__setattr__(self, "yaw", np.asarray(self.yaw, dtype=np.float64).reshape(n))
        object.__setattr__(self, "lwh", np.asarray(self.lwh, dtype=np.float64).reshape(n, 3))
        object.__setattr__(self, "shape", np.asarray(self.shape, dtype=np.int64).reshape(n))
        object.__setattr__(self, "colour", np.asarray(self.colour, dtype=np.uint8).reshape(n, 3))

    def __len__(self) -> int:
        return len(self.xy)

    @property
    def cls(self) -> list[str]:
        """KITTI class of each vehicle (``Car`` or ``Van``)."""
        return [SHAPE_CLASS[int(i)] for i in self.shape]

    @classmethod
    def empty(cls) -> "Vehicles":
        return cls(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 3)), np.zeros(0, int), np.zeros((0, 3), np.uint8))

    def footprints(self) -> np.ndarray:
        """N×4×2 ground corners (world, m): front-left, front-right, rear-right, rear-left."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        hl, hw = self.lwh[:, 0] / 2, self.lwh[:, 1] / 2
        fx = np.array([1, 1, -1, -1])[None, :] * hl[:, None]
        fy = np.array([1, -1, -1, 1])[None, :] * hw[:, None]
        x = self.xy[:, 0:1] + c[:, None] * fx - s[:, None] * fy
        y = self.xy[:, 1:2] + s[:, None] * fx + c[:, None] * fy
        return np.stack([x, y], axis=-1)


@dataclass(frozen=True, eq=False)
class Scene:
    """A road, its vehicles and the host pose ``(x, y, yaw)`` (world, m / rad) of the host frame
    origin; ``host_s`` is the host's Frenet ``s`` (m) when known (saves a nearest-point search)."""

    road: Road
    vehicles: Vehicles
    host_pose: tuple[float, float, float]
    host_s: float | None = None

    def host_frenet_s(self) -> float:
        """Frenet ``s`` (m) of the host origin."""
        if self.host_s is not None:
            return float(self.host_s)
        s, _ = self.road.world_to_frenet(np.array([self.host_pose[:2]]))
        return float(s[0])


def vehicles_from_frenet(road: Road, s: np.ndarray, d: np.ndarray, heading_offset: np.ndarray,
                         lwh: np.ndarray, shape: np.ndarray, colour: np.ndarray) -> Vehicles:
    """Place vehicles by Frenet ``s, d`` (m) of their footprint centre and ``heading_offset``
    (rad, relative to the road's heading at ``s``; + = turned left)."""
    s = np.atleast_1d(np.asarray(s, dtype=np.float64))
    xy = road.frenet_to_world(s, d)
    yaw = road.heading(s) + np.asarray(heading_offset, dtype=np.float64)
    return Vehicles(xy, yaw, lwh, shape, colour)


def host_pose_from_frenet(road: Road, s: float, d: float, heading_offset: float = 0.0) -> tuple[float, float, float]:
    """World pose ``(x, y, yaw)`` of a host at Frenet ``(s, d)`` with ``heading_offset`` (rad)."""
    xy = road.frenet_to_world(s, d)[0]
    return float(xy[0]), float(xy[1]), float(road.heading(s)[0] + heading_offset)


def scene_from_frenet(road: Road, host_s: float, host_d: float, host_heading_offset: float,
                      s: np.ndarray, d: np.ndarray, heading_offset: np.ndarray, lwh: np.ndarray,
                      shape: np.ndarray, colour: np.ndarray) -> Scene:
    """A :class:`Scene` from Frenet placements of the host and the vehicles (see above)."""
    return Scene(road, vehicles_from_frenet(road, s, d, heading_offset, lwh, shape, colour),
                 host_pose_from_frenet(road, host_s, host_d, host_heading_offset), float(host_s))


def draw_vehicle_attributes(rng: np.random.Generator, n: int, shapes: np.ndarray | None = None,
                            colours: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Draw ``n`` vehicles' ``(lwh N×3 m, shape N, colour N×3 uint8)`` from the allowed shape
    ids and palette indices (all when ``None``), sizes uniform in the shape's KITTI-like range."""
    shapes = np.arange(len(SHAPES)) if shapes is None else np.asarray(shapes)
    colours = np.arange(len(PALETTE)) if colours is None else np.asarray(colours)
    shape = rng.choice(shapes, size=n)
    colour_idx = rng.choice(colours, size=n)
    rng_size = np.array(SHAPE_SIZES)[shape] if n else np.zeros((0, 6))
    u = rng.random((n, 3))
    lwh = rng_size[:, 0::2] + u * (rng_size[:, 1::2] - rng_size[:, 0::2])
    return lwh, shape.astype(np.int64), PALETTE[colour_idx]
