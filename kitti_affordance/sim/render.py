"""Camera images of a :class:`~kitti_affordance.sim.scene.Scene`: an atlas-mapped ground + OpenCV polygons.

The ground (asphalt, shoulders, markings, gravel, grass) is coloured per pixel from each pixel's
Frenet ``(s, d)``: the colours of one 48 m tile of the road's ground in ``(s, d)`` are built once
per road appearance (:func:`ground_atlas`), and each frame maps the ground pixels to atlas cells
and looks them up with one ``cv2.remap``; the sky and the far haze are precomputed per camera.
Vehicles (body, cabin with windows, wheels, tail and head lights) and guard-rail segments are
convex quads filled with OpenCV in painter's order: objects far to near by the distance of their
centre from the camera, back faces culled, each object's parts in a fixed order that is correct
for a box-like car seen from any side; all quads of a frame are culled, shaded and projected
in one batch. Quads crossing the near plane are clipped in 3D. The id buffer draws each
vehicle's labelled 3D box as its silhouette (the convex hull of its projected corners) in the
same order: id ``k + 1`` for vehicle ``k``, :data:`ID_RAIL` for guard rails, 0 for the rest.

Output images are RGB uint8 H×W×3.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from kitti_affordance.sim.camera import Camera
from kitti_affordance.sim.scene import SHAPES, Scene
from kitti_affordance.sim.textures import N_ASPHALT, TEX_SIZE, TEXEL_M, asphalt_textures, grass_texture, wear_texture

ID_RAIL = 65535
NEAR_M = 0.05
_SHIFT = 4  # sub-pixel bits for cv2 polygon filling
_SCALE = float(1 << _SHIFT)
MARKING_HALF_WIDTH_M = 0.075
DASH_M = 3.0  # dashed inner markings: 3 m painted, 9 m gap
RAIL_Z = (0.45, 0.80)
RAIL_STEP_M = 4.0
_SUN = np.array([0.35, 0.45, 0.82]) / np.linalg.norm([0.35, 0.45, 0.82])

# colour roles of vehicle quads
BODY, WINDOW, WHEEL, TAIL, HEAD = 0, 1, 2, 3, 4
_ROLE_RGB = {WINDOW: (45, 55, 68), WHEEL: (22, 22, 24), TAIL: (210, 25, 20), HEAD: (235, 232, 205)}
_UNSHADED = (TAIL, HEAD)

# per shape: beltline z (fraction of h), cabin bottom x range, cabin top x range (fractions of l)
_CABINS = {
    "sedan": (0.63, (-0.32, 0.22), (-0.18, 0.08)),
    "hatchback": (0.62, (-0.46, 0.20), (-0.42, 0.02)),
    "estate": (0.62, (-0.48, 0.22), (-0.46, 0.05)),
    "suv": (0.60, (-0.47, 0.26), (-0.45, 0.10)),
    "coupe": (0.64, (-0.26, 0.20), (-0.10, 0.05)),
    "van": (0.55, (-0.50, 0.38), (-0.50, 0.28)),
    "minivan": (0.57, (-0.49, 0.30), (-0.47, 0.12)),
}
_CLEARANCE = 0.12
_WHEEL_RZ, _WHEEL_RX, _WHEEL_X = 0.21, 0.075, 0.33


def _prism(xb: tuple[float, float], xt: tuple[float, float], yb: float, yt: float,
           z0: float, z1: float, y_in: float | None = None) -> np.ndarray:
    """8×3 vertices: bottom (x1,+y) (x1,−y) (x0,−y) (x0,+y) at z0, top likewise at z1.

    ``y_in`` makes the prism span y ∈ [y_in, yb] (one-sided, for wheels) instead of ±yb.
    """
    ylo_b, ylo_t = (-yb, -yt) if y_in is None else (y_in, y_in)
    b = [(xb[1], yb, z0), (xb[1], ylo_b, z0), (xb[0], ylo_b, z0), (xb[0], yb, z0)]
    t = [(xt[1], yt, z1), (xt[1], ylo_t, z1), (xt[0], ylo_t, z1), (xt[0], yt, z1)]
    return np.array(b + t, dtype=np.float64)


# faces of a prism as (bottom-edge v0, v1, top-edge v1', v0'), named by outward direction
_FACES = {"front": (0, 1, 5, 4), "back": (2, 3, 7, 6), "right": (1, 2, 6, 5), "left": (3, 0, 4, 7),
          "top": (4, 5, 6, 7), "bottom": (3, 2, 1, 0)}


def _quads(verts: np.ndarray, names: tuple[str, ...]) -> list[np.ndarray]:
    """Quads (4×3) of ``verts`` for the named faces, ordered so the normal points outward."""
    centre = verts.mean(axis=0)
    out = []
    for name in names:
        q = verts[list(_FACES[name])]
        n = np.cross(q[1] - q[0], q[3] - q[0])
        if np.dot(n, q.mean(axis=0) - centre) < 0:
            q = q[[1, 0, 3, 2]]  # keep the bottom edge first, flip the winding
        out.append(q)
    return out


def _decal(q: np.ndarray, a: tuple[float, float], b: tuple[float, float], lift: float = 0.004) -> np.ndarray:
    """A quad inside face ``q`` (bilinear ``a`` along the bottom edge, ``b`` upward), lifted outward."""
    def at(u: float, v: float) -> np.ndarray:
        return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3]
    n = np.cross(q[1] - q[0], q[3] - q[0])
    n /= np.linalg.norm(n) + 1e-12
    return np.array([at(a[0], b[0]), at(a[1], b[0]), at(a[1], b[1]), at(a[0], b[1])]) + lift * n


def _template(shape: str) -> tuple[np.ndarray, np.ndarray]:
    """(Q×4×3 quads in unit box coordinates x, y ∈ [−½, ½] (x forward), z ∈ [0, 1]; Q roles),
    in drawing order."""
    belt, cab_b, cab_t = _CABINS[shape]
    quads: list[np.ndarray] = []
    roles: list[int] = []
    wheels = []
    for wx in (-_WHEEL_X, _WHEEL_X):
        for side in (1.0, -1.0):
            wheels.append(_prism((wx - _WHEEL_RX, wx + _WHEEL_RX), (wx - _WHEEL_RX, wx + _WHEEL_RX),
                                 0.5 * side, 0.5 * side, 0.0, 2 * _WHEEL_RZ, y_in=0.36 * side))
    for w in wheels:  # wheel faces hidden by the body where they overlap it
        for q in _quads(w, ("front", "back", "bottom")):
            quads.append(q)
            roles.append(WHEEL)
    body = _prism((-0.5, 0.5), (-0.5, 0.5), 0.5, 0.5, _CLEARANCE, belt)
    body_q = _quads(body, ("front", "back", "right", "left", "top", "bottom"))
    quads += body_q
    roles += [BODY] * len(body_q)
    for w in wheels:  # outer wheel sides (the prism's y = yb face) lie on the body's sides: after it
        quads += _quads(w, ("left",))
        roles.append(WHEEL)
    cabin = _prism(cab_b, cab_t, 0.47, 0.40, belt, 1.0)
    cabin_q = _quads(cabin, ("front", "back", "right", "left", "top"))
    quads += cabin_q
    roles += [BODY] * len(cabin_q)
    for q in cabin_q[:4]:  # windows on the four cabin sides
        quads.append(_decal(q, (0.07, 0.93), (0.12, 0.85)))
        roles.append(WINDOW)
    front_q, back_q = body_q[0], body_q[1]
    for a in ((0.05, 0.22), (0.78, 0.95)):
        quads.append(_decal(back_q, a, (0.62, 0.88)))
        roles.append(TAIL)
        quads.append(_decal(front_q, a, (0.60, 0.85)))
        roles.append(HEAD)
    return np.array(quads), np.array(roles)


_TEMPLATES = [_template(name) for name in SHAPES]


_TEMPLATE_QUADS = np.stack([t[0] for t in _TEMPLATES])  # shapes × Q × 4 × 3 (unit box coordinates)
_TEMPLATE_ROLES = _TEMPLATES[0][1]
assert all(np.array_equal(t[1], _TEMPLATE_ROLES) for t in _TEMPLATES)  # one part layout for every shape
# the labelled box's 8 corners (unit box coordinates) and its 12 edges
_BOX_CORNERS = _prism((-0.5, 0.5), (-0.5, 0.5), 0.5, 0.5, 0.0, 1.0)
_BOX_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]])
_RAIL_RGB = (172.0, 172.0, 176.0)
_ROLE_TABLE = np.array([(0, 0, 0)] + [_ROLE_RGB[r] for r in (WINDOW, WHEEL, TAIL, HEAD)], np.float64)
# per template quad: the normal (q1 − q0) × (q3 − q0) and the centroid, in unit box coordinates
_TEMPLATE_NORMALS = np.cross(_TEMPLATE_QUADS[:, :, 1] - _TEMPLATE_QUADS[:, :, 0],
                             _TEMPLATE_QUADS[:, :, 3] - _TEMPLATE_QUADS[:, :, 0])
_TEMPLATE_CENTROIDS = _TEMPLATE_QUADS.mean(axis=2)
_TEMPLATE_FLAT = np.isin(_TEMPLATE_ROLES, _UNSHADED)  # tail and head lights: unshaded


def _mat3(pts: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``m @ p`` for every 3-vector ``p`` of ``pts`` (…×3), as one matrix product (``pts @ m.T``
    on a 3-D array loops over small products)."""
    return (pts.reshape(-1, 3) @ m.T).reshape(pts.shape[:-1] + (m.shape[0],))


def _min4(a: np.ndarray) -> np.ndarray:
    """Minimum over the 4 vertices (axis 1) of a P×4 array (faster than ``min(axis=1)``)."""
    return np.minimum(np.minimum(a[:, 0], a[:, 1]), np.minimum(a[:, 2], a[:, 3]))


def _max4(a: np.ndarray) -> np.ndarray:
    """Maximum over the 4 vertices (axis 1) of a P×4 array."""
    return np.maximum(np.maximum(a[:, 0], a[:, 1]), np.maximum(a[:, 2], a[:, 3]))

# ground atlas: one tile of the road's ground colours in Frenet (s, d), looked up per pixel
ATLAS_RES_D_M = 0.025  # m per atlas column across the road (markings are 0.15 m wide)
ATLAS_PERIOD_S_M = 48.0  # m: the 16 m texture tile and the 12 m dash cycle both repeat
_TILE_M = TEX_SIZE * TEXEL_M  # 16 m: textures repeat every tile along s and d
_GRAVEL_M = 1.2  # gravel strip beyond the shoulders of guard-rail roads
_ATLASES: dict[tuple, tuple[np.ndarray, float]] = {}
_ATLAS_CACHE = 8


def ground_atlas(road) -> tuple[np.ndarray, float]:
    """``(A, d0)``: the ground colours of ``road`` (before haze) as an S×D×3 uint8 RGB tile in
    Frenet coordinates, row ``i`` ↔ ``s ∈ [i, i+1)·TEXEL_M`` (mod :data:`ATLAS_PERIOD_S_M`),
    column ``j`` ↔ ``d ∈ d0 + [j, j+1)·ATLAS_RES_D_M`` (m); the first and last
    :data:`_TILE_M` metres of columns are grass, which repeats every ``_TILE_M`` beyond them.

    Classes (from ``d``, the dash phase of ``s`` and the wear texture): lane asphalt, shoulder,
    markings (dashed 3 m on / 9 m off inside, solid at the edges, worn), gravel, grass.
    Built once per road appearance and cached.
    """
    key = (road.n_lanes, road.lane_width, road.shoulder_width, road.roadside, road.texture_id, road.darkness,
           road.marking_wear)
    hit = _ATLASES.get(key)
    if hit is not None:
        return hit
    lw, n_l, width, sh = road.lane_width, road.n_lanes, road.width, road.shoulder_width
    d0 = _TILE_M * np.floor((-sh - _GRAVEL_M - _TILE_M) / _TILE_M)
    d1 = _TILE_M * np.ceil((width + sh + _GRAVEL_M + _TILE_M) / _TILE_M)
    n_d = int(round((d1 - d0) / ATLAS_RES_D_M))
    n_s = int(round(ATLAS_PERIOD_S_M / TEXEL_M))
    d = (d0 + (np.arange(n_d) + 0.5) * ATLAS_RES_D_M)[None, :]  # cell centres
    s = ((np.arange(n_s) + 0.5) * TEXEL_M)[:, None]
    # classes: 0 lane asphalt, 1 shoulder, 2 marking, 3 gravel, 4 grass
    cls = np.full((n_s, n_d), 4, np.uint8)
    if road.roadside == "guardrail":
        cls[:, ((d > -sh - _GRAVEL_M) & (d < width + sh + _GRAVEL_M))[0]] = 3
    cls[:, ((d >= -sh) & (d <= width + sh))[0]] = 1
    cls[:, ((d >= 0) & (d <= width))[0]] = 0
    iu = np.floor(s * (1.0 / TEXEL_M)).astype(np.int64) & (TEX_SIZE - 1)
    iv = np.floor(d * (1.0 / TEXEL_M)).astype(np.int64) & (TEX_SIZE - 1)
    tidx = iu * TEX_SIZE + iv
    k = np.rint(d * (1.0 / lw))
    line = (np.abs(d - k * lw) < MARKING_HALF_WIDTH_M) & (k >= 0) & (k <= n_l)
    inner = (k > 0) & (k < n_l)
    dashed = (np.floor(s * (1.0 / DASH_M)).astype(np.int64) & 3) == 0  # DASH_M on, 3 DASH_M off
    paint = line & (~inner | dashed) & (wear_texture().ravel().take(tidx) >= road.marking_wear)
    cls[paint] = 2
    grey = 125.0 - 70.0 * road.darkness
    palette = np.array([[grey, grey, grey * 1.02], [grey * 1.12, grey * 1.1, grey * 1.05], [228, 228, 220],
                        [140, 132, 118], [72, 112, 48]], np.float32)
    asphalt = asphalt_textures()[road.texture_id % N_ASPHALT].ravel()
    tex = np.where(cls <= 1, asphalt.take(tidx), grass_texture().ravel().take(tidx))
    tex[cls == 2] = 1.0
    atlas = np.clip(palette[cls] * tex[..., None] + 0.5, 0, 255).astype(np.uint8)
    if len(_ATLASES) >= _ATLAS_CACHE:
        _ATLASES.pop(next(iter(_ATLASES)))
    _ATLASES[key] = (atlas, float(d0))
    return atlas, float(d0)


_REF_STEP_M = 2.0
_REF_TABLES: dict = {}


def _reference_table(road) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(s, xy, heading)`` of ``road``'s reference line every :data:`_REF_STEP_M` m from
    100 m before its start to 600 m past its end (world frame, m / rad); cached per reference
    line (sections and start pose: equal roads drawn anew for each frame share one table)."""
    key = (road.sections, road.x0, road.y0, road.heading0)
    hit = _REF_TABLES.get(key)
    if hit is None:
        grid = np.arange(-100.0, road.length + 600.0, _REF_STEP_M)
        hit = (grid, road.frenet_to_world(grid, 0.0), road.heading(grid))
        if len(_REF_TABLES) >= _ATLAS_CACHE:
            _REF_TABLES.pop(next(iter(_REF_TABLES)))
        _REF_TABLES[key] = hit
    return hit


@lru_cache(maxsize=4)
def _noise_bank(h: int, w: int) -> np.ndarray:
    """(2h)×(2w)×3 int16 Gaussian noise, 16 × N(0, 1), from a fixed seed (made once per size)."""
    rng = np.random.default_rng(_NOISE_SEED)
    return np.clip(np.rint(rng.standard_normal((2 * h, 2 * w, 3), dtype=np.float32) * 16.0), -127, 127
                   ).astype(np.int16)


_NOISE_SEED = 20151


@dataclass(frozen=True)
class Jitter:
    """Image jitter: per-channel ``gain`` (3 factors), ``brightness`` factor, Gaussian ``blur``
    sigma (px, 0 = none) and additive ``noise`` sigma (grey levels)."""

    gain: tuple[float, float, float] = (1.0, 1.0, 1.0)
    brightness: float = 1.0
    blur: float = 0.0
    noise: float = 0.0

    @classmethod
    def draw(cls, rng: np.random.Generator, strength: float = 1.0) -> "Jitter":
        """Random jitter; ``strength`` 0 gives none, 1 gives ±6 % colour, ±25 % light, ≤1 px blur."""
        g = 1.0 + strength * rng.uniform(-0.06, 0.06, 3)
        return cls(tuple(float(v) for v in g), float(1.0 + strength * rng.uniform(-0.25, 0.2)),
                   float(strength * rng.uniform(0.0, 1.0) * (rng.random() < 0.5)),
                   float(strength * rng.uniform(0.0, 4.0)))

    def apply(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the jittered copy of an H×W×3 RGB uint8 image.

        Gain and brightness go through a per-channel lookup table, the blur is OpenCV's on
        uint8, and the noise is a window of a fixed (2H)×(2W) Gaussian noise field at an offset
        drawn from ``rng`` (so a frame's noise is independent per pixel and differs between
        frames, without drawing H·W·3 normals per frame)."""
        g = np.asarray(self.gain, np.float64) * self.brightness
        lut = np.clip(np.arange(256.0)[:, None] * g[None, :] + 0.5, 0, 255).astype(np.uint8).reshape(256, 1, 3)
        img = cv2.LUT(np.ascontiguousarray(rgb), lut)
        if self.blur > 0.05:
            img = cv2.GaussianBlur(img, (0, 0), self.blur)
        if self.noise > 0:
            h, w = img.shape[:2]
            bank = _noise_bank(h, w)
            oy, ox = int(rng.integers(0, h + 1)), int(rng.integers(0, w + 1))
            img = cv2.addWeighted(img, 1.0, bank[oy:oy + h, ox:ox + w], self.noise / 16.0, 0.0, dtype=cv2.CV_8U)
        return img


class Renderer:
    """Renders scenes for one camera; per-pixel ground rays are precomputed at construction.

    ``max_distance`` (m) is the farthest ground drawn (beyond: haze); ``fog`` (0–1) the haze
    share at that distance.
    """

    def __init__(self, camera: Camera, max_distance: float = 250.0, fog: float = 0.85) -> None:
        self.camera = camera
        self.max_distance = float(max_distance)
        h, w = camera.height, camera.width
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        rays_cam = np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones_like(u)], -1)
        rays = rays_cam.reshape(-1, 3) @ camera.R_cam_host  # camera → host-local (R is orthonormal)
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        down = -rays[:, 2]
        with np.errstate(divide="ignore"):
            t = np.where(down > 1e-6, camera.up / np.maximum(down, 1e-12), np.inf)
        with np.errstate(invalid="ignore"):
            fwd = camera.forward + t * rays[:, 0]
            lat = camera.left + t * rays[:, 1]
            dist = np.hypot(fwd - camera.forward, lat - camera.left)
        self._rows = abs(camera.roll) < 1e-12  # level camera: one forward distance per image row
        if self._rows:
            fwd_row = fwd.reshape(h, w)[:, 0]
            ground_rows = np.isfinite(fwd_row) & (fwd_row - camera.forward <= self.max_distance)
            self._row0 = int(np.argmax(ground_rows)) if ground_rows.any() else h
            ground = np.zeros((h, w), bool)
            ground[self._row0:] = True
            self._fwd = fwd_row[self._row0:]  # per ground row
            self._lat = lat.reshape(h, w)[self._row0:].astype(np.float32)
            fog_px = fog * np.clip((self._fwd - camera.forward) / self.max_distance, 0, 1) ** 2
            fog_px = np.repeat(fog_px[:, None], w, axis=1)
            self._mask = None
        else:
            self._row0 = 0
            ground = (np.isfinite(t) & (dist <= self.max_distance)).reshape(h, w)
            self._fwd = np.where(ground, fwd.reshape(h, w), camera.forward)  # per pixel
            self._lat = np.where(ground, lat.reshape(h, w), camera.left).astype(np.float32)
            fog_px = fog * np.clip(np.where(ground, dist.reshape(h, w), 0.0) / self.max_distance, 0, 1) ** 2
            self._mask = ground.astype(np.uint8)
        # background: sky gradient above the horizon, haze below it (far ground)
        zenith = np.array([70, 120, 200], np.float32)
        horizon = np.array([205, 215, 228], np.float32)
        self.haze = horizon * 0.97
        up = np.clip(rays[:, 2] * 4.0, 0.0, 1.0)[:, None]
        bg = horizon * (1 - up) + zenith * up
        bg[(rays[:, 2] < 0) & ~ground.ravel()] = self.haze
        self._background = np.clip(bg + 0.5, 0, 255).astype(np.uint8).reshape(h, w, 3)
        # haze as uint8 images: ground · (1 − f) = ground · keep / 255, plus haze · f
        self._keep = np.repeat(np.rint(255.0 * (1.0 - fog_px))[..., None], 3, axis=2).astype(np.uint8)
        self._haze_add = np.clip(np.rint(fog_px[..., None] * self.haze), 0, 255).astype(np.uint8)
        self._K = camera.K
        self._last_road = None
        self._last_tables: tuple = ()

    # ------------------------------------------------------------------ geometry
    def camera_pose(self, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        """(camera centre in the world, 3×3 rotation world → camera) for the scene's host pose."""
        x, y, yaw = scene.host_pose
        c, s = np.cos(yaw), np.sin(yaw)
        cam = self.camera
        centre = np.array([x + c * cam.forward - s * cam.left, y + s * cam.forward + c * cam.left, cam.up])
        r_host_world = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        return centre, cam.R_cam_host @ r_host_world

    def project(self, scene: Scene, pts_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """N×3 world points (m) → (N×2 pixels, N depths in m along the camera's z)."""
        centre, rot = self.camera_pose(scene)
        pc = (np.asarray(pts_world, dtype=np.float64).reshape(-1, 3) - centre) @ rot.T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (pc @ self._K.T)[:, :2] / pc[:, 2:3]
        return uv, pc[:, 2]

    # ------------------------------------------------------------------ ground
    def _tables(self, road) -> tuple:
        """``(ground_atlas(road), _reference_table(road))``, kept for the last road drawn."""
        if road is not self._last_road:  # the same road object as the previous frame: no look-ups
            self._last_tables = ground_atlas(road), _reference_table(road)
            self._last_road = road
        return self._last_tables

    def _ground(self, scene: Scene, img: np.ndarray) -> None:
        """Shade the ground pixels of ``img`` (H×W×3) from their Frenet ``(s, d)``.

        The reference line is tabulated every 2 m ahead of the host in the host-local frame and
        interpolated at each ground row's (or pixel's) forward distance; the foot point is
        first-order. ``(s, d)`` become atlas coordinates and one ``cv2.remap`` (nearest) looks
        the colours up; the haze is a multiply and an add with precomputed uint8 images."""
        road = scene.road
        (atlas, d0), (grid_s, grid_xy, grid_psi) = self._tables(road)
        x, y, yaw = scene.host_pose
        c, s = np.cos(yaw), np.sin(yaw)
        s_host = scene.host_frenet_s()
        i0 = int(np.clip(np.floor((s_host - 30.0 - grid_s[0]) / _REF_STEP_M), 0, len(grid_s) - 2))
        i1 = int(np.clip(np.ceil((s_host + self.max_distance * 1.3 + 30.0 - grid_s[0]) / _REF_STEP_M), i0 + 2,
                         len(grid_s)))
        table_s = grid_s[i0:i1]
        dx, dy = grid_xy[i0:i1, 0] - x, grid_xy[i0:i1, 1] - y
        tx = c * dx + s * dy  # reference line in the host-local frame
        ty = -s * dx + c * dy
        tpsi = grid_psi[i0:i1] - yaw
        inc = np.flatnonzero(np.diff(tx) <= 0)
        if len(inc):  # keep the part where forward distance grows along s
            stop = inc[0] + 1
            tx, ty, tpsi, table_s = tx[:stop], ty[:stop], tpsi[:stop], table_s[:stop]
        s_base = ATLAS_PERIOD_S_M * np.floor(s_host / ATLAS_PERIOD_S_M)
        s_a = np.interp(self._fwd, tx, table_s - s_base)
        y_r = np.interp(self._fwd, tx, ty)
        psi = np.interp(self._fwd, tx, tpsi)
        if self._rows:  # per-row values broadcast along the row
            s_a, y_r, psi = s_a[:, None], y_r[:, None], psi[:, None]
        delta = self._lat - y_r.astype(np.float32)
        # first-order foot point: s = s_a + δ sin ψ, d = δ cos ψ, in atlas cells; −½ makes the
        # nearest-cell rounding of cv2.remap a floor; s wraps over the atlas's period
        n_s = atlas.shape[0]
        map_s = delta * (np.sin(psi) / TEXEL_M).astype(np.float32) + (s_a / TEXEL_M).astype(np.float32)
        map_s -= np.floor(map_s * np.float32(1.0 / n_s)) * np.float32(n_s) + np.float32(0.5)
        map_d = delta * (np.cos(psi) / ATLAS_RES_D_M).astype(np.float32) + np.float32(-d0 / ATLAS_RES_D_M - 0.5)
        n_d = atlas.shape[1]
        period = np.float32(_TILE_M / ATLAS_RES_D_M)
        lo, hi = float(map_d.min()), float(map_d.max())
        if lo < 0.0:  # beyond the atlas: grass, which repeats every tile (x − P⌊x/P⌋, not np.mod: 50× slower)
            m = map_d < 0.0
            x = map_d[m]
            map_d[m] = x - np.floor(x * (1.0 / period)) * period
        if hi > n_d - 1.0:
            m = map_d > n_d - 1.0
            x = map_d[m] - (n_d - period)
            map_d[m] = x - np.floor(x * (1.0 / period)) * period + (n_d - period)
        col = cv2.remap(atlas, map_d, map_s, cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
        col = cv2.multiply(col, self._keep, scale=1.0 / 255.0)
        if self._rows:
            cv2.add(col, self._haze_add, dst=img[self._row0:])
        else:
            cv2.copyTo(cv2.add(col, self._haze_add), self._mask, img)

    # ------------------------------------------------------------------ objects
    def _rail_quads(self, scene: Scene) -> np.ndarray:
        """R×4×3 world quads of guard-rail segments ahead of and around the host."""
        road = scene.road
        if road.roadside != "guardrail":
            return np.zeros((0, 4, 3))
        s0 = np.floor(scene.host_frenet_s() / RAIL_STEP_M) * RAIL_STEP_M
        grid_s, grid_xy, grid_psi = self._tables(road)[1]  # every 2 m: each rail post is a grid point
        step = int(round(RAIL_STEP_M / _REF_STEP_M))
        i0 = int(round((s0 - 2 * RAIL_STEP_M - grid_s[0]) / _REF_STEP_M))
        idx = np.clip(i0 + step * np.arange(int(round((160.0 + 2 * RAIL_STEP_M) / RAIL_STEP_M))), 0, len(grid_s) - 1)
        left = np.column_stack([-np.sin(grid_psi[idx]), np.cos(grid_psi[idx])])  # unit normal, + d
        out = []
        for d in (-road.shoulder_width - 0.6, road.width + road.shoulder_width + 0.6):  # two sides
            p = grid_xy[idx] + d * left
            a, b = p[:-1], p[1:]
            z0 = np.full(len(a), RAIL_Z[0])
            z1 = np.full(len(a), RAIL_Z[1])
            out.append(np.stack([np.column_stack([a, z0]), np.column_stack([b, z0]),
                                 np.column_stack([b, z1]), np.column_stack([a, z1])], axis=1))
        return np.concatenate(out)

    def _box_corners(self, scene: Scene) -> np.ndarray:
        """N×8×3 world corners of the vehicles' labelled boxes."""
        veh = scene.vehicles
        local = _BOX_CORNERS[None] * veh.lwh[:, None, :]
        c, s = np.cos(veh.yaw)[:, None], np.sin(veh.yaw)[:, None]
        wx = veh.xy[:, 0, None] + c * local[..., 0] - s * local[..., 1]
        wy = veh.xy[:, 1, None] + s * local[..., 0] + c * local[..., 1]
        return np.stack([wx, wy, local[..., 2]], axis=-1)

    def _order(self, scene: Scene, centre: np.ndarray, rail_centres: np.ndarray) -> np.ndarray:
        """Painter's order of the items (rails 0..R−1, then vehicles R..R+N−1): far to near by
        the distance of their centre from the camera (ties: rails first, then by index)."""
        veh = scene.vehicles
        cv = np.column_stack([veh.xy, veh.lwh[:, 2] / 2]) - centre
        cr = rail_centres - centre
        dist = np.concatenate([np.einsum("ij,ij->i", cr, cr), np.einsum("ij,ij->i", cv, cv)])
        return np.argsort(-dist, kind="stable")

    def _to_pixels(self, pc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Camera-frame quads P×4×3 → (P×4×2 int32 fixed-point pixels, all-in-front mask, drawable
        mask: not all behind, and (for quads in front) overlapping the image without overflow)."""
        z = pc[..., 2]
        zmin, zmax = _min4(z), _max4(z)
        front = zmin > NEAR_M
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            uv = _mat3(pc, self._K[:2] * _SCALE) / np.where(z > NEAR_M, z, 1.0)[..., None]
        u, v = uv[..., 0], uv[..., 1]
        umin, umax, vmin, vmax = _min4(u), _max4(u), _min4(v), _max4(v)
        w, h = self.camera.width * _SCALE, self.camera.height * _SCALE
        ok = np.maximum(np.maximum(-umin, umax), np.maximum(-vmin, vmax)) < 2**30
        seen = (umax >= -_SCALE) & (umin <= w) & (vmax >= -_SCALE) & (vmin <= h)
        draw = (zmax > NEAR_M) & (~front | (ok & seen))
        front &= ok
        pix = np.rint(np.where(front[:, None, None], uv, 0.0)).astype(np.int32)
        return pix, front, draw

    def _clipped(self, poly: np.ndarray) -> np.ndarray | None:
        """Fixed-point pixels of a camera-frame polygon clipped to the near plane (None: nothing left)."""
        cut = _clip_near(poly)
        if len(cut) < 3:
            return None
        p = np.round((cut @ self._K.T)[:, :2] / cut[:, 2:3] * _SCALE)
        if not np.all(np.abs(p) < 2**30):
            return None
        return p.astype(np.int32)

    def _draw_colour(self, scene: Scene, img: np.ndarray) -> None:
        """Vehicles (shaded parts) and guard rails into ``img``, far to near.

        Culling and shading use each template quad's normal and centroid scaled to the vehicle
        ((S a) × (S b) = det S · S⁻¹ (a × b) for the diagonal size matrix S), so only the vertices
        of front-facing quads are transformed and projected."""
        centre, rot = self.camera_pose(scene)
        veh = scene.vehicles
        rails = self._rail_quads(scene)
        n_r, n_v = len(rails), len(veh)
        if n_r + n_v == 0:
            return
        verts, items, colours = [], [], []
        rail_centres = rails.mean(axis=1) if n_r else np.zeros((0, 3))
        if n_r:
            nr = np.cross(rails[:, 1] - rails[:, 0], rails[:, 3] - rails[:, 0])
            sun = np.abs(nr @ _SUN) / (np.linalg.norm(nr, axis=1) + 1e-12)
            verts.append(rails)
            items.append(np.arange(n_r))
            colours.append(np.asarray(_RAIL_RGB)[None, :] * (0.45 + 0.55 * sun)[:, None])
        if n_v:
            l, w, h = veh.lwh[:, 0:1], veh.lwh[:, 1:2], veh.lwh[:, 2:3]
            shape = veh.shape
            c, s = np.cos(veh.yaw)[:, None], np.sin(veh.yaw)[:, None]
            nu = _TEMPLATE_NORMALS[shape]  # N×Q×3
            nx, ny, nz = nu[..., 0] * (w * h), nu[..., 1] * (l * h), nu[..., 2] * (l * w)
            nwx, nwy = c * nx - s * ny, s * nx + c * ny
            cu = _TEMPLATE_CENTROIDS[shape]
            cx, cy, cz = cu[..., 0] * l, cu[..., 1] * w, cu[..., 2] * h
            tx = centre[0] - (veh.xy[:, 0:1] + c * cx - s * cy)
            ty = centre[1] - (veh.xy[:, 1:2] + s * cx + c * cy)
            vis = nwx * tx + nwy * ty + nz * (centre[2] - cz) > 1e-9
            k, q = np.nonzero(vis)  # front-facing parts, vehicle by vehicle in template order
            norm = np.sqrt(nwx[k, q] ** 2 + nwy[k, q] ** 2 + nz[k, q] ** 2) + 1e-12
            sun = (nwx[k, q] * _SUN[0] + nwy[k, q] * _SUN[1] + nz[k, q] * _SUN[2]) / norm
            roles = _TEMPLATE_ROLES[q]
            light = np.where(_TEMPLATE_FLAT[q], 1.0, 0.45 + 0.55 * np.clip(sun, 0.0, 1.0))
            rgb = np.where((roles == BODY)[:, None], veh.colour[k].astype(np.float64), _ROLE_TABLE[roles])
            local = _TEMPLATE_QUADS[shape[k], q] * veh.lwh[k][:, None, :]  # P×4×3
            ck, sk = c[k], s[k]
            wx = veh.xy[k, 0:1] + ck * local[..., 0] - sk * local[..., 1]
            wy = veh.xy[k, 1:2] + sk * local[..., 0] + ck * local[..., 1]
            verts.append(np.stack([wx, wy, local[..., 2]], axis=-1))
            items.append(n_r + k)
            colours.append(rgb * light[:, None])
        order = self._order(scene, centre, rail_centres)
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        item = np.concatenate(items)
        seq = np.argsort(rank[item], kind="stable")  # far items first, parts in template order
        pc = _mat3(np.concatenate(verts)[seq] - centre, rot)
        self._fill_sequence(img, pc, np.concatenate(colours)[seq])

    def _fill_sequence(self, img: np.ndarray, pc: np.ndarray, colours: np.ndarray) -> None:
        """Fill camera-frame quads ``pc`` (P×4×3) in their order with ``colours`` (P×3 or P)
        (near-plane clipped, those outside the image skipped): one OpenCV call per drawn quad."""
        pix, front, draw = self._to_pixels(pc)
        sel = np.flatnonzero(draw)
        polys = list(pix[sel])
        for j in np.flatnonzero(~front[sel]).tolist():  # quads crossing the near plane (rare)
            polys[j] = self._clipped(pc[sel[j]])
        fill, line = cv2.fillConvexPoly, cv2.LINE_8
        for poly, colour in zip(polys, colours[sel].tolist()):  # one polygon per iteration, painter's order
            if poly is not None:
                fill(img, poly, colour, line, _SHIFT)

    def box_hulls(self, scene: Scene) -> list[np.ndarray | None]:
        """Per vehicle, its labelled 3D box's silhouette: the convex hull (K×2 int32 pixels in
        1/16 px fixed point) of the box clipped to the near plane, or None when nothing is in front."""
        veh = scene.vehicles
        if not len(veh):
            return []
        centre, rot = self.camera_pose(scene)
        pc = _mat3(self._box_corners(scene) - centre, rot)  # N×8×3 camera frame
        z = pc[..., 2]
        front, behind = (z > NEAR_M).all(axis=1), (z <= NEAR_M).all(axis=1)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            uv = np.rint(_mat3(pc, self._K[:2] * _SCALE) / np.where(z > NEAR_M, z, 1.0)[..., None])
        ok = (np.abs(uv) < 2**30).all(axis=(1, 2))
        behind |= front & ~ok
        pix = np.where(ok[:, None, None], uv, 0.0).astype(np.int32)
        out: list[np.ndarray | None] = []
        for k in range(len(veh)):  # one vehicle per iteration (8 corners each)
            if behind[k]:
                out.append(None)
                continue
            if front[k]:
                pts = pix[k]
            else:  # corners in front plus the near-plane crossings of the box edges
                a, b = pc[k, _BOX_EDGES[:, 0]], pc[k, _BOX_EDGES[:, 1]]
                za, zb = a[:, 2], b[:, 2]
                cross = (za > NEAR_M) != (zb > NEAR_M)
                t = (NEAR_M - za[cross]) / (zb[cross] - za[cross])
                poly = np.concatenate([pc[k][pc[k, :, 2] > NEAR_M], a[cross] + t[:, None] * (b[cross] - a[cross])])
                p = np.round((poly @ self._K.T)[:, :2] / poly[:, 2:3] * _SCALE)
                if not np.all(np.abs(p) < 2**30):
                    out.append(None)
                    continue
                pts = p.astype(np.int32)
            out.append(cv2.convexHull(pts).reshape(-1, 2))
        return out

    # ------------------------------------------------------------------ public
    def render(self, scene: Scene, jitter: Jitter | None = None, rng: np.random.Generator | None = None) -> np.ndarray:
        """RGB uint8 H×W×3 image of ``scene`` (``jitter`` applied with noise from ``rng``)."""
        img = self._background.copy()
        self._ground(scene, img)
        self._draw_colour(scene, img)
        if jitter is not None:
            img = jitter.apply(img, rng if rng is not None else np.random.default_rng(0))
        return img

    def render_ids(self, scene: Scene) -> np.ndarray:
        """H×W uint16 id buffer of the vehicles' labelled 3D boxes (``k + 1``), rails
        (:data:`ID_RAIL`) and nothing (0), with the painter's order of :meth:`render`."""
        ids = np.zeros((self.camera.height, self.camera.width), np.uint16)
        centre, rot = self.camera_pose(scene)
        rails = self._rail_quads(scene)
        n_r = len(rails)
        hulls = self.box_hulls(scene)
        if n_r:
            rail_pc = _mat3(rails - centre, rot)
            rail_pix, rail_front, rail_draw = self._to_pixels(rail_pc)
        order = self._order(scene, centre, rails.mean(axis=1) if n_r else np.zeros((0, 3)))
        for i in order.tolist():  # one rail segment or one vehicle silhouette per iteration
            if i >= n_r:
                hull = hulls[i - n_r]
                if hull is not None:
                    cv2.fillConvexPoly(ids, hull, i - n_r + 1, cv2.LINE_8, _SHIFT)
            elif rail_draw[i]:
                p = rail_pix[i] if rail_front[i] else self._clipped(rail_pc[i])
                if p is not None:
                    cv2.fillConvexPoly(ids, p, ID_RAIL, cv2.LINE_8, _SHIFT)
        return ids

    def render_box_alone(self, scene: Scene, k: int) -> np.ndarray:
        """H×W bool mask of vehicle ``k``'s labelled box as if nothing occluded it."""
        mask = np.zeros((self.camera.height, self.camera.width), np.uint8)
        hull = self.box_hulls(scene)[k]
        if hull is not None:
            cv2.fillConvexPoly(mask, hull, 1, cv2.LINE_8, _SHIFT)
        return mask.astype(bool)

    def hull_window(self, hull: np.ndarray) -> tuple[np.ndarray, int, int]:
        """``(mask, x0, y0)``: the silhouette ``hull`` (from :meth:`box_hulls`) rasterised into
        its own bounding window of the image (bool, pixel ``(x0, y0)`` at its top left); the
        same pixels as :meth:`render_box_alone`, which fills the whole image."""
        w, h = self.camera.width, self.camera.height
        lo, hi = hull.min(axis=0) >> _SHIFT, (hull.max(axis=0) >> _SHIFT) + 2
        x0, y0 = int(np.clip(lo[0] - 1, 0, w)), int(np.clip(lo[1] - 1, 0, h))
        x1, y1 = int(np.clip(hi[0], 0, w)), int(np.clip(hi[1], 0, h))
        mask = np.zeros((max(y1 - y0, 0), max(x1 - x0, 0)), np.uint8)
        if mask.size:
            shift = np.array([x0, y0], np.int32) << _SHIFT
            cv2.fillConvexPoly(mask, hull - shift, 1, cv2.LINE_8, _SHIFT)
        return mask.astype(bool), x0, y0


def _clip_near(poly: np.ndarray) -> np.ndarray:
    """Clip a convex polygon (camera frame, M×3) to ``z ≥ NEAR_M`` (Sutherland–Hodgman, one plane)."""
    out = []
    n = len(poly)
    for i in range(n):  # ≤ 4 edges
        a, b = poly[i], poly[(i + 1) % n]
        ina, inb = a[2] >= NEAR_M, b[2] >= NEAR_M
        if ina:
            out.append(a)
        if ina != inb:
            t = (NEAR_M - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out) if out else np.zeros((0, 3))
