"""The paper's driving controller: from the 13 affordance indicators and the host's speed only.

Logic (the paper's Figure "Controller logic"): when approaching the preceding car in the
current lane, change to the left lane if it exists, is free and a timer since the last
overtake allows it, else to the right one, else slow down; steer with
``steerCmd = C·(angle − dist_center / road_width)`` towards the centre line of the current or
the objective lane; desired speed 72 km/h, lowered on curves from the recent steering and, with
a car ahead, by the optimal-velocity car-following model
``v = v_max·(1 − exp(−c / v_max · dist − d))``; throttle and brake follow the desired speed.

Units: indicators in the physical units of :mod:`kitti_affordance.core.indicators` (m, rad), speed
in m/s, steering command = front-wheel angle in rad (positive = left), throttle and brake in
[0, 1]. The numbers and their reasons are in docs/driving.md.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from kitti_affordance.core.config import at_least, positive, ranged
from kitti_affordance.core.indicators import DIST_CAP, INDEX, active_mask

KEEP, LEFT, RIGHT = "keep", "left", "right"


@dataclass(frozen=True)
class ControllerConfig:
    """Controller gains and thresholds (SI units; 10 Hz by default)."""

    dt: float = positive(0.1)
    v_max_kmh: float = positive(72.0)
    steer_gain: float = positive(1.0)  # C of steerCmd = C·(angle − dist_center/road_width)
    max_center_term: float = positive(0.08)  # |dist_center/road_width| saturates here (rad): bounded approach heading
    max_steer_rad: float = positive(0.5)
    max_lat_accel: float = positive(3.0)  # steering clipped so that v²·δ/L stays below this (m/s²)
    wheelbase_m: float = positive(2.7)  # only for the two lateral-acceleration limits
    curve_lat_accel: float = positive(2.0)  # desired speed ≤ sqrt(a·L / mean|δ| over steer_history_s)
    steer_history_s: float = positive(1.0)
    ov_c: float = positive(1.5)  # OV model c (1/s)
    ov_d: float = ranged(-0.3, None, 0)  # OV model d: standstill gap = −d·v_max/c = 4 m
    approach_gap_m: float = at_least(30.0, 0)  # a car this close ahead triggers the lane-change decision
    free_gap_m: float = at_least(45.0, 0)  # an adjacent lane is free when its preceding car is farther
    seen_close_m: float = at_least(20.0, 0)  # a car this close in an adjacent lane (re)starts its timer
    overtake_timer_s: float = at_least(4.0, 0)  # wait after last seeing a close car in the target lane
    lane_change_cooldown_s: float = at_least(5.0, 0)  # wait after the previous lane change
    lane_change_done_m: float = positive(0.4)  # lane change ends within this of the new centre line
    abort_gap_m: float = at_least(20.0, 0)  # a car this close ahead in the objective lane before crossing: abort
    speed_gain: float = positive(1.0)  # (1/s): acceleration asked = gain·(v_desired − v)
    max_accel: float = positive(2.5)  # throttle 1 gives this (m/s²); must match the vehicle
    max_decel: float = positive(8.0)  # brake 1 gives this (m/s²); must match the vehicle
    comfort_decel: float = positive(3.0)  # braking limit (m/s²) unless it is an emergency
    comfort_jerk: float = positive(3.0)  # rate limit (m/s³) of the acceleration command
    emergency_speed_error: float = at_least(4.0, 0)  # v − OV speed of the car ahead above this (m/s): emergency
    emergency_jerk: float = positive(25.0)  # rate limit (m/s³) while braking in an emergency


@dataclass(frozen=True)
class Command:
    """One control output: front-wheel angle (rad, + left), throttle and brake in [0, 1]."""

    steer: float
    throttle: float
    brake: float


def _clamp(v: float, lo: float, hi: float) -> float:
    """``v`` limited to ``[lo, hi]`` (``np.clip`` of one float, without numpy's per-call cost)."""
    return float(min(max(v, lo), hi))


def _mean(values: deque[float]) -> float:
    """``float(np.mean(values))`` to the bit (numpy's own pairwise sum, then ÷ n), without
    ``np.mean``'s conversion of a deque and its per-call checks (called every control step)."""
    return float(np.add.reduce(np.fromiter(values, np.float64, len(values)))) / len(values)


def ov_speed(gap_m: float | np.ndarray, v_max: float, c: float, d: float) -> float | np.ndarray:
    """Optimal-velocity model speed (m/s) for a gap (m): ``v_max·(1 − exp(−c/v_max·gap − d))``, ≥ 0."""
    v = v_max * (1.0 - np.exp(-c / v_max * np.asarray(gap_m, dtype=float) - d))
    out = np.maximum(v, 0.0)
    return float(out) if out.ndim == 0 else out


def ov_equilibrium_gap(v: float, v_max: float, c: float, d: float) -> float:
    """Gap (m) at which the OV model's speed equals ``v`` (m/s): the car-following gap."""
    return -(v_max / c) * (math.log(1.0 - v / v_max) + d)


class Controller:
    """Stateful controller (lane-change mode, timers, steering history); call :meth:`step` at 1/dt Hz."""

    def __init__(self, config: ControllerConfig | None = None) -> None:
        self.config = config or ControllerConfig()
        self.reset()

    def reset(self) -> None:
        """Forget all state (start of a drive)."""
        cfg = self.config
        self.t = 0.0
        self.mode = KEEP
        self.crossed = False
        self.last_change_t = -1e9
        self.last_left_close_t = -1e9
        self.last_right_close_t = -1e9
        self.lane_width = 3.6
        self.lane_changes_started = 0
        self.slowing = False
        self.aborted = 0  # lane changes given up because the objective lane filled up
        self.acc_cmd = 0.0  # the smoothed acceleration command (m/s²)
        self._steers: deque[float] = deque(maxlen=max(1, round(cfg.steer_history_s / cfg.dt)))

    # ------------------------------------------------------------------ geometry from indicators
    def _target_offset(self, ind: np.ndarray, act: np.ndarray) -> float | None:
        """Lateral position (m, + right of the host) of the centre line to follow, or None."""
        g = lambda n: float(ind[INDEX[n]])  # noqa: E731
        a = lambda n: bool(act[INDEX[n]])  # noqa: E731
        in_lane = a("toMarking_ML") and a("toMarking_MR")
        on_mark = a("toMarking_M")
        if in_lane:
            self.lane_width = g("toMarking_MR") - g("toMarking_ML")
        elif on_mark and a("toMarking_L"):
            self.lane_width = g("toMarking_M") - g("toMarking_L")
        elif on_mark and a("toMarking_R"):
            self.lane_width = g("toMarking_R") - g("toMarking_M")
        if self.mode == LEFT:
            if on_mark and a("toMarking_L"):
                if g("toMarking_M") > 0:
                    self.crossed = True
                return 0.5 * (g("toMarking_L") + g("toMarking_M"))
            if in_lane:
                if self.crossed:
                    return 0.5 * (g("toMarking_ML") + g("toMarking_MR"))
                if a("toMarking_LL"):
                    return 0.5 * (g("toMarking_LL") + g("toMarking_ML"))
            self.mode = KEEP  # the objective lane vanished: give up the change
        elif self.mode == RIGHT:
            if on_mark and a("toMarking_R"):
                if g("toMarking_M") < 0:
                    self.crossed = True
                return 0.5 * (g("toMarking_M") + g("toMarking_R"))
            if in_lane:
                if self.crossed:
                    return 0.5 * (g("toMarking_ML") + g("toMarking_MR"))
                if a("toMarking_RR"):
                    return 0.5 * (g("toMarking_MR") + g("toMarking_RR"))
            self.mode = KEEP
        if in_lane:
            return 0.5 * (g("toMarking_ML") + g("toMarking_MR"))
        if on_mark:  # keep the lane the host's centre is in; the other side if it does not exist
            m = g("toMarking_M")
            if m <= 0:
                if a("toMarking_R"):
                    return 0.5 * (m + g("toMarking_R"))
                return 0.5 * (m + g("toMarking_L")) if a("toMarking_L") else None
            if a("toMarking_L"):
                return 0.5 * (m + g("toMarking_L"))
            return 0.5 * (m + g("toMarking_R")) if a("toMarking_R") else None
        return None

    def _lead_gap(self, ind: np.ndarray, act: np.ndarray) -> float:
        """Gap (m) to the nearest preceding car that matters for speed (cap when none)."""
        names = []
        if act[INDEX["toMarking_ML"]] and act[INDEX["toMarking_MR"]]:
            names.append("dist_MM")
            if self.mode == LEFT and not self.crossed:
                names.append("dist_LL")
            if self.mode == RIGHT and not self.crossed:
                names.append("dist_RR")
        if act[INDEX["toMarking_M"]]:
            names += ["dist_L", "dist_R"]
        gaps = [float(ind[INDEX[n]]) for n in names if act[INDEX[n]]]
        return min(gaps, default=DIST_CAP)

    # ------------------------------------------------------------------------------- one step
    def step(self, indicators: np.ndarray, speed: float,
             alongside: tuple[bool, bool] | None = None) -> Command:
        """Commands for one control period from 13 indicators (physical units) and speed (m/s).

        ``alongside`` (an option beyond the paper; None: the paper's controller): whether the
        lane left / right of the host is occupied beside it (a blind-spot sensor,
        :meth:`kitti_affordance.sim.world.World.occupied_alongside`); no lane change starts
        towards an occupied side, and one not yet across the marking is given up."""
        ind = np.asarray(indicators, dtype=float)
        act = active_mask(ind)
        self.t += self.config.dt
        in_lane = bool(act[INDEX["toMarking_ML"]] and act[INDEX["toMarking_MR"]])
        self._note_close_cars(ind, act, in_lane)
        self._maybe_start_change(ind, act, in_lane, alongside)
        self._maybe_abort_change(ind, act, alongside)
        x_c = self._target_offset(ind, act)
        self._maybe_end_change(x_c, in_lane)
        steer = self._steer(float(ind[INDEX["angle"]]), x_c, speed)
        throttle, brake = self._pedals(ind, act, speed)
        return Command(steer=steer, throttle=throttle, brake=brake)

    def _note_close_cars(self, ind: np.ndarray, act: np.ndarray, in_lane: bool) -> None:
        """Overtake timers: a close car in an adjacent lane blocks a change to it for a while."""
        if not in_lane:
            return
        if act[INDEX["dist_LL"]] and ind[INDEX["dist_LL"]] < self.config.seen_close_m:
            self.last_left_close_t = self.t
        if act[INDEX["dist_RR"]] and ind[INDEX["dist_RR"]] < self.config.seen_close_m:
            self.last_right_close_t = self.t

    def _maybe_start_change(self, ind: np.ndarray, act: np.ndarray, in_lane: bool,
                            alongside: tuple[bool, bool] | None) -> None:
        """Behind a slower car in the lane: start a change to a free adjacent lane (left first),
        else slow down behind it (``self.slowing``)."""
        cfg = self.config
        g = lambda n: float(ind[INDEX[n]])  # noqa: E731
        a = lambda n: bool(act[INDEX[n]])  # noqa: E731
        self.slowing = False
        if not (self.mode == KEEP and in_lane and a("dist_MM") and g("dist_MM") < cfg.approach_gap_m):
            return
        allowed = self.t - self.last_change_t > cfg.lane_change_cooldown_s
        need = max(cfg.free_gap_m, g("dist_MM") + 10.0)
        side_free = (True, True) if alongside is None else (not alongside[0], not alongside[1])
        left_ok = (allowed and side_free[0] and a("toMarking_LL") and a("dist_LL") and g("dist_LL") > need
                   and self.t - self.last_left_close_t > cfg.overtake_timer_s)
        right_ok = (allowed and side_free[1] and a("toMarking_RR") and a("dist_RR") and g("dist_RR") > need
                    and self.t - self.last_right_close_t > cfg.overtake_timer_s)
        if left_ok or right_ok:
            self.mode = LEFT if left_ok else RIGHT
            self.crossed = False
            self.lane_changes_started += 1
        else:
            self.slowing = True

    def _maybe_abort_change(self, ind: np.ndarray, act: np.ndarray, alongside: tuple[bool, bool] | None) -> None:
        """A change not yet across the marking is given up when a car moved into the objective
        lane ahead (gap under ``abort_gap_m``) or, with the sensor, is beside the host there."""
        side_taken = alongside is not None and alongside[0 if self.mode == LEFT else 1]
        if self.mode != KEEP and not self.crossed and (self._objective_gap(ind, act) < self.config.abort_gap_m
                                                       or side_taken):
            self.mode = KEEP
            self.last_change_t = self.t
            self.aborted += 1

    def _maybe_end_change(self, x_c: float | None, in_lane: bool) -> None:
        """A change is done once across the marking and within ``lane_change_done_m`` of the new centre."""
        if self.mode != KEEP and self.crossed and in_lane and x_c is not None \
                and abs(x_c) < self.config.lane_change_done_m:
            self.mode = KEEP
            self.last_change_t = self.t

    def _steer(self, angle: float, x_c: float | None, speed: float) -> float:
        """Steering angle (rad, + left): ``steer_gain · (angle − x_c / lane_width)``, the centre
        term clamped, the whole limited by ``max_steer_rad`` and the lateral acceleration at ``speed``."""
        cfg = self.config
        w = max(self.lane_width, 1.0)
        centre = 0.0 if x_c is None else _clamp(x_c / w, -cfg.max_center_term, cfg.max_center_term)
        steer = cfg.steer_gain * (angle - centre)
        v = max(float(speed), 0.0)
        lim = min(cfg.max_steer_rad, cfg.max_lat_accel * cfg.wheelbase_m / max(v, 1.0) ** 2)
        steer = _clamp(steer, -lim, lim)
        self._steers.append(abs(steer))
        return steer

    def _pedals(self, ind: np.ndarray, act: np.ndarray, speed: float) -> tuple[float, float]:
        """(throttle, brake) in [0, 1] towards the desired speed: ``v_max``, lowered on curves (the
        recent mean steering) and behind the lead car (optimal-velocity law)."""
        cfg = self.config
        v = max(float(speed), 0.0)
        v_max = cfg.v_max_kmh / 3.6
        v_des = v_max
        mean_steer = _mean(self._steers)
        if mean_steer > 1e-6:
            v_des = min(v_des, math.sqrt(cfg.curve_lat_accel * cfg.wheelbase_m / mean_steer))
        lead = self._lead_gap(ind, act)
        v_car = ov_speed(lead, v_max, cfg.ov_c, cfg.ov_d) if lead < DIST_CAP else math.inf
        v_des = min(v_des, v_car)
        # only a car ahead makes an emergency; curves and lane changes slow down comfortably
        acc = self._smooth_accel(cfg.speed_gain * (v_des - v), v - v_car > cfg.emergency_speed_error)
        return _clamp(acc / cfg.max_accel, 0.0, 1.0), _clamp(-acc / cfg.max_decel, 0.0, 1.0)

    def _smooth_accel(self, acc_des: float, emergency: bool) -> float:
        """The acceleration command (m/s²): ``acc_des`` clipped to the comfortable braking and
        reached at a limited rate (jerk), as a car's drive-by-wire would; an emergency (speed
        far above the desired one) brakes up to ``max_decel`` at the faster ``emergency_jerk``, and
        braking beyond ``comfort_decel`` is released at that rate too, down to ``comfort_decel``
        (released at the comfort jerk, 8 m/s² took 2.7 s and shed 38 km/h: an emergency below that
        speed ended at a standstill whatever the road ahead)."""
        cfg = self.config
        lo = -cfg.max_decel if emergency else -cfg.comfort_decel
        target = _clamp(acc_des, lo, cfg.max_accel)
        braking_harder = emergency and target < self.acc_cmd
        releasing_emergency = target > self.acc_cmd and self.acc_cmd < -cfg.comfort_decel
        rate = (cfg.emergency_jerk if braking_harder or releasing_emergency else cfg.comfort_jerk) * cfg.dt
        step = _clamp(target - self.acc_cmd, -rate, rate)
        if releasing_emergency:  # as fast as it came, down to the comfort braking; comfortably from there
            step = min(step, max(-cfg.comfort_decel - self.acc_cmd, cfg.comfort_jerk * cfg.dt))
        self.acc_cmd += step
        return self.acc_cmd

    def _objective_gap(self, ind: np.ndarray, act: np.ndarray) -> float:
        """Gap (m) to the nearest car ahead in the lane being changed to (cap when unseen)."""
        if act[INDEX["toMarking_ML"]] and act[INDEX["toMarking_MR"]]:
            name = "dist_LL" if self.mode == LEFT else "dist_RR"
        elif act[INDEX["toMarking_M"]]:  # over the marking, not crossed: the lane beyond it
            name = "dist_L" if self.mode == LEFT else "dist_R"
        else:
            return DIST_CAP
        return float(ind[INDEX[name]]) if act[INDEX[name]] else DIST_CAP
