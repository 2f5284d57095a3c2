
import numpy as np
import pytest

from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.resources import kitti_sample_root
from kitti_affordance.kitti.labels import Object3D, box_corners_rect, read_labels, read_results, write_labels

SAMPLE = kitti_sample_root() / "training"


def test_reads_real_frame_with_dontcare():
    objs = read_labels(SAMPLE / "label_2" / "000001.txt")
    assert [o.type for o in objs].count("DontCare") == 4
    car = next(o for o in objs if o.type == "Car")
    assert (car.h, car.w, car.l) == (1.67, 1.87, 3.69)
    assert (car.x, car.y, car.z, car.ry) == (-16.53, 2.39, 58.49, 1.57)
    assert car.bbox == (387.63, 181.54, 423.81, 203.12)
    assert car.score is None


def test_corners_by_hand():
    # ry = 0: length along camera x; bottom face at y, top at y - h
    c = box_corners_rect(np.array([[1.5, 2.0, 4.0, 1.0, 1.7, 10.0, 0.0]]))[0]
    np.testing.assert_allclose(c[0], [3.0, 1.7, 11.0])
    np.testing.assert_allclose(c[2], [-1.0, 1.7, 9.0])
    np.testing.assert_allclose(c[4], [3.0, 0.2, 11.0])
    # ry = pi/2: x_obj maps to -z_cam  (R_y: x' = c x + s z, z' = -s x + c z)
    c = box_corners_rect(np.array([[1.5, 2.0, 4.0, 0.0, 0.0, 10.0, np.pi / 2]]))[0]
    np.testing.assert_allclose(c[0], [1.0, 0.0, 8.0], atol=1e-12)


def test_results_round_trip(tmp_path):
    objs = [Object3D("Car", 0.0, 0, -1.5, (10.0, 20.0, 110.5, 80.25), 1.5, 1.7, 4.2, 1.0, 1.65, 20.0, -1.57, 0.8765)]
    p = tmp_path / "000007.txt"
    write_labels(p, objs)
    back = read_results(p)
    assert back[0].score == pytest.approx(0.8765)
    assert back[0].bbox == (10.0, 20.0, 110.5, 80.25)
    assert len(p.read_text().split()) == 16


@pytest.mark.parametrize("line,match", [
    ("Car 0 0 0 1 2 3", r"x\.txt:2: expected 15 or 16 fields, got 7"),
    ("Car 0 0 0 1 2 3 4 1 1 1 1 1 abc 0", r"x\.txt:2: field 'abc' is not a number"),
    ("Car 0 0 0 1 2 3 4 1 1 1 1 1 nan 0", r"x\.txt:2: .*finite"),
])
def test_bad_lines_name_file_and_line(tmp_path, line, match):
    p = tmp_path / "x.txt"
    p.write_text("Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n" + line + "\n")
    with pytest.raises(BadInput, match=match):
        read_labels(p)


def test_crlf_and_blank_lines(tmp_path):
    p = tmp_path / "x.txt"
    p.write_bytes(b"Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\r\n\r\n")
    assert len(read_labels(p)) == 1


def test_2d_only_results_with_minus_one_dimensions(tmp_path):
    # KITTI's 2D detection results carry -1 for the 3D fields and -1000 for the location
    p = tmp_path / "000001.txt"
    p.write_text("Car -1 -1 -10 387.63 181.54 423.81 203.12 -1 -1 -1 -1000 -1000 -1000 -10 0.93\n")
    (o,) = read_results(p)
    assert o.bbox == (387.63, 181.54, 423.81, 203.12) and o.score == pytest.approx(0.93)
    p.write_text("Car -1 -1 -10 387.63 181.54 423.81 203.12 -1 2 -1 -1000 -1000 -1000 -10 0.93\n")
    with pytest.raises(BadInput, match="negative dimensions"):
        read_results(p)


PAIR = ("P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 0 0 700 180 0 0 0 1 0\n"
        "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nP3: 700 0 600 -350 0 700 180 0 0 0 1 0\n"
        "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n")


def test_boxes_move_to_image_3_by_their_disparity():
    from kitti_affordance.kitti.calib import Calibration
    from kitti_affordance.kitti.labels import boxes_in_camera
    calib = Calibration.from_text(PAIR)
    # a board 2 m wide, 1 cm deep, 10 m ahead: every corner at z = 10 ± 0.005 m, so both edges
    # move by -f·b / z = -350 / 10 = -35 px in image_3 (u3 - u2 = (P3[0,3] - P2[0,3]) / z)
    board = Object3D("Car", 0.0, 0, 0.0, (530.0, 150.0, 670.0, 220.0), 1.5, 0.01, 2.0, 0.0, 1.65, 10.0, 0.0)
    dc = Object3D("DontCare", -1, -1, -10, (100.0, 170.0, 120.0, 180.0), -1, -1, -1, -1000, -1000, -1000, -10)
    moved, dc3 = boxes_in_camera([board, dc], calib, 3)
    np.testing.assert_allclose(moved.bbox, (495.0, 150.0, 635.0, 220.0), atol=0.02)
    assert dc3 == dc  # no 3D box: left as it is
    assert boxes_in_camera([board], calib, 2) == [board]
    # a car 4 m long seen along its length (ry = pi/2), near face at z = 8 m, far face at 12 m,
    # centred 1 m left of the camera: its sides at x = -1.9 and -0.1 m; the edges move by the
    # extent of the corners u = 600 + 700·x/z in each camera (image_3: minus 350/z), corner by corner
    car = Object3D("Car", 0.0, 0, 0.0, (0.0, 0.0, 1.0, 1.0), 1.5, 1.8, 4.0, -1.0, 1.65, 10.0, np.pi / 2)
    xs = np.array([-1.9, -0.1])  # camera x of the car's sides (x = -1 ± 0.9)
    zs = np.array([8.0, 12.0])
    u2 = 600 + 700 * xs[:, None] / zs[None, :]
    u3 = u2 - 350 / zs[None, :]
    (got,) = boxes_in_camera([car], calib, 3)
    np.testing.assert_allclose(got.bbox[0], 0.0 + u3.min() - u2.min(), atol=1e-9)
    np.testing.assert_allclose(got.bbox[2], 1.0 + u3.max() - u2.max(), atol=1e-9)


def test_boxes_array_rows_are_the_label_fields():
    from kitti_affordance.kitti.labels import boxes_array, parse_label_line

    objs = [parse_label_line("Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59"),
            parse_label_line("Van 0.00 1 1.57 0 0 10 10 2.00 1.90 5.00 3.00 1.60 20.00 1.57")]
    # (h, w, l, x, y, z, ry) as written in columns 9-15 of each line
    assert boxes_array(objs).tolist() == [[1.65, 1.67, 3.64, -0.65, 1.71, 46.70, -1.59],
                                          [2.00, 1.90, 5.00, 3.00, 1.60, 20.00, 1.57]]
    assert boxes_array([]).shape == (0, 7)
