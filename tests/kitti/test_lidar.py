
import numpy as np
import open3d as o3d
import pytest

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import kitti_sample_root
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import read_labels
from kitti_affordance.kitti.lidar import count_points_in_boxes, fit_ground_plane, read_velodyne, write_velodyne

SAMPLE = kitti_sample_root() / "training"


def test_read_write_round_trip(tmp_path):
    pts = np.arange(40, dtype=np.float32).reshape(10, 4)
    write_velodyne(tmp_path / "a.bin", pts)
    assert (tmp_path / "a.bin").stat().st_size == 160
    np.testing.assert_array_equal(read_velodyne(tmp_path / "a.bin"), pts)


def test_truncated_bin_is_bad_input(tmp_path):
    p = tmp_path / "000003.bin"
    p.write_bytes(b"\0" * 70)
    with pytest.raises(BadInput, match=r"000003\.bin: size 70 bytes is not a multiple of 16"):
        read_velodyne(p)


@pytest.mark.parametrize("column, refused", [(0, True), (1, True), (2, True), (3, False)])
def test_non_finite_coordinates_refused_reflectance_kept(tmp_path, column, refused):
    """A NaN or infinite x, y or z makes the scan bad input; a NaN reflectance alone does not."""
    pts = np.arange(40, dtype=np.float32).reshape(10, 4)
    pts[7, column] = np.nan if column % 2 else -np.inf
    write_velodyne(tmp_path / "000004.bin", pts)
    if refused:
        with pytest.raises(BadInput, match=r"000004\.bin: scan holds NaN or infinite coordinates"):
            read_velodyne(tmp_path / "000004.bin")
    else:
        got = read_velodyne(tmp_path / "000004.bin")
        assert np.isnan(got[7, 3]) and np.array_equal(got[:, :3], pts[:, :3])


def test_points_in_box_against_open3d():
    """Counts inside each real box agree with open3d's oriented-box test (a different computation)."""
    calib = Calibration.from_file(SAMPLE / "calib" / "000002.txt")
    objs = [o for o in read_labels(SAMPLE / "label_2" / "000002.txt") if not o.is_dontcare]
    pts = read_velodyne(SAMPLE / "velodyne" / "000002.bin")
    counts = count_points_in_boxes(pts, objs, calib)
    rect = calib.velo_to_rect(pts[:, :3])
    for o, n in zip(objs, counts):
        c, s = np.cos(o.ry), np.sin(o.ry)
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        centre = o.location - np.array([0, o.h / 2, 0])
        obb = o3d.geometry.OrientedBoundingBox(centre, rot, np.array([o.l, o.h, o.w]))
        ref = len(obb.get_point_indices_within_bounding_box(o3d.utility.Vector3dVector(rect)))
        assert abs(int(n) - ref) <= 1, (o.type, n, ref)
    car = counts[[o.type for o in objs].index("Car")]
    assert car > 20  # a car 34 m ahead gets tens of HDL-64E returns


@pytest.mark.parametrize("frame", ["000000", "000001", "000002"])
def test_ground_plane_is_about_camera_height_below(frame):
    calib = Calibration.from_file(SAMPLE / "calib" / f"{frame}.txt")
    abcd, inliers = fit_ground_plane(read_velodyne(SAMPLE / "velodyne" / f"{frame}.bin"), calib)
    assert inliers > 5000
    assert abcd[1] < -0.99  # normal up (camera y is down)
    # KITTI's cameras sit 1.65 m above the road: the plane passes about 1.65 m below the camera
    assert abcd[3] == pytest.approx(1.65, abs=0.12)


def test_ground_plane_of_a_synthetic_tilted_plane():
    calib = Calibration.from_text((SAMPLE / "calib" / "000000.txt").read_text())
    rng = np.random.default_rng(1)
    x = rng.uniform(2, 35, 4000)
    y = rng.uniform(-10, 10, 4000)
    z = -1.73 + 0.02 * x  # rises 2 cm a metre ahead
    pts = np.column_stack([x, y, z, np.zeros_like(x)])
    abcd, n = fit_ground_plane(pts, calib, max_height_m=5.0)
    rect = calib.velo_to_rect(pts[:, :3])
    np.testing.assert_allclose(rect @ abcd[:3] + abcd[3], 0.0, atol=1e-6)
    assert n == 4000


def test_points_in_two_boxes_by_hand():
    from kitti_affordance.kitti.lidar import points_in_boxes

    # box A: h 1.5, w 2, l 4 at (0, 1.6, 10), ry 0 (length along x): x ∈ [−2, 2], y ∈ [0.1, 1.6], z ∈ [9, 11]
    # box B: the same turned by ry = π/2 (length along z) at (5, 1.6, 20): x ∈ [4, 6], z ∈ [18, 22]
    boxes = np.array([[1.5, 2.0, 4.0, 0.0, 1.6, 10.0, 0.0], [1.5, 2.0, 4.0, 5.0, 1.6, 20.0, np.pi / 2]])
    pts = np.array([[1.9, 1.0, 10.9],    # in A (near its corner)
                    [2.1, 1.0, 10.0],    # just past A's end
                    [0.0, 0.0, 10.0],    # above A's top (y < 1.6 − 1.5)
                    [5.9, 1.5, 21.9],    # in B (near its corner)
                    [6.5, 1.5, 20.0],    # past B's side (w/2 = 1 across x)
                    [5.0, 1.5, 21.5]])   # in B, which would be outside B unturned (z ∈ [19, 21])
    inside = points_in_boxes(pts, boxes)
    assert inside.tolist() == [[True, False], [False, False], [False, False],
                               [False, True], [False, False], [False, True]]


def test_warm_up_leaves_nothing_to_compile_for_a_real_frame():
    """Pool workers fork after ``warm_up_kernels``: a frame of prepare must not need a kernel
    specialisation it did not warm (e.g. RANSAC's read-only triples), or every worker loads or
    compiles it again."""
    from kitti_affordance.kitti import lidar
    from kitti_affordance.kitti.frames import KittiFolder
    from kitti_affordance.ranging import area_resize
    from kitti_affordance.ranging.prepare import PrepareConfig, process_frame

    kernels = [lidar._velo_bounds, lidar._scan_pass, lidar._ransac_plane, lidar._refit_plane, lidar._scatter, lidar._within,
               area_resize._resize_area]
    lidar.warm_up_kernels()
    area_resize.warm_up()
    before = [len(k.signatures) for k in kernels]
    folder = KittiFolder.find(SAMPLE.parent)
    for f in folder.frame_ids():
        process_frame(folder, f, True, PrepareConfig())
    assert [len(k.signatures) for k in kernels] == before


def test_counts_in_two_boxes_by_hand_through_the_calibration():
    """The compiled scan pass counts the hand-worked points of ``test_points_in_two_boxes_by_hand``
    (A holds 1 of them, B 2) given as a LiDAR scan of frame 000000's calibration, one pass with
    the ground plane's candidates; a DontCare box counts 0."""
    from kitti_affordance.kitti.labels import parse_label_line
    from kitti_affordance.kitti.lidar import counts_and_ground_plane

    calib = Calibration.from_file(SAMPLE / "calib" / "000000.txt")
    objs = [parse_label_line("Car 0 0 0 0 0 0 0 1.5 2.0 4.0 0.0 1.6 10.0 0.0"),
            parse_label_line("DontCare -1 -1 -10 0 0 0 0 1.5 2.0 4.0 0.0 1.6 10.0 0.0"),
            parse_label_line(f"Van 0 0 0 0 0 0 0 1.5 2.0 4.0 5.0 1.6 20.0 {np.pi / 2}")]
    rect = np.array([[1.9, 1.0, 10.9], [2.1, 1.0, 10.0], [0.0, 0.0, 10.0],
                     [5.9, 1.5, 21.9], [6.5, 1.5, 20.0], [5.0, 1.5, 21.5]])
    scan = np.column_stack([calib.rect_to_velo(rect), np.zeros(len(rect))]).astype(np.float32)
    assert count_points_in_boxes(scan, objs, calib).tolist() == [1, 0, 2]
    counts, abcd, inliers = counts_and_ground_plane(scan, objs, calib)
    assert counts.tolist() == [1, 0, 2] and inliers == 0 and np.isnan(abcd).all()  # 6 points: no plane


def test_one_pass_gives_the_separate_functions_results():
    """``counts_and_ground_plane`` (prepare's single pass) equals ``count_points_in_boxes`` and
    ``fit_ground_plane`` run apart, on the three real frames; its counts equal numpy's exact
    test of every point (``points_in_boxes`` on the whole scan: no compiled pass, no bounds
    prefilter), and its plane lies about the cameras' 1.65 m below."""
    from kitti_affordance.kitti.labels import boxes_array
    from kitti_affordance.kitti.lidar import counts_and_ground_plane, points_in_boxes

    for frame in ("000000", "000001", "000002"):
        calib = Calibration.from_file(SAMPLE / "calib" / f"{frame}.txt")
        objs = read_labels(SAMPLE / "label_2" / f"{frame}.txt")
        pts = read_velodyne(SAMPLE / "velodyne" / f"{frame}.bin")
        counts, abcd, inliers = counts_and_ground_plane(pts, objs, calib, iterations=50)
        assert counts.tolist() == count_points_in_boxes(pts, objs, calib).tolist()
        keep = [i for i, o in enumerate(objs) if not o.is_dontcare]
        boxes = boxes_array([objs[i] for i in keep])  # checked by hand in test_labels
        reference = points_in_boxes(calib.velo_to_rect(pts[:, :3]), boxes).sum(axis=0)
        assert counts[keep].tolist() == reference.tolist() and counts.sum() == reference.sum() > 0
        assert abcd[1] < -0.99 and abcd[3] == pytest.approx(1.65, abs=0.12)
        ref_abcd, ref_inliers = fit_ground_plane(pts, calib, iterations=50)
        assert inliers == ref_inliers > 5000
        np.testing.assert_array_equal(abcd, ref_abcd)


def test_a_folder_or_missing_scan_is_named(tmp_path):
    (tmp_path / "000005.bin").mkdir()
    with pytest.raises(BadInput, match=r"000005\.bin: expected a velodyne file, found a folder"):
        read_velodyne(tmp_path / "000005.bin")
    with pytest.raises(BadInput, match=r"000006\.bin: velodyne file not found"):
        read_velodyne(tmp_path / "000006.bin")
