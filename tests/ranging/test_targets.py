"""SPEC §2 targets on hand-built labels (see conftest.SIMPLE_CALIB: host x = x_rect, host y = z_rect)."""

import numpy as np
import pytest
from conftest import SIMPLE_CALIB, car_line

from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import parse_label_line
from kitti_affordance.ranging.targets import (
    closest_per_zone,
    range_targets,
    vehicle_mask,
    vehicle_positions_host,
    zone_of,
)

CAL = Calibration.from_text(SIMPLE_CALIB)


def objs(*lines):
    return [parse_label_line(ln) for ln in lines]


def test_zone_boundaries():
    x = np.array([-12.01, -12.0, -1.61, -1.6, 0.0, 1.6, 1.61, 12.0, 12.01])
    assert zone_of(x).tolist() == [-1, 0, 0, 1, 1, 1, 2, 2, -1]


def test_position_is_nearest_face_centre():
    # heading along +z, l = 4: the rear face centre is at z - 2; a car at (3, 20) → (3, 18)
    xy = vehicle_positions_host(objs(car_line(3.0, 20.0)), CAL)
    np.testing.assert_allclose(xy, [[3.0, 18.0]], atol=1e-5)
    # a car crossing (ry = 0, length along x) 10 m right: nearest face is its side, w = 1.8 → z - 0.9
    xy = vehicle_positions_host(objs(car_line(10.0, 30.0, ry=0.0)), CAL)
    np.testing.assert_allclose(xy, [[10.0, 29.1]], atol=1e-5)
    # a car to the left and level with us, ry = 0 (length 4 across x): nearest face is at x + 2
    xy = vehicle_positions_host(objs(car_line(-8.0, 0.0, ry=0.0)), CAL)
    np.testing.assert_allclose(xy, [[-6.0, 0.0]], atol=1e-5)


def test_closest_per_zone_and_range_boundaries():
    o = objs(
        car_line(-5.0, 6.0),              # left, y = 4
        car_line(-5.0, 3.99),             # left, y = 1.99: below 2 m, ignored
        car_line(0.0, 57.0),              # central, y = 55: counts (≤ 55)
        car_line(1.6, 57.01),             # central, y = 55.01: ignored
        car_line(1.61, 27.0),             # right, y = 25
        car_line(12.0, 20.0),             # right, y = 18: closer
        car_line(12.01, 30.0),            # x > 12: no zone
    )
    xy = vehicle_positions_host(o, CAL)
    frame = closest_per_zone(xy, (2.0, 55.0))
    assert frame == {"left": 0, "central": 2, "right": 5}
    near, present = range_targets(xy, "near")
    # near (2–25 m): left y=4 at x=-5; central absent → (0, 25); right closest y=18 at x=12
    np.testing.assert_allclose(near, [-5.0, 4.0, 0.0, 25.0, 12.0, 18.0], atol=1e-6)
    assert present.tolist() == [1, 0, 1]
    far, present = range_targets(xy, "far")
    # far (15–55 m): left absent → (-6.8, 55); central y=55 at x=0; right y=18 at x=12
    np.testing.assert_allclose(far, [-6.8, 55.0, 0.0, 55.0, 12.0, 18.0], atol=1e-6)
    assert present.tolist() == [0, 1, 1]


def test_classes_dontcare_van_truck():
    o = objs(car_line(0.0, 12.0, cls="Van"), car_line(0.0, 8.0, cls="Truck"),
             "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10")
    assert vehicle_mask(o).tolist() == [True, False, False]
    assert vehicle_mask(o, ("Car", "Van", "Truck")).tolist() == [True, True, False]


def _u_p2(calib, xy_host, z_host):
    """Pixel column where camera 2 shows host point (x, y, z), projected by hand with frame
    000002's P2 (fx 721.5377, cx 609.5593, P2[0,3] 44.85728, P2[2,3] 0.002745884)."""
    x, _, z = calib.host_to_rect(np.array([[xy_host[0], xy_host[1], z_host]]))[0]
    return (721.5377 * x + 609.5593 * z + 44.85728) / (z + 0.002745884)


def test_augmented_targets_project_where_the_sample_shows_the_car(kitti_sample):
    """The car of real frame 000002 (label x 3.18, y 2.27, z 34.38, l 4.36, ry -1.58): its rear
    face centre is rect (3.18 + 2.18·cos(-1.58)... ) = (3.2000, 2.27, 32.2001), worked by hand:
    the length direction (cos ry, 0, -sin ry) = (-0.00920, 0, 0.99996), times l/2 = 2.18.
      camera 2: u = (721.5377·3.2 + 609.5593·32.2001 + 44.85728) / 32.20285 = 682.60
      camera 3: u = (721.5377·3.2 + 609.5593·32.2001 - 339.5242) / 32.20283 = 670.66
      near input flipped about the 1242-wide image's centre 620.5: u' = 1241 - 682.60 = 558.40
      far input (crop from column 372) flipped about 372 + 248 = 620:   u' = 1240 - 682.60 = 557.40
    Each sample's label, projected through camera 2, must land on those columns (±0.5 px); the
    old labels (host x unchanged for image_3, x → -x for the flip) land 12 and 18 px away."""
    from kitti_affordance.kitti.labels import read_labels
    from kitti_affordance.ranging.targets import reference_points_rect, sample_positions

    calib = Calibration.from_file(kitti_sample / "training" / "calib" / "000002.txt")
    car = [o for o in read_labels(kitti_sample / "training" / "label_2" / "000002.txt") if o.type == "Car"]
    ref = reference_points_rect(car, calib)
    np.testing.assert_allclose(ref[0], [3.2000, 2.27, 32.2001], atol=2e-4)
    z_host = calib.rect_to_host(ref)[0, 2]
    plain = sample_positions(ref, calib, 2)[0]
    np.testing.assert_array_equal(plain, vehicle_positions_host(car, calib)[0])  # unaugmented: unchanged
    assert abs(_u_p2(calib, plain, z_host) - 682.60) < 0.5
    for camera, axis, want in ((3, None, 670.66), (2, 620.5, 558.40), (2, 620.0, 557.40)):
        label = sample_positions(ref, calib, camera, axis)[0]
        assert abs(_u_p2(calib, label, z_host) - want) < 0.5, (camera, axis)
        assert label[1] == pytest.approx(plain[1], abs=0.02)  # depth is what it was
    # the old labels miss: image_3 kept camera 2's x (12 px off), the flip was x → -x (18 px off here)
    assert abs(_u_p2(calib, plain, z_host) - 670.66) > 10
    assert abs(_u_p2(calib, (-plain[0], plain[1]), z_host) - 558.40) > 15


def test_zone_targets_of_several_samples_at_once():
    from kitti_affordance.ranging.targets import zone_targets

    # sample 0 (near, 2–25 m): left (-5, 4) and (-4, 4): equal y → the first; right (3, 30) out of range
    # sample 1 (far, 15–55 m): the same cars seen 20 m further: left y = 24 (first of equals), right y = 50
    # sample 2 (near) sees no vehicle at all in its zones: x = 20 is outside every zone
    xy = np.array([[[-5.0, 4.0], [-4.0, 4.0], [3.0, 30.0]],
                   [[-5.0, 24.0], [-4.0, 24.0], [3.0, 50.0]],
                   [[20.0, 5.0], [20.0, 6.0], [-20.0, 7.0]]])
    vals, present = zone_targets(xy, [(2.0, 25.0), (15.0, 55.0), (2.0, 25.0)])
    np.testing.assert_allclose(vals, [[-5.0, 4.0, 0.0, 25.0, 6.8, 25.0],
                                      [-5.0, 24.0, 0.0, 55.0, 3.0, 50.0],
                                      [-6.8, 25.0, 0.0, 25.0, 6.8, 25.0]], atol=1e-6)
    assert present.tolist() == [[1, 0, 0], [1, 0, 1], [0, 0, 0]]
    # no vehicle in the frame: every zone absent
    vals, present = zone_targets(np.zeros((2, 0, 2)), [(2.0, 25.0), (15.0, 55.0)])
    np.testing.assert_allclose(vals[1], [-6.8, 55.0, 0.0, 55.0, 6.8, 55.0])
    assert present.sum() == 0


def test_positions_in_views_are_the_single_views(kitti_sample):
    from kitti_affordance.kitti.labels import read_labels
    from kitti_affordance.ranging.targets import positions_in_views, reference_points_rect, sample_positions

    calib = Calibration.from_file(kitti_sample / "training" / "calib" / "000002.txt")
    ref = reference_points_rect(read_labels(kitti_sample / "training" / "label_2" / "000002.txt"), calib)
    for camera in (2, 3):
        axes = [None, 620.5, 620.0]
        many = positions_in_views(ref, calib, camera, axes)
        assert many.shape == (3, len(ref), 2)
        for a, one in zip(axes, many):
            np.testing.assert_allclose(one, sample_positions(ref, calib, camera, a), atol=1e-9)
