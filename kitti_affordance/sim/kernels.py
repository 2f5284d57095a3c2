"""Compiled (numba) inner loops of the world's physics step: one traffic sub-step (IDM, MOBIL,
lane-change motion) and the host's near-car filter for collisions.

The arithmetic is that of the numpy formulation it replaced (kept verbatim as a reference in
``tests/reference_traffic.py``), operation for operation and in the same order, so the
trajectories agree bit for bit where numpy's ``**`` is the C library's ``pow`` (on CPUs with
AVX-512 numpy runs it through its own SIMD kernels, within an ulp: 2 km then agree within
1e-13, ``tests/sim/test_step_reference.py``): ``np.maximum``/``np.minimum`` semantics (NaN wins) via
:func:`_fmax`/:func:`_fmin`, ``x ** 2`` as a product and ``x ** 3.0`` / ``x ** delta`` through
``pow`` as numpy does, first-index ties in leader search as ``argmin``. With ~15 cars a numpy
call costs more than its work (~1–5 µs each, ~60 per sub-step), so a loop compiled once wins.

Frames and units as in :mod:`kitti_affordance.sim.traffic`: Frenet ``s`` along the right road
edge and ``d`` to the left (m), speeds m/s, accelerations m/s². The host is the last vehicle
(index ``n``) of the "all vehicles" arrays built here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# order of the float parameters in the vector ``prm`` (see :func:`param_vector`)
PARAM_NAMES = ("a_max", "b_comf", "T", "s0", "delta", "b_max", "politeness", "a_threshold",
               "right_bias", "b_safe", "decision_period", "lane_change_s", "occupy_m", "host_signal_s")
(A_MAX, B_COMF, T_HW, S0, DELTA, B_MAX, POLITE, A_TH, R_BIAS, B_SAFE, PERIOD, LC_S, OCC_M,
 SIGNAL_S) = range(len(PARAM_NAMES))


def param_vector(params) -> np.ndarray:
    """The float fields of a ``TrafficParams`` in :data:`PARAM_NAMES` order (float64)."""
    return np.array([float(getattr(params, k)) for k in PARAM_NAMES], dtype=np.float64)


@njit(cache=True)
def _fmax(a, b):
    """``np.maximum`` on two floats (NaN propagates; ties keep ``a``)."""
    return a if (a >= b or a != a) else b


@njit(cache=True)
def _fmin(a, b):
    """``np.minimum`` on two floats (NaN propagates; ties keep ``a``)."""
    return a if (a <= b or a != a) else b


@njit(cache=True)
def idm_scalar(v, v0, gap, v_lead, prm):
    """IDM acceleration (m/s²) of one car, exactly as ``traffic.idm_accel`` per element."""
    dv = v - v_lead
    s_star = prm[S0] + _fmax(0.0, v * prm[T_HW] + v * dv / (2.0 * np.sqrt(prm[A_MAX] * prm[B_COMF])))
    g = _fmax(gap, 0.1)
    inter = (s_star / g) ** 2 if np.isfinite(gap) else 0.0
    a = prm[A_MAX] * (1.0 - (v / _fmax(v0, 0.1)) ** prm[DELTA] - inter)
    return _fmax(a, -prm[B_MAX])


@njit(cache=True)
def _occupy_row(d, width, lane_width, n_lanes, occupy_m, out):
    """Lanes (``out``, n_lanes booleans) that a vehicle at ``d`` (m) of ``width`` (m) occupies."""
    centre = np.floor(d / lane_width)
    for k in range(n_lanes):
        lo = _fmax(d - width / 2, k * lane_width)
        hi = _fmin(d + width / 2, (k + 1) * lane_width)
        out[k] = (hi - lo > occupy_m) or (centre == k)


@njit(cache=True)
def _neighbours(s_q, len_q, occ_q, s, length, occ, exclude):
    """Leader and follower of a query vehicle (s_q, len_q, lanes occ_q) among all (s, length,
    occ), skipping index ``exclude``: (leader, gap, follower, gap); −1 and inf when none."""
    lead, g_lead, foll, g_foll = -1, np.inf, -1, np.inf
    for j in range(len(s)):
        if j == exclude:
            continue
        share = False
        for k in range(occ.shape[1]):
            if occ_q[k] and occ[j, k]:
                share = True
                break
        if not share:
            continue
        ds = s[j] - s_q
        gap = np.abs(ds) - 0.5 * (length[j] + len_q)
        if ds > 0:
            if gap < g_lead:
                lead, g_lead = j, gap
        elif ds <= 0:
            if gap < g_foll:
                foll, g_foll = j, gap
    return lead, g_lead, foll, g_foll


@njit(cache=True)
def _with_host(x, host_value):
    """``x`` with the host's value appended (a new float64 array of len(x) + 1)."""
    out = np.empty(len(x) + 1)
    out[: len(x)] = x
    out[len(x)] = host_value
    return out


@njit(cache=True)
def _mobil_one(c, lane_c, n_lanes, acc, a_now, S, V, V0, L, occ, lead, g, prm):
    """MOBIL for traffic car ``c`` in ``lane_c``: the lane to change to, or −1 (see traffic.py)."""
    best_gain, best_lane = -np.inf, -1
    _, _, old_f, old_fg = _neighbours(S[c], L[c], occ[c], S, L, occ, c)
    one_hot = np.zeros(n_lanes, np.bool_)
    for step_dir in (1, -1):  # left, then right
        cand = lane_c + step_dir
        if cand < 0 or cand >= n_lanes:
            continue
        one_hot[:] = False
        one_hot[cand] = True
        nl, ngap, nf, nfgap = _neighbours(S[c], L[c], one_hot, S, L, occ, c)
        a_c_new = idm_scalar(V[c], V0[c], ngap, V[nl] if nl >= 0 else V[c], prm)
        a_n, a_n_new = 0.0, 0.0
        if nf >= 0:
            a_n = a_now[nf]
            a_n_new = idm_scalar(V[nf], V0[nf], nfgap, V[c], prm)
        a_o, a_o_new = 0.0, 0.0
        if old_f >= 0:  # the old follower then follows the car's current leader
            ld = lead[c]
            gap_o_new = old_fg + L[c] + g[c] if ld >= 0 else np.inf
            a_o = a_now[old_f]
            a_o_new = idm_scalar(V[old_f], V0[old_f], gap_o_new, V[ld] if ld >= 0 else V[old_f], prm)
        safe = (a_n_new >= -prm[B_SAFE]) and (nfgap > 1.0) and (ngap > 1.0)
        bias = prm[R_BIAS] if step_dir == 1 else -prm[R_BIAS]
        gain = a_c_new - acc[c] + prm[POLITE] * (a_n_new - a_n + a_o_new - a_o) - bias
        if safe and gain > prm[A_TH] and gain > best_gain:
            best_gain, best_lane = gain, cand
    return best_lane


@njit(cache=True)
def _idm_all(n, S, V, V0, L, occ, s, length, v, v_des, prm, pass_host):
    """Leaders (index, gap; the host as a virtual leader unless ``pass_host``) and IDM
    accelerations of the n traffic cars."""
    lead = np.empty(n, np.int64)
    g = np.empty(n)
    acc = np.empty(n)
    for i in range(n):
        li, gi, _, _ = _neighbours(S[i], L[i], occ[i], S, L, occ, i)
        if not pass_host:  # the paper's premise "the host is faster than the traffic"
            g_host = S[n] - s[i] - 0.5 * (length[i] + L[n])
            if s[i] < S[n] and g_host < gi:
                li, gi = n, g_host
        lead[i], g[i] = li, gi
        acc[i] = idm_scalar(v[i], v_des[i], gi, V[li] if li >= 0 else v[i], prm)
    return lead, g, acc


@njit(cache=True)
def _mobil_due(t_next, n_lanes, lane, lc_from, lc_t, next_decision, d, acc, S, V, V0, L, occ,
               lead, g, prm):
    """Decisions that fall due by ``t_next``: reschedule them and start the chosen lane changes
    (in place); returns how many started."""
    n = len(acc)
    any_due = False
    for i in range(n):
        if t_next >= next_decision[i]:
            any_due = True
    if not any_due:
        return 0
    due = np.empty(n, np.bool_)
    for i in range(n):
        due[i] = t_next >= next_decision[i] and lc_t[i] < 0
        if t_next >= next_decision[i]:
            next_decision[i] += prm[PERIOD]
    # the IDM acceleration every vehicle has now (the host: as an IDM car at its own speed)
    a_now = _with_host(acc, 0.0)
    hl, hg, _, _ = _neighbours(S[n], L[n], occ[n], S, L, occ, n)
    a_now[n] = idm_scalar(V[n], V0[n], hg, V[hl] if hl >= 0 else V[n], prm)
    chosen = np.full(n, -1, np.int64)
    for c in range(n):
        if due[c]:
            chosen[c] = _mobil_one(c, lane[c], n_lanes, acc, a_now, S, V, V0, L, occ, lead, g, prm)
    started = 0
    for c in range(n):
        if chosen[c] >= 0:
            lc_from[c] = d[c]
            lane[c] = chosen[c]
            lc_t[c] = 0.0
            started += 1
    return started


@njit(cache=True)
def _move(dt, s, d, v, acc, lane, lc_from, lc_t, sec_s0, sec_k, lane_width, prm, s_out, v_out):
    """Longitudinal (``s_out``, ``v_out``) and lane-change (``d``, ``lc_t`` in place) motion."""
    last = len(sec_s0) - 1
    for i in range(len(s)):
        k = sec_k[min(max(np.searchsorted(sec_s0, s[i], side="right") - 1, 0), last)]
        s_out[i] = s[i] + v[i] * dt / (1.0 - k * d[i])
        v_out[i] = _fmax(v[i] + acc[i] * dt, 0.0)
        if lc_t[i] >= 0:
            lc_t[i] += dt
            tau = _fmin(_fmax(lc_t[i] / prm[LC_S], 0.0), 1.0)
            target = (lane[i] + 0.5) * lane_width
            d[i] = lc_from[i] + (target - lc_from[i]) * (3 * tau ** 2 - 2 * tau ** 3.0)
            if tau >= 1.0:
                lc_t[i] = -1.0


@njit(cache=True)
def traffic_step(dt, t, s, d, v, v_des, length, width, lane, lc_from, lc_t, next_decision,
                 host_s, host_d, host_v, host_theta, host_length, host_width,
                 sec_s0, sec_k, lane_width, n_lanes, prm, pass_host, s_out, v_out, acc_out):
    """One traffic sub-step of ``dt`` s at time ``t`` (s): IDM, MOBIL when due, motion.

    New positions, speeds and accelerations go to ``s_out``, ``v_out``, ``acc_out``;
    ``d``, ``lane``, ``lc_from``, ``lc_t`` and ``next_decision`` change in place. The host
    (Frenet s, d in m, theta rad, v m/s, size m) is seen but not moved. Returns the number of
    lane changes started.
    """
    n = len(s)
    S, D, V = _with_host(s, host_s), _with_host(d, host_d), _with_host(v, host_v)
    V0 = _with_host(v_des, 1.0 if 1.0 > host_v else host_v)  # Python's max(v, 1.0)
    L, W = _with_host(length, host_length), _with_host(width, host_width)
    occ = np.zeros((n + 1, n_lanes), np.bool_)
    for i in range(n + 1):
        _occupy_row(D[i], W[i], lane_width, n_lanes, prm[OCC_M], occ[i])
    # the host "signals" a lane change: it also occupies where its lateral motion takes it
    signal = np.zeros(n_lanes, np.bool_)
    _occupy_row(host_d + host_v * np.sin(host_theta) * prm[SIGNAL_S], W[n], lane_width, n_lanes,
                prm[OCC_M], signal)
    for k in range(n_lanes):
        occ[n, k] = occ[n, k] or signal[k]
    lead, g, acc = _idm_all(n, S, V, V0, L, occ, s, length, v, v_des, prm, pass_host)
    started = _mobil_due(t + dt, n_lanes, lane, lc_from, lc_t, next_decision, d, acc, S, V, V0,
                         L, occ, lead, g, prm)
    _move(dt, s, d, v, acc, lane, lc_from, lc_t, sec_s0, sec_k, lane_width, prm, s_out, v_out)
    acc_out[:] = acc
    return started


@njit(cache=True)
def near_host(s, d, length, width, host_s, host_d, host_length, host_width):
    """Indices of cars whose centre is within reach of the host's (a superset of contacts)."""
    out = np.empty(len(s), np.int64)
    m = 0
    for i in range(len(s)):
        reach = 0.5 * (host_length + length[i]) + 1.0
        if np.abs(s[i] - host_s) < reach and np.abs(d[i] - host_d) < 0.5 * (host_width + width[i]) + 1.0:
            out[m] = i
            m += 1
    return out[:m]


@njit(cache=True)
def lane_gaps_kernel(n_lanes, lane_width, host_s, host_d, host_length, cars_s, cars_d, cars_length,
                     cars_width, kappa, occupy_m, cap):
    """Gap (m) along the host's line to the nearest car ahead in each lane, ``cap`` when none:
    ``ground_truth.lane_gaps``'s arithmetic per car (cars in the lanes they occupy)."""
    gaps = np.full(n_lanes, np.inf)
    occ = np.zeros(n_lanes, np.bool_)
    scale = 1.0 - kappa * host_d  # arc length along the host's line per unit of s
    for i in range(len(cars_s)):
        if not cars_s[i] > host_s:
            continue
        gap = _fmax((cars_s[i] - host_s) * scale - 0.5 * (cars_length[i] + host_length), 0.0)
        _occupy_row(cars_d[i], cars_width[i], lane_width, n_lanes, occupy_m, occ)
        for k in range(n_lanes):
            if occ[k]:
                gaps[k] = _fmin(gaps[k], gap)
    for k in range(n_lanes):
        gaps[k] = _fmin(gaps[k], cap)
    return gaps
