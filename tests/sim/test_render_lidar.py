"""Camera and LiDAR against hand-worked geometry."""

import math

import numpy as np

from kitti_affordance.sim.camera import KITTI_P2, KITTI_P3, Camera, camera_from_projection, preset
from kitti_affordance.sim.lidar import Lidar, LidarSpec
from kitti_affordance.sim.render import Renderer
from kitti_affordance.sim.road import Road, Section
from kitti_affordance.sim.scene import Scene, Vehicles

STRAIGHT = Road(n_lanes=3, lane_width=3.6, sections=(Section(1000.0, 0.0),), roadside="grass")


def _scene(vehicles: Vehicles) -> Scene:
    # host in the middle lane at s = 100 (world x = 100, y = 5.4), heading +x
    return Scene(STRAIGHT, vehicles, (100.0, 5.4, 0.0), host_s=100.0)


def _one(x: float, y: float, colour=(200, 30, 30), l=4.0, w=1.8, h=1.5) -> Vehicles:
    return Vehicles([[x, y]], [0.0], [[l, w, h]], [0], [colour])


def test_projection_by_hand() -> None:
    cam = preset("torcs")
    r = Renderer(cam)
    sc = _scene(Vehicles.empty())
    # a point 10.3 m ahead of the host at camera height projects to the principal point
    uv, depth = r.project(sc, np.array([[110.3, 5.4, 1.25]]))
    np.testing.assert_allclose(uv, [[139.5, 104.5]], atol=1e-9)
    np.testing.assert_allclose(depth, [10.0])
    # a ground point 10 m ahead of the camera, 2 m to the left: u = cx − f·2/10, v = cy + f·1.25/10
    uv, _ = r.project(sc, np.array([[110.3, 7.4, 0.0]]))
    np.testing.assert_allclose(uv, [[139.5 - 40.0, 104.5 + 25.0]], atol=1e-9)


def test_kitti_cameras_reproduce_p2_p3() -> None:
    for P in (KITTI_P2, KITTI_P3):
        cam = camera_from_projection(P, 1242, 375)
        K = cam.K
        c_rect = np.array([-cam.left, -(cam.up - 1.65), cam.forward - 0.27])  # centre in camera-0 axes
        np.testing.assert_allclose(K @ np.column_stack([np.eye(3), -c_rect]), P, atol=1e-9)
    baseline = preset("kitti", 2).left - preset("kitti", 3).left
    assert abs(baseline - 0.537) < 0.005  # image_3 ≈ 0.54 m to the right of image_2


def test_render_shapes_colours_and_occlusion() -> None:
    r = Renderer(preset("torcs"))
    empty = r.render(_scene(Vehicles.empty()))
    assert empty.shape == (210, 280, 3) and empty.dtype == np.uint8
    # a red car 15 m ahead in the host lane; its body covers the pixel below its roof centre
    sc = _scene(_one(100.0 + 15.0, 5.4))
    img = r.render(sc)
    uv, _ = r.project(sc, np.array([[113.0, 5.4, 0.5]]))  # centre of the rear face, 0.5 m high
    u, v = np.round(uv[0]).astype(int)
    px = img[v, u].astype(float)
    assert px[0] > 2.5 * px[1] and px[0] > 2.5 * px[2]  # red paint, shaded
    assert (img != empty).any(axis=2).sum() > 200
    # a blue car right behind it is hidden in the id buffer; a third car beside is visible
    both = Vehicles([[115.0, 5.4], [125.0, 5.4], [125.0, 1.8]], [0.0] * 3, [[4.0, 1.8, 1.5], [4.0, 1.8, 1.2], [4.0, 1.8, 1.5]],
                    [0] * 3, [(200, 30, 30), (30, 30, 200), (30, 200, 30)])
    ids = r.render_ids(_scene(both))
    counts = np.bincount(ids.ravel(), minlength=4)
    assert counts[1] > 0 and counts[2] == 0 and counts[3] > 0
    alone = r.render_box_alone(_scene(both), 1)
    assert alone.sum() > 0


def test_lidar_ground_and_box_by_hand() -> None:
    lidar = Lidar(LidarSpec(azimuth_step_deg=0.4, range_noise=0.0))
    rng = np.random.default_rng(0)
    pts, what = lidar.scan(_scene(Vehicles.empty()), rng, return_hits=True)
    assert (what == -1).all()
    np.testing.assert_allclose(pts[:, 2], -1.73, atol=1e-6)  # the ground, 1.73 m below the LiDAR
    rng_xy = np.hypot(pts[:, 0], pts[:, 1])
    # the lowest beam (−24.8°) meets the ground at 1.73 / tan(24.8°) = 3.75 m
    assert abs(rng_xy.min() - 1.73 / math.tan(math.radians(24.8))) < 1e-3
    # every downward beam whose ground range is within 120 m returns once per column (900 columns)
    elev = np.deg2rad(np.linspace(2.0, -24.8, 64))
    down = elev[elev < 0]
    assert len(pts) == 900 * int(np.sum(1.73 / np.tan(-down) / np.cos(down) <= 120.0))
    # a car 12 m ahead: its returns lie on its rear face x = 10 m (footprint centre 12, l = 4)
    sc = _scene(_one(112.0, 5.4))
    pts, what = lidar.scan(sc, rng, return_hits=True)
    car = pts[what == 0]
    assert len(car) > 50
    rear = car[:, 2] < -0.24  # below the roof (1.5 m high = −0.23 m in the LiDAR frame): the rear face
    assert rear.sum() > 20
    np.testing.assert_allclose(car[rear, 0], 10.0, atol=1e-6)
    roof = ~rear  # the LiDAR, 1.73 m high, also sees the 1.5 m roof from above
    np.testing.assert_allclose(car[roof, 2], -0.23, atol=1e-6)
    assert ((car[roof, 0] >= 10.0 - 1e-6) & (car[roof, 0] <= 14.0 + 1e-6)).all()
    assert (np.abs(car[:, 1]) <= 0.9 + 1e-6).all() and (car[:, 2] >= -1.73 - 1e-6).all() and (car[:, 2] <= -0.23 + 1e-6).all()
    assert ((pts[:, 3] >= 0) & (pts[:, 3] <= 1)).all()


def test_ground_atlas_markings_dashes_and_asphalt_by_hand() -> None:
    from kitti_affordance.sim.render import ATLAS_RES_D_M, ground_atlas
    from kitti_affordance.sim.textures import TEXEL_M

    road = Road(n_lanes=3, lane_width=3.6, sections=(Section(1000.0, 0.0),), roadside="grass", marking_wear=0.0,
                darkness=0.5, shoulder_width=1.0)
    atlas, d0 = ground_atlas(road)

    def at(s: float, d: float) -> np.ndarray:
        return atlas[int(s / TEXEL_M) % len(atlas), int(np.floor((d - d0) / ATLAS_RES_D_M))]

    paint = np.array([228, 228, 220])
    # solid edge lines at d = 0 and d = 10.8 m are painted everywhere along s
    for s in (0.1, 5.0, 30.0):
        np.testing.assert_array_equal(at(s, 0.01), paint)
        np.testing.assert_array_equal(at(s, 10.79), paint)
    # inner dashed lines at d = 3.6, 7.2 m: painted for s mod 12 in [0, 3), asphalt for [3, 12)
    np.testing.assert_array_equal(at(1.0, 3.6), paint)
    np.testing.assert_array_equal(at(13.0, 7.2), paint)
    assert at(6.0, 3.6)[0] < 200 and at(20.0, 7.2)[0] < 200
    # lane centre: grey asphalt 125 − 70·0.5 = 90 times a texture factor in [0.55, 1.45]
    px = at(10.0, 1.8).astype(float)
    assert 0.55 * 90 - 1 <= px[0] <= 1.45 * 90 + 1 and abs(px[0] - px[1]) <= 1
    # grass beyond the shoulder is green
    g = at(10.0, -5.0).astype(int)
    assert g[1] > g[0] + 20 and g[1] > g[2] + 20


def test_jitter_gain_exact_and_noise_statistics() -> None:
    from kitti_affordance.sim.render import Jitter

    flat = np.full((120, 160, 3), 100, np.uint8)
    out = Jitter(gain=(1.1, 1.0, 0.9), brightness=0.5).apply(flat, np.random.default_rng(0))
    np.testing.assert_array_equal(out[0, 0], [55, 50, 45])  # 100 · 1.1 · 0.5 = 55 etc.
    noisy = Jitter(noise=4.0).apply(flat, np.random.default_rng(1)).astype(float) - 100.0
    assert abs(noisy.mean()) < 0.2 and 3.7 < noisy.std() < 4.4  # σ 4, plus rounding
    again = Jitter(noise=4.0).apply(flat, np.random.default_rng(2)).astype(float) - 100.0
    assert abs(np.corrcoef(noisy.ravel(), again.ravel())[0, 1]) < 0.05  # other frames, other noise


def test_rolled_camera_path_matches_level_rows_path() -> None:
    # a roll of 1e-9 rad takes the per-pixel ground path; it must draw what the per-row path draws
    level = preset("torcs")
    rolled = Camera(**{**level.__dict__, "roll": 1e-9})
    sc = _scene(_one(115.0, 5.4))
    a, b = Renderer(level).render(sc), Renderer(rolled).render(sc)
    # rows from 110 down see the ground nearer than 1.25 · 200 / (110 − 104.5) ≈ 45 m (the far
    # cut-off differs by design: a forward distance per row, a ray length per pixel)
    differ = np.abs(a[110:].astype(int) - b[110:]).max(axis=2) > 3
    assert differ.mean() < 0.002
    assert (a[:104] == b[:104]).all()  # the sky


def test_box_windows_equal_full_image_silhouettes_and_behind_wrap_lidar() -> None:
    r = Renderer(preset("kitti"))
    both = Vehicles([[110.0, 5.4], [108.0, 1.8], [101.5, 9.0]], [0.0, 0.3, 0.0], [[4.0, 1.8, 1.5]] * 3, [0] * 3,
                    [(200, 30, 30)] * 3)
    sc = _scene(both)
    hulls = r.box_hulls(sc)
    for k, hull in enumerate(hulls):  # the third car is beside the camera, cut by the near plane
        full = r.render_box_alone(sc, k)
        win, x0, y0 = r.hull_window(hull)
        placed = np.zeros_like(full)
        placed[y0:y0 + win.shape[0], x0:x0 + win.shape[1]] = win
        assert full.sum() > 0 and np.array_equal(full, placed)
    # a car right behind the host spans azimuth ±180°: its front face x = −8 m gets the returns
    lidar = Lidar(LidarSpec(azimuth_step_deg=0.4, range_noise=0.0))
    pts, what = lidar.scan(_scene(_one(90.0, 5.4)), np.random.default_rng(0), return_hits=True)
    car = pts[what == 0]
    face = car[car[:, 2] < -0.24]
    assert len(face) > 50 and (car[:, 1] > 0).any() and (car[:, 1] < 0).any()
    np.testing.assert_allclose(face[:, 0], -8.0, atol=1e-6)
