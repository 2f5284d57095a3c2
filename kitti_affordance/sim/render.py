"""Camera images of a :class:`~kitti_affordance.sim.scene.Scene`: numpy ground + OpenCV polygons.

The ground (asphalt, shoulders, markings, gravel, grass) is shaded per pixel from each pixel's
Frenet ``(s, d)``; the sky and far haze are precomputed per camera. Vehicles (body, cabin with
windows, wheels, tail and head lights) and guard-rail segments are convex quads filled with
OpenCV in painter's order: objects far to near by the distance of their centre from the camera,
back faces culled, each object's parts in a fixed order that is correct for a box-like car seen
from any side. Quads crossing the near plane are clipped in 3D. The optional id buffer draws
each vehicle's labelled 3D box (its 8 corners) in the same order: id ``k + 1`` for vehicle
``k``, :data:`ID_RAIL` for guard rails, 0 for the rest.

Output images are RGB uint8 H×W×3.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from kitti_affordance.sim.camera import Camera
from kitti_affordance.sim.scene import SHAPES, Scene
from kitti_affordance.sim.textures import TEX_SIZE, TEXEL_M, asphalt_textures, grass_texture, wear_texture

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
# the labelled box: 6 faces of the full unit box
_BOX = np.array(_quads(_prism((-0.5, 0.5), (-0.5, 0.5), 0.5, 0.5, 0.0, 1.0),
                       ("front", "back", "right", "left", "top", "bottom")))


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
        """Return the jittered copy of an RGB uint8 image (noise drawn from ``rng``)."""
        img = rgb.astype(np.float32) * (np.asarray(self.gain, np.float32) * self.brightness)
        if self.blur > 0.05:
            img = cv2.GaussianBlur(img, (0, 0), self.blur)
        if self.noise > 0:
            img += rng.standard_normal(img.shape, dtype=np.float32) * self.noise
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)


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
            ground = ground.ravel()
            self._fwd = fwd_row[self._row0:, None]
            self._lat = lat.reshape(h, w)[self._row0:].astype(np.float64)
            self._fog = (fog * np.clip((self._fwd - camera.forward) / self.max_distance, 0, 1) ** 2
                         ).astype(np.float32)[..., None]
        else:
            ground = np.isfinite(t) & (dist <= self.max_distance)
            self._gidx = np.flatnonzero(ground)
            self._fwd = fwd[ground]
            self._lat = lat[ground]
            self._fog = (fog * (dist[ground] / self.max_distance) ** 2).astype(np.float32)[:, None]
        # background: sky gradient above the horizon, haze below it (far ground)
        zenith = np.array([70, 120, 200], np.float32)
        horizon = np.array([205, 215, 228], np.float32)
        self.haze = horizon * 0.97
        up = np.clip(rays[:, 2] * 4.0, 0.0, 1.0)[:, None]
        bg = horizon * (1 - up) + zenith * up
        bg[(rays[:, 2] < 0) & ~ground] = self.haze
        self._background = np.clip(bg + 0.5, 0, 255).astype(np.uint8).reshape(h, w, 3)
        self._K = camera.K
        self._asphalt = asphalt_textures()
        self._wear = wear_texture()
        self._grass = grass_texture()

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
    def _ground(self, scene: Scene, img_flat: np.ndarray) -> None:
        road = scene.road
        x, y, yaw = scene.host_pose
        c, s = np.cos(yaw), np.sin(yaw)
        s_host = scene.host_frenet_s()
        table_s = np.arange(s_host - 30.0, s_host + self.max_distance * 1.3 + 30.0, 2.0)
        ref = road.frenet_to_world(table_s, 0.0)
        dx, dy = ref[:, 0] - x, ref[:, 1] - y
        tx = c * dx + s * dy  # reference line in the host-local frame
        ty = -s * dx + c * dy
        tpsi = road.heading(table_s) - yaw
        inc = np.flatnonzero(np.diff(tx) <= 0)
        if len(inc):  # keep the part where forward distance grows along s
            stop = inc[0] + 1
            tx, ty, tpsi, table_s = tx[:stop], ty[:stop], tpsi[:stop], table_s[:stop]
        fwd, lat = self._fwd, self._lat
        key = fwd.ravel()
        s_a = np.interp(key, tx, table_s).reshape(fwd.shape)
        y_r = np.interp(key, tx, ty).reshape(fwd.shape)
        psi = np.interp(key, tx, tpsi).reshape(fwd.shape)
        delta = lat - y_r
        sp, cp = np.sin(psi), np.cos(psi)
        s_px = s_a + delta * sp  # first-order foot point on the reference line
        d_px = delta * cp
        lw, n_l = road.lane_width, road.n_lanes
        width, sh = road.width, road.shoulder_width
        # classes: 0 lane asphalt, 1 shoulder, 2 marking, 3 gravel, 4 grass
        cls = np.full(d_px.shape, 4, np.uint8)
        if road.roadside == "guardrail":
            cls[(d_px > -sh - 1.2) & (d_px < width + sh + 1.2)] = 3
        cls[(d_px >= -sh) & (d_px <= width + sh)] = 1
        cls[(d_px >= 0) & (d_px <= width)] = 0
        iu = (s_px * (1.0 / TEXEL_M)).astype(np.int64) & (TEX_SIZE - 1)
        iv = (d_px * (1.0 / TEXEL_M)).astype(np.int64) & (TEX_SIZE - 1)
        tidx = iu * TEX_SIZE + iv
        k = np.rint(d_px * (1.0 / lw))
        line = (np.abs(d_px - k * lw) < MARKING_HALF_WIDTH_M) & (k >= 0) & (k <= n_l)
        inner = (k > 0) & (k < n_l)
        dashed = (np.floor(s_px * (1.0 / DASH_M)).astype(np.int64) & 3) == 0  # DASH_M on, 3 DASH_M off
        paint = line & (~inner | dashed) & (self._wear.ravel().take(tidx) >= road.marking_wear)
        cls[paint] = 2
        grey = 125.0 - 70.0 * road.darkness
        palette = np.array([[grey, grey, grey * 1.02], [grey * 1.12, grey * 1.1, grey * 1.05], [228, 228, 220],
                            [140, 132, 118], [72, 112, 48]], np.float32)
        asphalt = self._asphalt[road.texture_id % len(self._asphalt)].ravel()
        tex = np.where(cls <= 1, asphalt.take(tidx), self._grass.ravel().take(tidx))
        tex[cls == 2] = 1.0
        col = palette[cls] * tex[..., None]
        col = col * (1.0 - self._fog) + self.haze * self._fog
        out = np.clip(col, 0, 255).astype(np.uint8)
        if self._rows:
            img_flat.reshape(self.camera.height, self.camera.width, 3)[self._row0:] = out
        else:
            img_flat[self._gidx] = out

    # ------------------------------------------------------------------ objects
    def _rail_quads(self, scene: Scene) -> np.ndarray:
        """R×4×3 world quads of guard-rail segments ahead of and around the host."""
        road = scene.road
        if road.roadside != "guardrail":
            return np.zeros((0, 4, 3))
        s0 = np.floor(scene.host_frenet_s() / RAIL_STEP_M) * RAIL_STEP_M
        ss = np.arange(s0 - 2 * RAIL_STEP_M, s0 + 160.0, RAIL_STEP_M)
        out = []
        for d in (-road.shoulder_width - 0.6, road.width + road.shoulder_width + 0.6):
            p = road.frenet_to_world(ss, d)
            a, b = p[:-1], p[1:]
            z0 = np.full(len(a), RAIL_Z[0])
            z1 = np.full(len(a), RAIL_Z[1])
            out.append(np.stack([np.column_stack([a, z0]), np.column_stack([b, z0]),
                                 np.column_stack([b, z1]), np.column_stack([a, z1])], axis=1))
        return np.concatenate(out)

    def _vehicle_quads(self, scene: Scene, boxes: bool) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per vehicle: (Q×4×3 world quads, Q roles) of its shape, or of its box if ``boxes``."""
        veh = scene.vehicles
        out = []
        for k in range(len(veh)):  # one vehicle per iteration; its quads are vectorised
            if boxes:
                unit, roles = _BOX, np.full(len(_BOX), BODY)
            else:
                unit, roles = _TEMPLATES[int(veh.shape[k])]
            l, w, h = veh.lwh[k]
            local = unit * np.array([l, w, h])
            c, s = np.cos(veh.yaw[k]), np.sin(veh.yaw[k])
            wx = veh.xy[k, 0] + c * local[..., 0] - s * local[..., 1]
            wy = veh.xy[k, 1] + s * local[..., 0] + c * local[..., 1]
            out.append((np.stack([wx, wy, local[..., 2]], axis=-1), roles))
        return out

    def _draw(self, scene: Scene, img: np.ndarray, ids: bool) -> None:
        centre, rot = self.camera_pose(scene)
        rails = self._rail_quads(scene)
        vehicles = self._vehicle_quads(scene, boxes=ids)
        items: list[tuple[float, int]] = []  # (distance, index: ≥ 0 vehicle, < 0 rail −1−r)
        if len(rails):
            dr = np.linalg.norm(rails.mean(axis=1) - centre, axis=1)
            items += [(float(d), -1 - r) for r, d in enumerate(dr)]
        veh = scene.vehicles
        if len(veh):
            dv = np.linalg.norm(np.column_stack([veh.xy, veh.lwh[:, 2] / 2]) - centre, axis=1)
            items += [(float(d), k) for k, d in enumerate(dv)]
        items.sort(key=lambda t: -t[0])
        for _, idx in items:  # far to near
            if idx < 0:
                quads = rails[-1 - idx][None]
                self._fill(img, quads, rot, centre, [ID_RAIL] if ids else [((172.0, 172.0, 176.0), False)], cull=False, shade=not ids)
            else:
                quads, roles = vehicles[idx]
                if ids:
                    colours = [idx + 1] * len(quads)
                else:
                    body = tuple(float(v) for v in veh.colour[idx])
                    colours = [body if r == BODY else _ROLE_RGB[r] for r in roles.tolist()]
                    colours = [(c, r in _UNSHADED) for c, r in zip(colours, roles.tolist())]
                self._fill(img, quads, rot, centre, colours, cull=True, shade=not ids)

    def _fill(self, img: np.ndarray, quads: np.ndarray, rot: np.ndarray, centre: np.ndarray,
              colours: list, cull: bool, shade: bool) -> None:
        """Fill Q×4×3 world quads (back faces culled if ``cull``), near-plane clipped."""
        normals = np.cross(quads[:, 1] - quads[:, 0], quads[:, 3] - quads[:, 0])
        if cull:
            vis = np.einsum("qi,qi->q", normals, centre - quads.mean(axis=1)) > 1e-9
        else:
            vis = np.ones(len(quads), bool)
        if not vis.any():
            return
        pc = (quads.reshape(-1, 3) - centre) @ rot.T
        pc = pc.reshape(-1, 4, 3)
        z = pc[..., 2]
        in_front = (z > NEAR_M).all(axis=1)
        behind = (z <= NEAR_M).all(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (pc @ self._K.T)[..., :2] / np.where(z > NEAR_M, z, 1.0)[..., None]
        pix = np.round(uv * _SCALE)
        ok = np.all(np.abs(pix) < 2**30, axis=(1, 2))
        if shade:
            nrm = normals / (np.linalg.norm(normals, axis=1, keepdims=True) + 1e-12)
            light = 0.45 + 0.55 * np.clip(nrm @ _SUN, 0.0, 1.0)
            if not cull:
                light = 0.45 + 0.55 * np.abs(nrm @ _SUN)
        for q in np.flatnonzero(vis & ~behind).tolist():  # one OpenCV call per visible quad
            if in_front[q] and ok[q]:
                pts = pix[q].astype(np.int32)
            else:
                poly = _clip_near(pc[q])
                if len(poly) < 3:
                    continue
                p = np.round((poly @ self._K.T)[:, :2] / poly[:, 2:3] * _SCALE)
                if not np.all(np.abs(p) < 2**30):
                    continue
                pts = p.astype(np.int32)
            if shade:
                rgb, flat = colours[q]
                f = 1.0 if flat else float(light[q])
                colour = (rgb[0] * f, rgb[1] * f, rgb[2] * f)
            else:
                colour = colours[q]
            cv2.fillConvexPoly(img, pts, colour, cv2.LINE_8, _SHIFT)

    # ------------------------------------------------------------------ public
    def render(self, scene: Scene, jitter: Jitter | None = None, rng: np.random.Generator | None = None) -> np.ndarray:
        """RGB uint8 H×W×3 image of ``scene`` (``jitter`` applied with noise from ``rng``)."""
        img = self._background.copy()
        self._ground(scene, img.reshape(-1, 3))
        self._draw(scene, img, ids=False)
        if jitter is not None:
            img = jitter.apply(img, rng if rng is not None else np.random.default_rng(0))
        return img

    def render_ids(self, scene: Scene) -> np.ndarray:
        """H×W uint16 id buffer of the vehicles' labelled 3D boxes (``k + 1``), rails
        (:data:`ID_RAIL`) and nothing (0), with the painter's order of :meth:`render`."""
        ids = np.zeros((self.camera.height, self.camera.width), np.uint16)
        self._draw(scene, ids, ids=True)
        return ids

    def render_box_alone(self, scene: Scene, k: int) -> np.ndarray:
        """H×W bool mask of vehicle ``k``'s labelled box as if nothing occluded it."""
        mask = np.zeros((self.camera.height, self.camera.width), np.uint8)
        centre, rot = self.camera_pose(scene)
        quads = self._vehicle_quads(scene, boxes=True)[k][0]
        self._fill(mask, quads, rot, centre, [1] * len(quads), cull=True, shade=False)
        return mask.astype(bool)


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
