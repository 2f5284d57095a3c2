"""The highway: a reference line of straight and circular sections, lanes, and Frenet frames.

World frame: x, y on the ground plane (m), z up; headings are counter-clockwise from world +x
(rad). The reference line is the RIGHT road edge (the outer edge of lane 0); Frenet ``s`` is arc
length along it (m) and ``d`` the lateral offset (m), positive to the LEFT. Lane ``i``
(0 = rightmost) has its centre at ``d = (i + 0.5) * lane_width``; markings lie at
``d = k * lane_width`` for ``k = 0..n_lanes`` (0 and ``n_lanes`` solid, the others dashed).

Sections are straight (curvature 0) or constant-curvature arcs joined with continuous heading;
curvature changes stepwise at section joins (no clothoids). Beyond either end the first / last
section is extended, so every ``s`` has a position.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

ROADSIDES = ("guardrail", "grass")


@dataclass(frozen=True)
class Section:
    """One piece of the reference line: ``length`` (m) at constant ``curvature`` (1/m, + = left)."""

    length: float
    curvature: float


def _section_arrays(sections: tuple[Section, ...], x0: float, y0: float, heading0: float):
    """Start s, x, y, heading of each section (float64 arrays) by chaining the closed forms."""
    n = len(sections)
    s0 = np.zeros(n)
    xs = np.zeros(n)
    ys = np.zeros(n)
    hs = np.zeros(n)
    x, y, h, s = x0, y0, heading0, 0.0
    for i, sec in enumerate(sections):  # one iteration per section, not per point
        s0[i], xs[i], ys[i], hs[i] = s, x, y, h
        dx, dy = _arc_offset(np.array([sec.length]), np.array([sec.curvature]), np.array([h]))
        x, y = x + float(dx[0]), y + float(dy[0])
        h = h + sec.curvature * sec.length
        s += sec.length
    return s0, xs, ys, hs


def _arc_offset(t: np.ndarray, kappa: np.ndarray, h0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Displacement after arc length ``t`` from heading ``h0`` at curvature ``kappa`` (exact, κ→0 safe).

    chord = t · sinc(κt/2), along the mean heading h0 + κt/2.
    """
    half = 0.5 * kappa * t
    chord = t * np.sinc(half / np.pi)  # np.sinc(x) = sin(πx)/(πx)
    mean_h = h0 + half
    return chord * np.cos(mean_h), chord * np.sin(mean_h)


@dataclass(frozen=True, eq=False)
class Road:
    """A multi-lane highway (see the module docstring for frames and units).

    ``n_lanes`` 1–3, ``lane_width`` (m), ``sections`` along the reference line (the right road
    edge) starting at world ``(x0, y0)`` with heading ``heading0``; ``shoulder_width`` (m) of
    paved shoulder on both sides; ``roadside`` ``"guardrail"`` or ``"grass"`` beyond the
    shoulders; ``texture_id`` picks one of :data:`kitti_affordance.sim.textures.N_ASPHALT`
    asphalt variants; ``darkness`` (0 light – 1 dark asphalt) and ``marking_wear``
    (0 crisp – 1 mostly worn off).
    """

    n_lanes: int
    lane_width: float
    sections: tuple[Section, ...]
    shoulder_width: float = 1.0
    roadside: str = "guardrail"
    texture_id: int = 0
    darkness: float = 0.5
    marking_wear: float = 0.1
    x0: float = 0.0
    y0: float = 0.0
    heading0: float = 0.0
    _s0: np.ndarray = field(init=False, repr=False)
    _x: np.ndarray = field(init=False, repr=False)
    _y: np.ndarray = field(init=False, repr=False)
    _h: np.ndarray = field(init=False, repr=False)
    _k: np.ndarray = field(init=False, repr=False)
    _len: np.ndarray = field(init=False, repr=False)
    _s0_list: list = field(init=False, repr=False)
    _s0_inner: np.ndarray = field(init=False, repr=False)
    _k_list: list = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not 1 <= int(self.n_lanes) <= 3:
            raise ValueError(f"n_lanes must be 1–3, got {self.n_lanes}")
        if not self.lane_width > 0:
            raise ValueError(f"lane_width must be > 0, got {self.lane_width}")
        if not self.sections:
            raise ValueError("a road needs at least one section")
        if any(sec.length <= 0 for sec in self.sections):
            raise ValueError("section lengths must be > 0")
        if self.roadside not in ROADSIDES:
            raise ValueError(f"roadside must be one of {ROADSIDES}, got {self.roadside!r}")
        secs = tuple(self.sections)
        object.__setattr__(self, "sections", secs)
        s0, xs, ys, hs = _section_arrays(secs, self.x0, self.y0, self.heading0)
        object.__setattr__(self, "_s0", s0)
        object.__setattr__(self, "_x", xs)
        object.__setattr__(self, "_y", ys)
        object.__setattr__(self, "_h", hs)
        object.__setattr__(self, "_k", np.array([sec.curvature for sec in secs], dtype=np.float64))
        object.__setattr__(self, "_len", np.array([sec.length for sec in secs], dtype=np.float64))
        object.__setattr__(self, "_s0_list", [float(x) for x in s0])
        object.__setattr__(self, "_s0_inner", s0[1:])
        object.__setattr__(self, "_k_list", [float(x) for x in self._k])

    # ------------------------------------------------------------------ sizes
    @property
    def length(self) -> float:
        """Total length of the reference line (m)."""
        return float(self._s0[-1] + self._len[-1])

    @property
    def width(self) -> float:
        """Width of the lanes together, edge line to edge line (m)."""
        return self.n_lanes * self.lane_width

    def lane_center(self, lane: np.ndarray | int) -> np.ndarray:
        """Frenet ``d`` (m) of the centre of lane(s) ``lane`` (0 = rightmost)."""
        return (np.asarray(lane, dtype=np.float64) + 0.5) * self.lane_width

    def marking_offsets(self) -> np.ndarray:
        """Frenet ``d`` (m) of the markings, k = 0..n_lanes (first and last are solid)."""
        return np.arange(self.n_lanes + 1, dtype=np.float64) * self.lane_width

    # ------------------------------------------------------------------ along the line
    def _index(self, s: np.ndarray) -> np.ndarray:
        """Section of each ``s``: the last one starting at or before it (the first before the road,
        the last past its end); = ``clip(searchsorted(s0, s, "right") − 1, 0, n − 1)`` in one call."""
        return np.searchsorted(self._s0_inner, s, side="right")

    def _ref(self, s: np.ndarray):
        """(x, y, heading, curvature) of the reference line at ``s`` (arrays)."""
        s = np.asarray(s, dtype=np.float64)
        i = self._index(s)
        t = s - self._s0[i]
        k = self._k[i]
        h0 = self._h[i]
        dx, dy = _arc_offset(t, k, h0)
        return self._x[i] + dx, self._y[i] + dy, h0 + k * t, k

    def heading(self, s: np.ndarray) -> np.ndarray:
        """Heading (rad, world frame, CCW from +x) of the road at arc length ``s`` (m)."""
        return self._ref(np.atleast_1d(s))[2]

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Curvature (1/m, positive = turning left) of the reference line at ``s`` (m).

        A lane at offset ``d`` has curvature ``κ / (1 − κ d)``.
        """
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        return self._k[self._index(s)].copy()

    def curvature_at(self, s: float) -> float:
        """:meth:`curvature` at one ``s`` (m) as a float, without numpy's per-call cost."""
        i = bisect.bisect_right(self._s0_list, s) - 1  # = searchsorted(side="right") − 1
        return self._k_list[min(max(i, 0), len(self._k_list) - 1)]

    def section_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(start ``s`` (m), curvature (1/m)) of each section: the road's own float64 arrays."""
        return self._s0, self._k

    def frenet_to_world(self, s: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Frenet ``(s, d)`` (m, broadcast) → N×2 world ``xy`` (m)."""
        s, d = np.broadcast_arrays(np.atleast_1d(np.asarray(s, dtype=np.float64)),
                                   np.atleast_1d(np.asarray(d, dtype=np.float64)))
        x, y, h, _ = self._ref(s)
        return np.stack([x - d * np.sin(h), y + d * np.cos(h)], axis=-1)

    def world_to_frenet(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """N×2 world ``xy`` (m) → ``(s, d)`` (m) of the nearest point on the reference line.

        Exact to float precision: a coarse search over points every 5 m picks a section, then
        the foot point is solved in closed form on that section and its two neighbours and the
        nearest is kept. Points farther than the smallest radius from the line are ambiguous.
        """
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        n = len(xy)
        if n == 0:
            return np.zeros(0), np.zeros(0)
        grid = np.arange(0.0, self.length + 5.0, 5.0)
        gxy = self.frenet_to_world(grid, 0.0)
        best = np.empty(n, dtype=np.int64)
        chunk = max(1, 2_000_000 // max(1, len(grid)))
        for a in range(0, n, chunk):  # chunks bound memory; each chunk is vectorised
            q = xy[a:a + chunk]
            dist2 = ((q[:, None, :] - gxy[None, :, :]) ** 2).sum(-1)
            best[a:a + chunk] = np.argmin(dist2, axis=1)
        sec = self._index(grid[best])
        cands = np.stack([sec - 1, sec, sec + 1], axis=1)
        cands = np.clip(cands, 0, len(self._s0) - 1)
        s_c, d_c = self._foot(np.repeat(xy, 3, axis=0), cands.ravel())
        s_c = s_c.reshape(n, 3)
        d_c = d_c.reshape(n, 3)
        back = self.frenet_to_world(s_c.ravel(), d_c.ravel()).reshape(n, 3, 2)
        err = ((back - xy[:, None, :]) ** 2).sum(-1)
        # a foot point clipped to a section's end is not a true foot: prefer true ones
        pick = np.argmin(err, axis=1)
        rows = np.arange(n)
        return s_c[rows, pick], d_c[rows, pick]

    def _foot(self, q: np.ndarray, i: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Foot point of ``q`` (N×2) on section ``i`` (N,), clipped to the section (ends extend)."""
        x0, y0, h0, k = self._x[i], self._y[i], self._h[i], self._k[i]
        vx, vy = q[:, 0] - x0, q[:, 1] - y0
        straight = np.abs(k) < 1e-9
        # straight: project onto the tangent
        t_line = vx * np.cos(h0) + vy * np.sin(h0)
        d_line = -vx * np.sin(h0) + vy * np.cos(h0)
        # arc: centre at p0 + n0 / κ, angle measured about it
        with np.errstate(divide="ignore", invalid="ignore"):
            inv_k = np.where(straight, 0.0, 1.0 / np.where(straight, 1.0, k))
            cx = x0 - np.sin(h0) * inv_k
            cy = y0 + np.cos(h0) * inv_k
            ang_q = np.arctan2(q[:, 1] - cy, q[:, 0] - cx)
            ang_0 = np.arctan2(y0 - cy, x0 - cx)
            delta = np.angle(np.exp(1j * (ang_q - ang_0)))  # wrapped to (−π, π]
            t_arc = delta / np.where(straight, 1.0, k)
            r_q = np.hypot(q[:, 0] - cx, q[:, 1] - cy)
            d_arc = inv_k - np.sign(k) * r_q
        t = np.where(straight, t_line, t_arc)
        d = np.where(straight, d_line, d_arc)
        lo = np.where(i == 0, -np.inf, 0.0)
        hi = np.where(i == len(self._s0) - 1, np.inf, self._len[i])
        clipped = (t < lo) | (t > hi)
        t = np.clip(t, lo, hi)
        s = self._s0[i] + t
        if np.any(clipped):
            # recompute d for clipped feet as the signed distance to the end point
            pts = self.frenet_to_world(s[clipped], 0.0)
            h = self.heading(s[clipped])
            dx, dy = q[clipped, 0] - pts[:, 0], q[clipped, 1] - pts[:, 1]
            d = d.copy()
            d[clipped] = -dx * np.sin(h) + dy * np.cos(h)
        return s, d

    def lane_of(self, d: np.ndarray) -> np.ndarray:
        """Lane index (int array, 0 = rightmost) of Frenet offsets ``d`` (m); −1 off the lanes."""
        d = np.atleast_1d(np.asarray(d, dtype=np.float64))
        off = (d < 0) | (d >= self.width) | ~np.isfinite(d)
        lane = np.floor(np.where(off, 0.0, d) / self.lane_width).astype(np.int64)
        lane[off] = -1
        return lane

    # ------------------------------------------------------------------ drawing
    @classmethod
    def random(cls, rng: np.random.Generator, n_lanes: int | None = None, length: float = 3000.0,
               min_radius: float = 200.0, max_radius: float = 2000.0,
               lane_width: tuple[float, float] = (3.3, 4.0), n_textures: int = 32) -> "Road":
        """Draw a road: 1–3 lanes (unless given), lane width in ``lane_width`` (m), alternating
        straight and arc sections (radii ``min_radius``–``max_radius`` m, either direction) until
        ``length`` (m); shoulders, roadside, asphalt texture and darkness, marking wear.
        Same generator state → same road.
        """
        lanes = int(rng.integers(1, 4)) if n_lanes is None else int(n_lanes)
        width = float(rng.uniform(*lane_width))
        sections: list[Section] = []
        total = 0.0
        straight = bool(rng.random() < 0.5)
        while total < length:
            seg = float(rng.uniform(80.0, 400.0))
            if straight:
                kappa = 0.0
            else:
                # log-uniform radius: tight bends are as common as gentle ones
                radius = float(np.exp(rng.uniform(np.log(min_radius), np.log(max_radius))))
                kappa = float(rng.choice([-1.0, 1.0])) / radius
                seg = min(seg, 0.9 * np.pi / 2 * radius)  # at most ~80° of turn per arc
            sections.append(Section(seg, kappa))
            total += seg
            straight = not straight
        return cls(
            n_lanes=lanes,
            lane_width=width,
            sections=tuple(sections),
            shoulder_width=float(rng.uniform(0.5, 2.5)),
            roadside=ROADSIDES[int(rng.integers(0, 2))],
            texture_id=int(rng.integers(0, n_textures)),
            darkness=float(rng.uniform(0.0, 1.0)),
            marking_wear=float(rng.uniform(0.0, 0.6)),
            heading0=float(rng.uniform(-np.pi, np.pi)),
        )
