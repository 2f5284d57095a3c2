"""The driving world: one road, its traffic and the host car, stepped at the control rate.

``World.step(steer, throttle, brake)`` holds the commands for one control period
(``control_dt``, 0.1 s) and integrates host and traffic over ``physics_dt`` sub-steps (0.02 s),
checking collisions between the host's and the cars' oriented footprints (world frame, from
the road's Frenet-to-world map) at every sub-step. The host is off road while its centre is
beyond a road edge (``d < 0`` or ``d > n_lanes·lane_width``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kitti_affordance.sim.ground_truth import compute_indicators, lanes_occupied_alongside
from kitti_affordance.sim.kernels import near_host
from kitti_affordance.sim.road import Road
from kitti_affordance.sim.scene import SHAPES, Scene, scene_from_frenet
from kitti_affordance.sim.traffic import Traffic, TrafficParams
from kitti_affordance.sim.vehicle import HostCar, HostState, VehicleParams, boxes_overlap, footprint_corners


@dataclass
class StepInfo:
    """What happened during one control period."""

    collisions: list[int] = field(default_factory=list)  # traffic indices hit (new contacts)
    offroad: bool = False


class World:
    """Road + traffic + host (see the module docstring)."""

    def __init__(self, road: Road, traffic: Traffic, host: HostCar, control_dt: float = 0.1,
                 physics_dt: float = 0.02) -> None:
        self.road = road
        self.traffic = traffic
        self.host = host
        self.control_dt = control_dt
        self.substeps = max(1, int(round(control_dt / physics_dt)))
        self.physics_dt = control_dt / self.substeps
        self.t = 0.0
        self._touching: set[int] = set()

    @classmethod
    def random(cls, rng: np.random.Generator, n_lanes: int | None = None, length: float = 3000.0,
               traffic: TrafficParams | None = None, host: VehicleParams | None = None,
               start_speed: float = 15.0, bodies: tuple[int, ...] = tuple(range(len(SHAPES))),
               colors: np.ndarray | None = None, road: Road | None = None) -> "World":
        """A random road (``Road.random``) of ``length`` m, the host centred in a random lane
        100 m after the start at ``start_speed`` m/s, and traffic around it."""
        road = road or Road.random(rng, n_lanes=n_lanes, length=length + 400.0)
        lane = int(rng.integers(0, road.n_lanes))
        state = HostState(s=100.0, d=float(road.lane_center(lane)), v=start_speed)
        car = HostCar(state, host)
        tr = Traffic.populate(road, state.s, state.d, traffic or TrafficParams(), rng,
                              bodies=bodies, colors=colors)
        return cls(road, tr, car)

    # ------------------------------------------------------------------ state
    def kappa(self) -> float:
        """Reference-line curvature (1/m) at the host."""
        return self.road.curvature_at(self.host.state.s)

    def indicators(self) -> np.ndarray:
        """The 13 true affordance indicators of the host now (physical units)."""
        st, tr = self.host.state, self.traffic
        return compute_indicators(self.road.n_lanes, self.road.lane_width, st.s, st.d, st.theta,
                                  self.host.params.length, tr.s, tr.d, tr.length, tr.width,
                                  self.kappa())

    def occupied_alongside(self, behind_m: float, ahead_m: float) -> tuple[bool, bool]:
        """(left, right): a car in the lane beside the host's, within ``behind_m`` behind its
        rear and ``ahead_m`` ahead of its front (m): the blind-spot sensor of
        :func:`kitti_affordance.sim.ground_truth.lanes_occupied_alongside`."""
        st, tr = self.host.state, self.traffic
        return lanes_occupied_alongside(self.road.n_lanes, self.road.lane_width, st.s, st.d,
                                        self.host.params.length, tr.s, tr.d, tr.length, tr.width,
                                        behind_m, ahead_m)

    def offroad(self) -> bool:
        """Whether the host's centre is beyond a road edge."""
        d = self.host.state.d
        return bool(d < 0.0 or d > self.road.width)

    def host_pose_world(self) -> tuple[np.ndarray, float]:
        """Host centre (2,) in world xy (m) and heading (rad, CCW from +x)."""
        st = self.host.state
        xy = self.road.frenet_to_world(st.s, st.d)[0]
        return xy, float(self.road.heading(st.s)[0] + st.theta)

    def cars_pose_world(self, idx: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Traffic centres N×2 (world xy, m) and headings N (rad)."""
        tr = self.traffic
        idx = np.arange(len(tr.s)) if idx is None else np.asarray(idx)
        xy = self.road.frenet_to_world(tr.s[idx], tr.d[idx])
        yaw = self.road.heading(tr.s[idx]) + tr.heading_offset()[idx]
        return xy.reshape(-1, 2), yaw

    def scene(self) -> Scene:
        """The camera's view of the world now (host frame origin at the host centre)."""
        st, tr = self.host.state, self.traffic
        lwh = np.stack([tr.length, tr.width, tr.height], axis=1)
        return scene_from_frenet(self.road, st.s, st.d, st.theta, tr.s, tr.d,
                                 tr.heading_offset(), lwh, tr.body, tr.color)

    def collisions_now(self) -> np.ndarray:
        """Indices of traffic cars whose footprint overlaps the host's now."""
        st, tr, hp = self.host.state, self.traffic, self.host.params
        near = near_host(tr.s, tr.d, tr.length, tr.width, st.s, st.d, hp.length, hp.width)
        if len(near) == 0:
            return near
        hxy, hyaw = self.host_pose_world()
        host_c = footprint_corners(hxy[None], np.array([hyaw]), hp.length, hp.width)[0]
        cxy, cyaw = self.cars_pose_world(near)
        cars_c = footprint_corners(cxy, cyaw, tr.length[near], tr.width[near])
        return near[boxes_overlap(host_c, cars_c)]

    # ------------------------------------------------------------------ step
    def step(self, steer: float, throttle: float, brake: float) -> StepInfo:
        """Hold the commands for one control period; returns new collisions and off-road state."""
        info = StepInfo()
        host_pair = (self.host.state, self.host.params)
        for _ in range(self.substeps):  # a fixed handful of physics sub-steps
            self.host.step(self.physics_dt, steer, throttle, brake, self.kappa())
            self.traffic.step(self.physics_dt, host_pair)
            hit = self.collisions_now()
            if len(hit) or self._touching:  # contacts are rare: skip the set work without any
                now = set(hit.tolist())
                info.collisions += sorted(now - self._touching)
                self._touching = now
        self.traffic.recycle(self.host.state.s)
        self.t += self.control_dt
        info.offroad = self.offroad()
        return info
