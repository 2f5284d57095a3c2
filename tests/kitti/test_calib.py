
import numpy as np
import pytest

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import kitti_sample_root
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import read_labels

SAMPLE = kitti_sample_root() / "training"


def calib(frame: str = "000000") -> Calibration:
    return Calibration.from_file(SAMPLE / "calib" / f"{frame}.txt")


def test_point_through_p2_by_hand():
    # X_rect = (1, 1.5, 10). P2 of frame 000000:
    # row 1: 707.0493*1 + 604.0814*10 + 45.75831 = 6793.62161
    # row 2: 707.0493*1.5 + 180.5066*10 - 0.3454157 = 2865.2945343
    # row 3: 10 + 0.004981016 = 10.004981016
    uv, depth = calib().rect_to_image(np.array([[1.0, 1.5, 10.0]]))
    assert depth[0] == pytest.approx(10.004981016)
    assert uv[0, 0] == pytest.approx(6793.62161 / 10.004981016, abs=1e-6)
    assert uv[0, 1] == pytest.approx(2865.2945343 / 10.004981016, abs=1e-6)


def test_p3_differs_from_p2_by_the_baseline_only_once():
    c = calib()
    pt = np.array([[0.0, 0.0, 20.0]])
    u2 = c.rect_to_image(pt, cam=2)[0][0, 0]
    u3 = c.rect_to_image(pt, cam=3)[0][0, 0]
    # by hand from the rows of P2 and P3: u = (604.0814*20 + t_x) / (20 + t_z)
    assert u2 == pytest.approx((604.0814 * 20 + 45.75831) / (20 + 0.004981016))
    assert u3 == pytest.approx((604.0814 * 20 - 334.1081) / (20 + 0.003201153))


def test_velo_rect_round_trip_and_4x4_inverse():
    c = calib()
    rng = np.random.default_rng(0)
    pts = rng.uniform(-50, 50, size=(1000, 3))
    back = c.rect_to_velo(c.velo_to_rect(pts))
    np.testing.assert_allclose(back, pts, atol=1e-9)
    np.testing.assert_allclose(c.T_rect_velo @ c.T_velo_rect, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(c.host_to_rect(c.rect_to_host(pts)), pts, atol=1e-9)


def test_host_frame_axes():
    c = calib()
    # a LiDAR point 10 m ahead, 2 m to the left, on the ground (z_velo = -1.73)
    host = c.velo_to_host(np.array([[10.0, 2.0, -1.73]]))[0]
    np.testing.assert_allclose(host, [-2.0, 10.0, 0.0], atol=1e-12)


def test_velo_to_rect_matches_matrix_product():
    c = calib()
    x = np.array([5.0, -1.0, 0.5, 1.0])
    r0 = np.eye(4)
    r0[:3, :3] = c.R0_rect
    tr = np.vstack([c.Tr_velo_to_cam, [0, 0, 0, 1]])
    np.testing.assert_allclose(c.velo_to_rect(x[:3])[0], (r0 @ tr @ x)[:3], atol=1e-12)


@pytest.mark.parametrize("frame", ["000001", "000002"])
def test_projected_boxes_match_labelled_2d_boxes(frame):
    c = calib(frame)
    objs = [o for o in read_labels(SAMPLE / "label_2" / f"{frame}.txt")
            if o.type in ("Car", "Van", "Truck") and o.truncated < 0.01]
    assert objs
    for o in objs:
        uv, _ = c.rect_to_image(o.corners_rect())
        box = [uv[:, 0].min(), uv[:, 1].min(), uv[:, 0].max(), uv[:, 1].max()]
        np.testing.assert_allclose(box, o.bbox, atol=3.0)


def test_parse_by_key_in_any_order_and_text_round_trip(tmp_path):
    lines = (SAMPLE / "calib" / "000000.txt").read_text().splitlines()
    shuffled = tmp_path / "c.txt"
    shuffled.write_text("\n".join(reversed([ln for ln in lines if ln.strip()])) + "\n")
    a, b = calib(), Calibration.from_file(shuffled)
    np.testing.assert_array_equal(a.P2, b.P2)
    np.testing.assert_array_equal(a.Tr_velo_to_cam, b.Tr_velo_to_cam)
    c = Calibration.from_text(a.to_text())
    np.testing.assert_allclose(c.T_rect_velo, a.T_rect_velo, rtol=1e-11)


def test_calibration_is_frozen():
    with pytest.raises(AttributeError):
        calib().P2 = np.eye(3, 4)  # type: ignore[misc]


def test_frames_sharing_a_text_each_name_their_own_file(tmp_path):
    """KITTI's frames of one drive share one calibration text, parsed once: each frame still
    names its own file (in errors too), its matrices are the text's and cannot be changed."""
    text = "\n".join(ln for ln in (SAMPLE / "calib" / "000000.txt").read_text().splitlines()
                     if not ln.startswith("P3"))
    (tmp_path / "000007.txt").write_text(text)
    (tmp_path / "000008.txt").write_text(text)
    a, b = Calibration.from_file(tmp_path / "000007.txt"), Calibration.from_file(tmp_path / "000008.txt")
    assert (a.source.name, b.source.name) == ("000007.txt", "000008.txt")
    # 000000's P2 row 0 as in the file: 707.0493 0 604.0814 45.75831
    np.testing.assert_allclose(b.P2[0], [707.0493, 0.0, 604.0814, 45.75831])
    np.testing.assert_array_equal(b.T_rect_velo, calib().T_rect_velo)
    with pytest.raises(BadInput, match=r"000008\.txt: no P3"):
        b.P(3)
    with pytest.raises(ValueError, match="read-only"):
        b.P2[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        b.T_rect_velo[0, 0] = 1.0


def test_a_bad_text_read_twice_names_each_file(tmp_path):
    for name in ("000001.txt", "000002.txt"):
        (tmp_path / name).write_text("P2: 1 2 3 4 5 6 7 8 9 10 11 12\n")  # no R0_rect, Tr_velo_to_cam
        with pytest.raises(BadInput, match=rf"{name[:6]}\.txt: missing R0_rect"):
            Calibration.from_file(tmp_path / name)


def test_missing_r0_rect_names_file(tmp_path):
    bad = tmp_path / "000000.txt"
    bad.write_text("\n".join(ln for ln in (SAMPLE / "calib" / "000000.txt").read_text().splitlines()
                             if not ln.startswith("R0_rect")))
    with pytest.raises(BadInput, match=r"000000\.txt: missing R0_rect"):
        Calibration.from_file(bad)


def test_bad_number_names_line(tmp_path):
    bad = tmp_path / "c.txt"
    bad.write_text("P2: 1 2 3 x 5 6 7 8 9 10 11 12\n")
    with pytest.raises(BadInput, match=r"c\.txt:1: P2"):
        Calibration.from_file(bad)


def test_ray_through_pixel_hits_the_point():
    c = calib()
    pt = np.array([[2.0, 1.65, 20.0]])
    uv, _ = c.rect_to_image(pt)
    centre, dirs = c.image_to_rect_ray(uv)
    t = (pt[0, 2] - centre[2]) / dirs[0, 2]
    np.testing.assert_allclose(centre + t * dirs[0], pt[0], atol=1e-9)
