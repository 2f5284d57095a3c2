"""Table 1 scoring's breakdown (where the error is), worked by hand on five samples."""

import numpy as np
import pytest

from kitti_affordance.core.indicators import INDEX, NAMES
from kitti_affordance.eval.table1 import error_breakdown, format_breakdown, table_mae


def _five_samples():
    # every indicator equal to a value it is active at, in estimate and truth, except two columns
    base = np.array([0.0, -5.5, -1.9, 1.7, 5.3, 30.0, 30.0, 30.0, -4.0, 0.0, 4.0, 30.0, 30.0])
    truth, pred = np.tile(base, (5, 1)), np.tile(base, (5, 1))
    # toMarking_L: active while > -6.1 (sentinel -7); samples 0-2 active, 3-4 inactive
    truth[:, INDEX["toMarking_L"]] = [-3.0, -2.0, -4.0, -7.0, -7.0]
    pred[:, INDEX["toMarking_L"]] = [-3.5, -6.5, -4.2, -7.0, -5.0]
    # dist_MM: active while < 67.5; 60 m is active but outside the scored [2, 50] m
    truth[:, INDEX["dist_MM"]] = [10.0, 40.0, 60.0, 75.0, 12.0]
    pred[:, INDEX["dist_MM"]] = [14.0, 38.0, 50.0, 70.0, 75.0]
    return pred, truth


def test_breakdown_of_an_on_marking_offset_by_hand():
    pred, truth = _five_samples()
    r = error_breakdown(pred, truth)["toMarking_L"]
    # scored: samples 0, 1, 2 with errors 0.5, 4.5, 0.2 (estimates all under the truth)
    assert r["n"] == 3
    assert r["mae"] == pytest.approx(5.2 / 3)
    assert r["median"] == pytest.approx(0.5)
    assert r["bias"] == pytest.approx(-5.2 / 3)
    # sample 1 is read -6.5 <= -6.1: "no marking" where there is one, 4.5 of the 5.2 summed error
    assert r["missed"] == pytest.approx(1 / 3)
    assert r["missed_error_share"] == pytest.approx(4.5 / 5.2)
    assert r["mae_read_active"] == pytest.approx(0.35)
    # of the two inactive truths, sample 4 is read active (-5.0 > -6.1)
    assert r["n_inactive"] == 2 and r["false_active"] == pytest.approx(0.5)
    assert "close_n" not in r


def test_breakdown_of_a_gap_by_hand():
    pred, truth = _five_samples()
    r = error_breakdown(pred, truth)["dist_MM"]
    # scored: 10, 40 and 12 m (60 m lies outside [2, 50]); signed errors +4, -2, +63
    assert r["n"] == 3
    assert r["mae"] == pytest.approx(23.0) == table_mae(pred, truth)["dist_MM"]["mae"]
    assert r["median"] == pytest.approx(4.0)
    assert r["bias"] == pytest.approx(65 / 3)
    # the 12 m car read 75 m (inactive, >= 67.5): a third of the samples, 63 of 69 m of error
    assert r["missed"] == pytest.approx(1 / 3)
    assert r["missed_error_share"] == pytest.approx(63 / 69)
    assert r["mae_read_active"] == pytest.approx(3.0)
    # the one inactive truth (75 m) is read 70 m: still inactive
    assert r["n_inactive"] == 1 and r["false_active"] == 0.0
    # true gaps <= 15 m: 10 m read 14 (+4), 12 m read 75 (+63)
    assert r["close_n"] == 2 and r["close_bias"] == pytest.approx(33.5)


def test_breakdown_without_error_or_inactive_samples_says_none():
    pred, truth = _five_samples()
    r = error_breakdown(pred, truth)["angle"]  # exact everywhere, always active
    assert r["n"] == 5 and r["mae"] == 0.0 and r["missed"] == 0.0
    assert r["missed_error_share"] is None and r["n_inactive"] == 0 and r["false_active"] is None
    lines = format_breakdown(error_breakdown(pred, truth))
    assert len(lines) == 1 + len(NAMES)
    assert lines[9].split()[:6] == ["to_L", "3", "1.733", "0.500", "-1.733", "33.3"]


def test_paper_ratio_by_hand():
    from kitti_affordance.core.indicators import inactive_values
    from kitti_affordance.eval.table1 import paper_ratio

    truth = np.tile(inactive_values(), (2, 1))
    truth[:, INDEX["toMarking_ML"]], truth[:, INDEX["toMarking_MR"]] = -1.8, 1.8
    pred = truth.copy()
    pred[:, INDEX["angle"]] += [0.033, -0.033]  # the paper's angle MAE exactly: ratio 1
    pred[:, INDEX["toMarking_ML"]] += 0.31  # twice the paper's 0.155: ratio 2
    # three scored columns (angle, to_ML, to_MR at 0): (1 + 2 + 0) / 3; the 10 with no scored sample are left out
    assert paper_ratio(pred, truth) == pytest.approx(1.0)


def test_on_marking_state_by_hand():
    """Four hosts: on a marking 0.9 m and 1.15 m away (on-marking active: |to_M| the distance),
    in lane with markings 1.3 / 2.2 m and 1.25 / 2.25 m away (on-marking off: to_M at its
    sentinel 3, the distance min(|to_ML|, |to_MR|)). The 1.15 m host is read off (to_M 3), the
    1.3 m host read on (to_M 1.3): bins [0.9, 0.95) 1/1 read on, [1.15, 1.2) 0/1, [1.25, 1.3)
    0/1 (its truth off, read off), [1.3, 1.35) 1/1 read on where its truth is off."""
    from kitti_affordance.eval.table1 import nearest_marking_m, on_marking_state

    base = np.array([0.0, -9.0, -1.9, 1.7, 9.0, 75.0, 30.0, 75.0, -7.0, 3.0, 7.0, 75.0, 75.0])
    truth = np.tile(base, (4, 1))
    truth[0, [INDEX["toMarking_ML"], INDEX["toMarking_MR"], INDEX["toMarking_M"]]] = [-5.0, 5.0, -0.9]
    truth[1, [INDEX["toMarking_ML"], INDEX["toMarking_MR"], INDEX["toMarking_M"]]] = [-1.15, 2.35, -1.15]
    truth[2, [INDEX["toMarking_ML"], INDEX["toMarking_MR"]]] = [-1.3, 2.2]
    truth[3, [INDEX["toMarking_ML"], INDEX["toMarking_MR"]]] = [-2.25, 1.25]
    pred = truth.copy()
    pred[1, INDEX["toMarking_M"]] = 3.0
    pred[2, INDEX["toMarking_M"]] = 1.3
    np.testing.assert_allclose(nearest_marking_m(truth), [0.9, 1.15, 1.3, 1.25])
    rows = {(r["lo"], r["hi"]): r for r in on_marking_state(pred, truth)}
    assert len(rows) == 24 and sum(r["n"] for r in rows.values()) == 4
    assert rows[(0.9, 0.95)] == {"lo": 0.9, "hi": 0.95, "n": 1, "true_active": 1.0, "read_active": 1.0}
    assert rows[(1.15, 1.2)] == {"lo": 1.15, "hi": 1.2, "n": 1, "true_active": 1.0, "read_active": 0.0}
    assert rows[(1.25, 1.3)] == {"lo": 1.25, "hi": 1.3, "n": 1, "true_active": 0.0, "read_active": 0.0}
    assert rows[(1.3, 1.35)] == {"lo": 1.3, "hi": 1.35, "n": 1, "true_active": 0.0, "read_active": 1.0}
    assert rows[(1.0, 1.05)] == {"lo": 1.0, "hi": 1.05, "n": 0, "true_active": None, "read_active": None}
