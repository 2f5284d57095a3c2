"""``indicators.mirror``: the indicators of a left-right flipped image, checked by hand and against
the ground truth of the mirrored scene (computed by ``sim.ground_truth``, not by ``mirror``)."""

import numpy as np
import pytest

from kitti_affordance.core.indicators import (
    INDEX,
    INDICATORS,
    NAMES,
    active_mask,
    inactive_values,
    mirror,
    mirror_normalised,
    normalise,
)
from kitti_affordance.sim.camera import preset
from kitti_affordance.sim.ground_truth import compute_indicators

W = 3.6  # m, lane width


def _scene(n, d, theta, cars_s, cars_d):
    k = len(cars_s)
    return compute_indicators(n, W, 100.0, d, theta, 4.5, np.asarray(cars_s, float), np.asarray(cars_d, float),
                              np.full(k, 4.5), np.full(k, 1.8))


def test_two_lane_scene_by_hand():
    """Host 1.0 m left of the right edge of a two-lane road, heading 0.05 rad left, one car ahead
    in the left lane 30 m away (centre to centre, gap 30 − 4.5 = 25.5 m)."""
    v = _scene(2, 1.0, 0.05, [130.0], [5.4])
    got = dict(zip(NAMES, mirror(v)))
    # in-lane system of the flipped image: the host is 1.0 m right of the left edge in the left lane
    assert got["angle"] == pytest.approx(0.05)
    assert (got["toMarking_ML"], got["toMarking_MR"]) == pytest.approx((-1.0, 2.6))
    assert got["toMarking_RR"] == pytest.approx(6.2) and got["toMarking_LL"] == -9.0  # no lane left of it
    assert (got["dist_LL"], got["dist_MM"], got["dist_RR"]) == (75.0, 60.0, pytest.approx(25.5))
    # on-marking system (1.0 m from the edge line, within 1.2 m): M the edge line, R the lane marking
    assert (got["toMarking_L"], got["toMarking_M"], got["toMarking_R"]) == (-7.0, pytest.approx(-1.0), pytest.approx(2.6))
    assert (got["dist_L"], got["dist_R"]) == (75.0, 60.0)


def test_inactive_sentinels_stay_sentinels():
    """Every system inactive: the mirror is the same vector (toMarking_M's sentinel +3 is not negated)."""
    np.testing.assert_array_equal(mirror(inactive_values()), inactive_values())
    v = _scene(3, 5.4, 0.0, [], [])  # centred in the middle lane: the on-marking system is off
    assert mirror(v)[INDEX["toMarking_M"]] == 3.0


def test_mirror_is_the_mirrored_scene():
    """2,000 random scenes (1–3 lanes, host anywhere across the road, up to 6 cars): ``mirror`` of
    the indicators equals the ground truth of the scene mirrored across the road (d → n·W − d,
    heading negated), and mirroring twice gives the indicators back."""
    rng = np.random.default_rng(7)
    for _ in range(2000):
        n = int(rng.integers(1, 4))
        d = float(rng.uniform(-0.5, n * W + 0.5))
        theta = float(rng.uniform(-0.3, 0.3))
        k = int(rng.integers(0, 7))
        cars_s = 100.0 + rng.uniform(-20.0, 70.0, k)
        cars_d = rng.uniform(0.3, n * W - 0.3, k)
        v = _scene(n, d, theta, cars_s, cars_d)
        twin = _scene(n, n * W - d, -theta, cars_s, n * W - cars_d)
        np.testing.assert_allclose(mirror(v), twin, atol=1e-9)
        np.testing.assert_allclose(mirror(mirror(v)), v, atol=1e-12)


def test_flip_is_the_mirror_of_the_torcs_camera():
    """Column u of a host-frame point and column of its mirror (Y → −Y) add up to width − 1, so
    ``img[:, ::-1]`` (column j → width − 1 − j) is the image of the mirrored world."""
    cam = preset("torcs")
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(3, 60, 50), rng.uniform(-8, 8, 50), rng.uniform(-1.2, 2, 50)])

    def columns(p):
        x = (cam.R_cam_host @ (p - cam.position_host).T)
        return (cam.K @ x)[0] / x[2]

    mirrored = pts * np.array([1.0, -1.0, 1.0])
    np.testing.assert_allclose(columns(pts) + columns(mirrored), cam.width - 1, atol=1e-9)


def test_active_mask_follows_each_indicators_threshold():
    """Inactive when a value lies at or beyond its threshold on the sentinel's side (one rule per
    indicator read from its definition); ``angle`` always active; NaN counts as active, as before."""
    rng = np.random.default_rng(0)
    lo = np.array([i.lo for i in INDICATORS]) - 2.0
    hi = np.array([i.hi for i in INDICATORS]) + 12.0
    v = rng.uniform(lo, hi, size=(500, 13))
    v[:20] = [i.threshold if i.threshold is not None else 0.0 for i in INDICATORS]  # exactly at it
    v[20:40] = inactive_values()
    v[40, 3] = np.nan
    want = np.ones_like(v, dtype=bool)
    for k, ind in enumerate(INDICATORS):
        if ind.inactive is None:
            continue
        toward_low = ind.inactive < ind.threshold  # e.g. toMarking_LL: −9 m sentinel, −8.2 m threshold
        want[:, k] = ~((v[:, k] <= ind.threshold) if toward_low else (v[:, k] >= ind.threshold))
    np.testing.assert_array_equal(active_mask(v), want)
    assert active_mask(v[40])[3] and not active_mask(v[20:40])[:, 1:].any() and active_mask(v[20:40])[:, 0].all()
    np.testing.assert_array_equal(active_mask(v[7]), want[7])  # one vector, as the controller passes it


def test_mirror_of_normalised_regressions_is_the_physical_mirror():
    """For active values inside every range, normalising the physical mirror (hand-checked above)
    equals mirroring the normalised values; twice is the identity, also outside [0.1, 0.9]."""
    rng = np.random.default_rng(1)
    lo = np.array([i.lo for i in INDICATORS])
    hi = np.array([i.hi for i in INDICATORS])
    thr = np.array([np.nan if i.threshold is None else i.threshold for i in INDICATORS])
    sent = np.array([np.nan if i.inactive is None else i.inactive for i in INDICATORS])
    inner_lo = np.where(sent == lo, np.maximum(lo, thr) + 0.01, lo)  # stay clear of the sentinels
    inner_hi = np.where(sent == hi, np.minimum(hi, thr) - 0.01, hi)
    v = rng.uniform(inner_lo, inner_hi, size=(300, 13))
    assert active_mask(v).all()
    np.testing.assert_allclose(mirror_normalised(normalise(v)), normalise(mirror(v)), atol=1e-12)
    raw = rng.uniform(-0.5, 1.5, size=(50, 13))
    np.testing.assert_allclose(mirror_normalised(mirror_normalised(raw)), raw, atol=1e-12)
    assert mirror_normalised(np.full(13, 0.3))[INDEX["dist_MM"]] == 0.3
    assert abs(mirror_normalised(np.full(13, 0.3))[INDEX["toMarking_LL"]] - 0.7) < 1e-12
