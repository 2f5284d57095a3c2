"""The near input's area resize: OpenCV's INTER_AREA weights, worked by hand and against OpenCV."""

import cv2
import numpy as np
import pytest

from kitti_affordance.ranging.area_resize import area_taps, resize_area


def test_taps_of_a_two_and_a_half_scale_by_hand():
    # 5 cells → 2: output 0 spans [0, 2.5): cells 0, 1 whole, half of cell 2; output 1 spans [2.5, 5)
    idx, w = area_taps(5, 2)
    assert idx.tolist() == [[0, 1, 2], [2, 3, 4]]
    np.testing.assert_allclose(w, [[0.4, 0.4, 0.2], [0.2, 0.4, 0.4]], atol=1e-7)


def test_taps_of_kitti_width_by_hand():
    # 1242 → 497: s = 2.49899…; output 0 spans [0, s): cells 0, 1 whole and 0.49899 of cell 2
    s = 1242 / 497
    idx, w = area_taps(1242, 497)
    assert idx[0, :3].tolist() == [0, 1, 2]
    np.testing.assert_allclose(w[0, :3], [1 / s, 1 / s, (s - 2) / s], rtol=1e-6)
    # output 1 spans [s, 2s) = [2.49899, 4.99799): 0.50101 of cell 2, cell 3 whole, 0.99799 of cell 4
    np.testing.assert_allclose(w[1, :3], [(3 - s) / s, 1 / s, (2 * s - 4) / s], rtol=1e-6)
    assert idx[1, :3].tolist() == [2, 3, 4]
    # every output cell's weights add up to one (no sliver under 1e-3 of a cell here)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-5)


def test_a_ramp_resized_by_hand():
    # img[y, x] = 10·y + x, 5×5 → 2×2: the mean of y over row 0's weights is 0.4·0 + 0.4·1 + 0.2·2 = 0.8,
    # over row 1's 0.2·2 + 0.4·3 + 0.4·4 = 3.2 (the same for x): out = 10·ȳ + x̄, rounded
    y, x = np.mgrid[0:5, 0:5]
    img = np.repeat((10 * y + x).astype(np.uint8)[:, :, None], 3, axis=2)
    out = resize_area(img, (2, 2))
    want = np.array([[8.8, 11.2], [32.8, 35.2]]).round()
    np.testing.assert_array_equal(out[:, :, 0], want)
    np.testing.assert_array_equal(out[:, :, 2], want)
    np.testing.assert_array_equal(resize_area(img[:, :, 0], (2, 2)), want)  # one channel


@pytest.mark.parametrize("h, w", [(375, 1242), (376, 1241), (370, 1224), (374, 1238)])
def test_kitti_sizes_agree_with_opencv(h, w):
    img = np.random.default_rng(h * w).integers(0, 256, (h, w, 3), dtype=np.uint8)
    ours = resize_area(img, (497, 150)).astype(int)
    ref = cv2.resize(img, (497, 150), interpolation=cv2.INTER_AREA).astype(int)
    assert ours.shape == (150, 497, 3)
    assert np.abs(ours - ref).max() <= 1  # the passes' order: a half within float32 rounding
    assert (ours != ref).mean() < 1e-4


def test_smooth_image_agrees_with_opencv_exactly_almost_everywhere():
    yy, xx = np.mgrid[0:375, 0:1242]
    img = np.stack([(xx * 255 // 1241), (yy * 255 // 374), ((xx + yy) % 256)], axis=2).astype(np.uint8)
    ours = resize_area(img, (497, 150))
    ref = cv2.resize(img, (497, 150), interpolation=cv2.INTER_AREA)
    assert (ours != ref).mean() < 1e-4


@pytest.mark.parametrize("size", [(64, 32), (600, 400)])  # integer scale 2; an upscale
def test_integer_scales_and_upscales_are_opencv_s(size):
    img = np.random.default_rng(1).integers(0, 256, (64, 128, 3), dtype=np.uint8)
    np.testing.assert_array_equal(resize_area(img, size), cv2.resize(img, size, interpolation=cv2.INTER_AREA))


def test_out_is_written_in_place_and_checked():
    # the ramp of test_a_ramp_resized_by_hand into a row of a 2-image batch filled with 7s
    y, x = np.mgrid[0:5, 0:5]
    img = np.repeat((10 * y + x).astype(np.uint8)[:, :, None], 3, axis=2)
    batch = np.full((2, 2, 2, 3), 7, np.uint8)
    got = resize_area(img, (2, 2), out=batch[1])
    assert np.shares_memory(got, batch)
    np.testing.assert_array_equal(batch[1, :, :, 1], [[9, 11], [33, 35]])  # 8.8, 11.2, 32.8, 35.2 rounded
    assert (batch[0] == 7).all()  # the other row untouched
    one = np.zeros((2, 2), np.uint8)
    resize_area(img[:, :, 0], (2, 2), out=one)  # one channel
    np.testing.assert_array_equal(one, [[9, 11], [33, 35]])
    big = np.random.default_rng(3).integers(0, 256, (64, 128, 3), dtype=np.uint8)
    up = np.zeros((400, 600, 3), np.uint8)
    resize_area(big, (600, 400), out=up)  # OpenCV's path (an upscale) fills it too
    np.testing.assert_array_equal(up, cv2.resize(big, (600, 400), interpolation=cv2.INTER_AREA))
    with pytest.raises(ValueError, match="shape"):
        resize_area(img, (2, 2), out=np.zeros((3, 2, 3), np.uint8))
    with pytest.raises(ValueError, match="C-contiguous uint8"):  # OpenCV's path checks it as well
        resize_area(big, (600, 400), out=np.zeros((400, 600, 3), np.float32))  # not silently cast
