"""Bootstrap over whole roads of a Table 1 row: distributions worked out by hand on two roads."""

from __future__ import annotations

import numpy as np
import pytest

from kitti_affordance.core.indicators import INDEX, NAMES
from kitti_affordance.eval.bootstrap import format_bootstrap, road_bootstrap, road_sums
from kitti_affordance.eval.table1 import PAPER_CONVNET_MAE

# one in-lane frame (every in-lane indicator active, the on-marking ones inactive)
FRAME = np.array([0.0, -5.5, -1.9, 1.7, 5.3, 30.0, 25.0, 30.0, -7.0, 3.0, 7.0, 75.0, 75.0])


def _case() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Road 7: three frames whose angle is off by 1 rad; road 9: one frame off by 5 rad; all else exact."""
    truth = np.tile(FRAME, (4, 1))
    pred = truth.copy()
    pred[:, INDEX["angle"]] += [1.0, 1.0, 1.0, 5.0]
    return pred, truth, np.array([7, 7, 7, 9])


def test_road_sums_add_each_roads_errors_and_scored_samples() -> None:
    pred, truth, roads = _case()
    ids, sums, counts = road_sums(pred, truth, roads)
    assert list(ids) == [7, 9]
    assert sums[:, INDEX["angle"]].tolist() == [3.0, 5.0] and counts[:, INDEX["angle"]].tolist() == [3.0, 1.0]
    assert counts[:, INDEX["toMarking_L"]].tolist() == [0.0, 0.0]  # inactive in lane: never scored
    assert sums[:, INDEX["dist_MM"]].tolist() == [0.0, 0.0] and counts[:, INDEX["dist_MM"]].tolist() == [3.0, 1.0]


def test_resamples_pool_the_drawn_roads_frames() -> None:
    # two draws of two roads: (7, 7) with probability 1/4 -> 1 rad; (7, 9) or (9, 7), 1/2 -> (3 + 5) / 4 = 2;
    # (9, 9), 1/4 -> 5. So the 90 % interval is [1, 5]; at or under an aim of 1.5: 1/4; of 2.0: 3/4.
    pred, truth, roads = _case()
    for aim, share in ((1.5, 0.25), (2.0, 0.75)):
        boot = road_bootstrap(pred, truth, roads, resamples=4000, aim={**PAPER_CONVNET_MAE, "angle": aim})
        b = boot["indicators"]["angle"]
        assert (b["lo"], b["hi"]) == pytest.approx((1.0, 5.0))
        assert b["at_or_under_aim"] == pytest.approx(share, abs=0.03)  # 4,000 draws: sd 0.007
    assert boot["roads"] == 2 and boot["resamples"] == 4000
    # with the angle over the aim in 1/4 of the resamples, all 13 are under in at most 3/4
    assert boot["all_at_or_under_aim"] <= boot["indicators"]["angle"]["at_or_under_aim"]
    # in-lane frames never score to_L, to_M, to_R, dist_L, dist_R: no resample has all 13 at the aim
    assert boot["all_at_or_under_aim"] == 0.0
    # the mean ratio runs over the 8 scored columns, 7 of them exact: angle's MAE / 2.0 / 8, so 1 / 16 to 5 / 16
    assert (boot["mean_ratio"]["lo"], boot["mean_ratio"]["hi"]) == pytest.approx((1 / 16, 5 / 16))


def test_a_resample_without_a_scored_sample_is_not_at_the_aim() -> None:
    # road 7's frames read the left lane marking exactly; road 9 has no left lane (to_LL inactive):
    # to_LL is scored only when road 7 is drawn, which misses (1/2)^2 = 1/4 of two-road resamples
    pred, truth, roads = _case()
    truth[3, INDEX["toMarking_LL"]] = pred[3, INDEX["toMarking_LL"]] = -9.0
    boot = road_bootstrap(pred, truth, roads, resamples=4000, seed=3)
    assert boot["indicators"]["toMarking_LL"]["at_or_under_aim"] == pytest.approx(0.75, abs=0.03)
    assert boot["indicators"]["toMarking_L"] == {"lo": None, "hi": None, "at_or_under_aim": 0.0}  # never scored
    assert boot["seed"] == 3 and len(format_bootstrap(boot)) == len(NAMES) + 2
