"""Felzenszwalb HOG: checked against a slow per-pixel reference and hand-worked images."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from kitti_affordance.ranging.baselines.dpm.features import (
    feature_pyramid,
    hog31,
    hog31_reference,
    orientation_histograms,
)


def _reference_histograms(rgb: np.ndarray, sbin: int) -> np.ndarray:
    """Per-pixel loops: centred differences, strongest channel, nearest of 18 bins, triangle weights."""
    img = rgb.astype(np.float64)
    h, w = img.shape[:2]
    hc, wc = h // sbin, w // sbin
    pad = np.pad(img, ((1, 1), (1, 1), (0, 0)), mode="edge")
    out = np.zeros((hc, wc, 18))
    for y in range(hc * sbin):
        for x in range(wc * sbin):
            gx = pad[y + 1, x + 2] - pad[y + 1, x]
            gy = pad[y + 2, x + 1] - pad[y, x + 1]
            c = int(np.argmax(gx * gx + gy * gy))
            gx, gy = gx[c], gy[c]
            mag = math.hypot(gx, gy)
            ang = math.atan2(gy, gx) % (2 * math.pi)
            b = int(math.floor(ang / (2 * math.pi / 18) + 0.5)) % 18  # nearest bin, ties upward
            for cy in range(hc):
                wy = max(0.0, 1 - abs(y + 0.5 - (cy + 0.5) * sbin) / sbin)
                if wy == 0:
                    continue
                for cx in range(wc):
                    wx = max(0.0, 1 - abs(x + 0.5 - (cx + 0.5) * sbin) / sbin)
                    out[cy, cx, b] += mag * wx * wy
    return out


def test_histograms_match_per_pixel_reference():
    rng = np.random.default_rng(3)
    rgb = rng.integers(0, 256, (24, 32, 3)).astype(np.uint8)
    ours = orientation_histograms(rgb, 8)
    ref = _reference_histograms(rgb, 8)
    assert ours.shape == (3, 4, 18)
    # exact up to float32 rounding
    assert np.abs(ours - ref).sum() / ref.sum() < 1e-5


def test_vertical_step_edge_votes_in_bin_zero():
    # dark left half, bright right half: gradient (+x) → orientation 0 → bins 0 and 18 (insensitive 0)
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[:, 20:] = 200
    f = hog31(rgb, 8)
    assert f.shape == (5, 5, 31)
    edge = f[2, 2]  # cells 2 covers columns 16..23, holding the edge at 19|20
    assert edge[0] > 0.2 and edge[18] > 0.2
    assert np.allclose(np.delete(edge[:27], [0, 18]), 0)
    # the other sign of the gradient (bright left) goes to the opposite sensitive bin, 9
    g = hog31(np.ascontiguousarray(rgb[:, ::-1]), 8)[2, 2]
    assert g[9] > 0.2 and g[18] > 0.2 and g[0] == 0


def test_uniform_image_and_border_are_zero():
    f = hog31(np.full((48, 64, 3), 77, np.uint8), 8)
    assert f.shape == (6, 8, 31) and not f.any()
    rng = np.random.default_rng(0)
    g = hog31(rng.integers(0, 256, (48, 64, 3)).astype(np.uint8), 8)
    assert not g[0].any() and not g[-1].any() and not g[:, 0].any() and not g[:, -1].any()
    assert g[1:-1, 1:-1].any()


def test_contrast_gain_is_normalised_away():
    rng = np.random.default_rng(1)
    rgb = rng.integers(20, 120, (64, 64, 3)).astype(np.uint8)
    a = hog31(rgb, 8)
    b = hog31((rgb.astype(np.float32) * 2.0), 8)
    assert np.allclose(a, b, atol=2e-3)


def test_pyramid_levels_and_part_levels():
    rgb = np.random.default_rng(0).integers(0, 256, (128, 256, 3)).astype(np.uint8)
    pyr = feature_pyramid(rgb, sbin=8, interval=2, max_scale=1.0, min_root_cells=(4, 4))
    levels = pyr.root_levels()
    # root scales 1, 0.707, 0.5, 0.354, 0.25, 0.177 (>= 4 cells of 8 px: 128·s ≥ 32 → s ≥ 0.25)
    assert [round(s, 3) for s, _, _ in levels] == [1.0, 0.707, 0.5, 0.354, 0.25]
    for s, ri, pi in levels:
        # the part level has twice the root level's resolution (±1 cell of rounding)
        assert pyr.scales[pi] == pytest.approx(2 * s)
        assert abs(pyr.feats[pi].shape[0] - 2 * pyr.feats[ri].shape[0]) <= 1
    assert pyr.feats[levels[0][1]].shape == (16, 32, 31)


def test_compiled_features_equal_the_numpy_reference():
    rng = np.random.default_rng(5)
    grey = cv2.GaussianBlur(rng.integers(0, 256, (64, 104)).astype(np.uint8), (3, 3), 0)
    for sbin in (4, 8):  # one channel: the same arithmetic, float32 rounding apart
        np.testing.assert_allclose(hog31(grey, sbin), hog31_reference(grey, sbin), atol=1e-6)
    rgb = cv2.GaussianBlur(rng.integers(0, 256, (64, 104, 3)).astype(np.uint8), (3, 3), 0)
    a, b = hog31(rgb, 8), hog31_reference(rgb, 8)
    # colour: per pixel the channel of largest gradient; where two channels tie exactly the
    # reference's pick depends on cv2.magnitude's rounding, the compiled one takes the first
    assert np.mean(np.abs(a - b) < 1e-5) > 0.99 and np.abs(a - b).mean() < 1e-3


def test_a_window_of_rows_equals_those_rows_of_the_whole_map():
    rng = np.random.default_rng(6)
    rgb = rng.integers(0, 256, (96, 120, 3)).astype(np.uint8)
    whole = hog31(rgb, 8)
    part = hog31(rgb, 8, rows=(4, 7))
    np.testing.assert_array_equal(part[4:7], whole[4:7])
    assert not part[:4].any() and not part[7:].any()
    pyr = feature_pyramid(rgb, sbin=8, interval=2, max_scale=1.0, min_root_cells=(4, 4),
                          windows=[(2, 5), None, None, (0, 0)] + [None] * 10)
    np.testing.assert_array_equal(pyr.feats[0][2:5], hog31(rgb, 4)[2:5])
    assert not pyr.feats[0][:2].any() and not pyr.feats[3].any()


def test_octave_pair_equals_the_two_maps_of_the_reference():
    from kitti_affordance.ranging.baselines.dpm.features import hog31_octave
    rng = np.random.default_rng(8)
    grey = cv2.GaussianBlur(rng.integers(0, 256, (75, 109)).astype(np.uint8), (3, 3), 0)
    coarse, fine = hog31_octave(grey, 8, None, None)
    cut = grey[:72, :104]  # whole 8 px cells: the fine map is exactly twice the coarse one
    assert coarse.shape == (9, 13, 31) and fine.shape == (18, 26, 31)
    np.testing.assert_allclose(coarse, hog31_reference(cut, 8), atol=1e-6)
    np.testing.assert_allclose(fine, hog31_reference(cut, 4), atol=1e-6)
    # windows: each map's rows alone, equal to those of the whole maps, zero elsewhere
    c2, f2 = hog31_octave(grey, 8, (3, 5), (10, 12))
    np.testing.assert_array_equal(c2[3:5], coarse[3:5])
    np.testing.assert_array_equal(f2[10:12], fine[10:12])
    assert not c2[:3].any() and not c2[5:].any() and not f2[:10].any() and not f2[12:].any()
    c3, f3 = hog31_octave(grey, 8, (0, 0), (10, 12))  # an empty window: zeros, the other map kept
    assert not c3.any()
    np.testing.assert_array_equal(f3[10:12], fine[10:12])


def test_levels_below_the_first_octave_halve_the_level_above():
    from kitti_affordance.ranging.baselines.dpm.features import level_images
    rng = np.random.default_rng(9)
    rgb = rng.integers(0, 256, (101, 203, 3)).astype(np.uint8)
    imgs = level_images(rgb, [2.0 ** (-k / 2) for k in range(5)], interval=2)
    assert [im.shape[:2] for im in imgs] == [(101, 203), (71, 144), (50, 101), (35, 72), (25, 50)]
    # level 2 (scale 0.5) is level 0 averaged over 2×2 pixel blocks, rounded (the odd last row
    # and column dropped); level 4 the same of level 2
    up = rgb[:100, :202].astype(np.float64)
    mean = (up[0::2, 0::2] + up[1::2, 0::2] + up[0::2, 1::2] + up[1::2, 1::2]) / 4
    assert np.abs(imgs[2].astype(np.float64) - mean).max() <= 0.5 + 1e-9
    np.testing.assert_array_equal(imgs[0], rgb)
    assert np.abs(imgs[4].astype(np.float64) - imgs[2][:50, :100].astype(np.float64)
                  .reshape(25, 2, 50, 2, 3).mean(axis=(1, 3))).max() <= 0.5 + 1e-9
