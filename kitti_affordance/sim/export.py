"""Synthetic KITTI-layout data sets from the simulator (``make_synthetic_kitti``, SPEC §5).

Writes ``out/training/{image_2,image_3,label_2,calib,velodyne}/<frame>.*`` (train and val
roads) and ``out/testing/…`` (test roads, labelled: the set is synthetic) exactly in KITTI's
formats (through the ``kitti/`` writers), ``out/ImageSets/{train,val,test}.txt`` (test.txt names
``testing/`` frames, the KITTI tools' convention; frame ids are unique across both), a sidecar
``out/sim/<frame>.json`` with each frame's simulator ground truth, and ``out/report.json``.

Frames are grouped by road (``frames_per_road`` consecutive frames share one road); whole roads
go to one split, so splits never share a road. Some paint colours and body shapes appear only
outside train. Every frame is drawn from ``(seed, frame index)`` alone, so a frame's bytes do not
depend on the number of workers or on which frames were already there; the calib file is written
last and marks a complete frame, so a rerun skips complete frames.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from tqdm import tqdm

from kitti_affordance.core.config import at_least, fraction, positive, ranged
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_bytes, write_report, write_text
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.core.workers import worker_initializer
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.labels import Object3D, write_labels
from kitti_affordance.kitti.lidar import write_velodyne
from kitti_affordance.sim.camera import (
    KITTI_CAM0_FORWARD,
    KITTI_CAM0_HEIGHT,
    KITTI_LIDAR_HEIGHT,
    KITTI_P0,
    KITTI_P1,
    KITTI_P2,
    KITTI_P3,
    preset,
)
from kitti_affordance.sim.lidar import Lidar, LidarSpec
from kitti_affordance.sim.render import Jitter, Renderer
from kitti_affordance.sim.road import Road
from kitti_affordance.sim.scene import (
    PALETTE,
    SHAPE_CLASS,
    SHAPES,
    Scene,
    Vehicles,
    draw_vehicle_attributes,
    vehicles_from_frenet,
)

log = logging.getLogger(__name__)
SPLITS = ("train", "val", "test")
FOLDERS = ("image_2", "image_3", "label_2", "velodyne", "calib")


@dataclass(frozen=True)
class SyntheticConfig:
    """Settings of ``make_synthetic_kitti`` (configs/synthetic.yaml); distances in m."""

    frames_per_road: int = at_least(10, 1)
    road_length: float = at_least(2000.0, 200)
    split_cycle: tuple[str, ...] = ("train", "val", "test", "train", "train", "train", "val", "train", "train", "test")
    empty_fraction: float = fraction(0.08)
    lane_occupancy: float = fraction(0.85)
    min_range: float = at_least(2.0, 0, below="max_range")
    max_range: float = positive(60.0)
    far_limit: float = positive(95.0)
    behind_probability: float = fraction(0.4)
    lateral_jitter: float = at_least(0.35, 0)
    heading_jitter_deg: float = at_least(2.0, 0)
    held_out_colours: tuple[int, ...] = at_least((20, 21, 22, 23), 0)
    held_out_shapes: tuple[int, ...] = at_least((4, 6), 0)
    jitter: float = at_least(1.0, 0)
    azimuth_step_deg: float = positive(0.2)
    dontcare_min_height_px: float = at_least(12.0, 0)
    dontcare_max_depth: float = positive(80.0)
    min_visible_fraction: float = fraction(0.05)
    png_compression: int = ranged(1, 0, 9)

    def __post_init__(self) -> None:
        if not 0 <= self.png_compression <= 9:
            raise ValueError(f"png_compression must be a zlib level 0–9, got {self.png_compression}")
        bad = [s for s in self.split_cycle if s not in SPLITS]
        if bad or not self.split_cycle:
            raise ValueError(f"split_cycle must be a non-empty list of {SPLITS}, got {list(self.split_cycle)}")
        if self.frames_per_road < 1:
            raise ValueError("frames_per_road must be ≥ 1")
        if any(not 0 <= c < len(PALETTE) for c in self.held_out_colours):
            raise ValueError(f"held_out_colours must be palette indices 0–{len(PALETTE) - 1}")
        if any(not 0 <= s < len(SHAPES) for s in self.held_out_shapes):
            raise ValueError(f"held_out_shapes must be shape ids 0–{len(SHAPES) - 1} ({', '.join(SHAPES)})")


def kitti_calibration() -> Calibration:
    """The exported calibration: KITTI's P0–P3, identity R0_rect, the LiDAR 1.73 m high and
    camera 0 0.27 m ahead of it at 1.65 m, an IMU 0.81 m behind, 0.32 m left, 0.80 m below."""
    r = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])  # velo → camera axes
    cam_in_velo = np.array([KITTI_CAM0_FORWARD, 0.0, KITTI_CAM0_HEIGHT - KITTI_LIDAR_HEIGHT])
    tr = np.column_stack([r, -r @ cam_in_velo])
    imu = np.column_stack([np.eye(3), [-0.81, 0.32, -0.80]])
    return Calibration(P2=KITTI_P2.copy(), R0_rect=np.eye(3), Tr_velo_to_cam=tr, P0=KITTI_P0.copy(),
                       P1=KITTI_P1.copy(), P3=KITTI_P3.copy(), Tr_imu_to_velo=imu,
                       lidar_height=KITTI_LIDAR_HEIGHT)


def road_of_frame(cfg: SyntheticConfig, seed: int, frame: int) -> tuple[int, str, Road]:
    """(road index, split, road) of frame number ``frame``."""
    idx = frame // cfg.frames_per_road
    road = Road.random(np.random.default_rng([seed, 0, idx]), length=cfg.road_length)
    return idx, cfg.split_cycle[idx % len(cfg.split_cycle)], road


def draw_scene(cfg: SyntheticConfig, seed: int, frame: int) -> tuple[Scene, dict[str, Any]]:
    """The frame's scene and its description (road, split, host placement)."""
    road_idx, split, road = road_of_frame(cfg, seed, frame)
    rng = np.random.default_rng([seed, 1, frame])
    host_lane = int(rng.integers(0, road.n_lanes))
    host_s = float(rng.uniform(150.0, road.length - 250.0))
    host_d = float(road.lane_center(host_lane) + rng.uniform(-0.3, 0.3))
    host_off = float(rng.normal(0.0, 0.01))
    s_list, d_list = [], []
    if rng.random() >= cfg.empty_fraction:
        for lane in range(road.n_lanes):
            if rng.random() >= cfg.lane_occupancy:
                continue
            # nearest vehicle of the lane: its near face uniformly in [min_range, max_range] ahead
            gap_face = rng.uniform(cfg.min_range, cfg.max_range)
            ahead = [gap_face]
            while ahead[-1] < cfg.far_limit:
                ahead.append(ahead[-1] + rng.uniform(7.0, 45.0))
            for k, face in enumerate(ahead):
                s_list.append((host_s, face, +1))
                d_list.append(lane)
            if rng.random() < cfg.behind_probability:
                s_list.append((host_s, -rng.uniform(4.0, 30.0), -1))
                d_list.append(lane)
    n = len(s_list)
    allowed_c = np.arange(len(PALETTE))
    allowed_s = np.arange(len(SHAPES))
    if split == "train":
        allowed_c = np.setdiff1d(allowed_c, cfg.held_out_colours)
        allowed_s = np.setdiff1d(allowed_s, cfg.held_out_shapes)
    lwh, shape, colour = draw_vehicle_attributes(rng, n, allowed_s, allowed_c)
    s = np.zeros(n)
    for i, (s0, face, direction) in enumerate(s_list):  # centre from the near face distance
        s[i] = s0 + face + direction * lwh[i, 0] / 2
    lanes = np.asarray(d_list, dtype=np.int64)
    d = road.lane_center(lanes) + rng.uniform(-cfg.lateral_jitter, cfg.lateral_jitter, n) if n else np.zeros(0)
    head = np.deg2rad(rng.normal(0.0, cfg.heading_jitter_deg, n))
    if n:  # a vehicle beside the host must not overlap it (host footprint ±2.5 m, same lane)
        same = (lanes == host_lane) & (np.abs(s - host_s) < lwh[:, 0] / 2 + 2.6)
        keep = ~same
        s, d, head, lwh, shape, colour = s[keep], d[keep], head[keep], lwh[keep], shape[keep], colour[keep]
    vehicles = vehicles_from_frenet(road, s, d, head, lwh, shape, colour)
    xy = road.frenet_to_world(host_s, host_d)[0]
    pose = (float(xy[0]), float(xy[1]), float(road.heading(host_s)[0] + host_off))
    scene = Scene(road, vehicles, pose, host_s)
    info = {"road": road_idx, "split": split, "n_lanes": road.n_lanes, "lane_width": road.lane_width,
            "host_lane": host_lane, "host_s": host_s, "host_d": host_d, "host_heading_offset": host_off}
    return scene, info


class FrameMaker:
    """Renders, scans and labels frames; holds the per-process cameras and LiDAR."""

    def __init__(self, cfg: SyntheticConfig) -> None:
        self.cfg = cfg
        self.calib = kitti_calibration()
        self.cam2 = Renderer(preset("kitti", 2))
        self.cam3 = Renderer(preset("kitti", 3))
        self.lidar = Lidar(LidarSpec(azimuth_step_deg=cfg.azimuth_step_deg, height=KITTI_LIDAR_HEIGHT))

    def snap(self, scene: Scene) -> Scene:
        """The scene with each vehicle's size, position and heading rounded to what a label line
        holds (0.01 m, 0.01 rad in the rectified frame), so the labels are exact for the images."""
        veh = scene.vehicles
        if not len(veh):
            return scene
        hx, hy, hyaw = scene.host_pose
        ch, sh = np.cos(hyaw), np.sin(hyaw)
        dx, dy = veh.xy[:, 0] - hx, veh.xy[:, 1] - hy
        host = np.column_stack([sh * dx - ch * dy, ch * dx + sh * dy, np.zeros(len(veh))])
        loc = np.round(self.calib.host_to_rect(host), 2)
        host = self.calib.rect_to_host(loc)
        ry = np.round(_wrap(-(veh.yaw - hyaw) - np.pi / 2), 2)
        psi = -ry - np.pi / 2
        fwd, left = host[:, 1], -host[:, 0]
        xy = np.column_stack([hx + ch * fwd - sh * left, hy + sh * fwd + ch * left])
        snapped = Vehicles(xy, psi + hyaw, np.round(veh.lwh, 2), veh.shape, veh.colour)
        return Scene(scene.road, snapped, scene.host_pose, scene.host_s)

    def labels(self, scene: Scene) -> tuple[list[Object3D], list[int | None]]:
        """KITTI labels of the scene (image_2) and, per vehicle, its label index (None: unlabelled)."""
        calib, cam = self.calib, self.cam2
        veh = scene.vehicles
        n = len(veh)
        per_vehicle: list[int | None] = [None] * n
        if n == 0:
            return [], per_vehicle
        hx, hy, hyaw = scene.host_pose
        ch, sh = np.cos(hyaw), np.sin(hyaw)
        dx, dy = veh.xy[:, 0] - hx, veh.xy[:, 1] - hy
        fwd, left = ch * dx + sh * dy, -sh * dx + ch * dy
        centre_host = np.column_stack([-left, fwd, np.zeros(n)])  # host frame: x right, y fwd, z up
        loc = calib.host_to_rect(centre_host)
        psi = veh.yaw - hyaw
        ry = _wrap(-psi - np.pi / 2)
        ids = cam.render_ids(scene)
        hulls = cam.box_hulls(scene)
        w_img, h_img = cam.camera.width, cam.camera.height
        counts = np.bincount(ids.ravel(), minlength=n + 2)
        rows: list[tuple[float, Object3D, int]] = []
        for k in range(n):  # one vehicle per iteration, pixel work vectorised inside its window
            if counts[k + 1] == 0 or hulls[k] is None:
                continue
            l, w, h = veh.lwh[k]
            box = np.array([h, w, l, *loc[k], ry[k]])
            pts = _box_edge_points(box)
            uv, depth = calib.rect_to_image(pts, cam=2)
            front = depth > 0.3
            if not front.any():
                continue
            u, v = uv[front, 0], uv[front, 1]
            full = (u.min(), v.min(), u.max(), v.max())
            trunc = _truncation(full, bool(front.all()), w_img, h_img)
            raster, vis = _visible_box(cam, hulls[k], ids, k + 1, counts[k + 1], full if front.all() else None)
            bbox = tuple(float(b) for b in raster)
            depth_k = float(loc[k][2])
            obj = self._object(bbox, vis, depth_k, int(veh.shape[k]), veh.lwh[k], loc[k], float(ry[k]), trunc)
            rows.append((depth_k, obj, k))
        rows.sort(key=lambda r: r[0])
        objects = []
        for i, (_, obj, k) in enumerate(rows):
            objects.append(obj)
            per_vehicle[k] = i
        return objects, per_vehicle

    def _object(self, bbox: tuple[float, ...], vis: float, depth: float, shape: int, lwh: np.ndarray,
                loc: np.ndarray, ry: float, trunc: float) -> Object3D:
        """One vehicle's KITTI label: ``DontCare`` when too far, too small (px) or too hidden, else its
        class with occlusion 0–3 from the visible fraction and ``alpha = ry − atan2(x, z)`` (rect)."""
        cfg = self.cfg
        if depth > cfg.dontcare_max_depth or bbox[3] - bbox[1] < cfg.dontcare_min_height_px or vis < cfg.min_visible_fraction:
            return Object3D("DontCare", -1.0, -1, -10.0, bbox, -1.0, -1.0, -1.0, -1000.0, -1000.0, -1000.0, -10.0)
        l, w, h = lwh
        occ = 0 if vis >= 0.99 else 1 if vis >= 0.6 else 2 if vis >= 0.25 else 3
        alpha = float(_wrap(ry - np.arctan2(loc[0], loc[2])))
        return Object3D(SHAPE_CLASS[shape], trunc, occ, alpha, bbox, float(h), float(w), float(l),
                        float(loc[0]), float(loc[1]), float(loc[2]), ry)

    def make(self, out: Path, seed: int, frame: int) -> dict[str, Any]:
        """Write frame ``frame``'s files (calib last); return its summary."""
        cfg = self.cfg
        fid = f"{frame:06d}"
        scene, info = draw_scene(cfg, seed, frame)
        scene = self.snap(scene)
        rng = np.random.default_rng([seed, 2, frame])
        jitter = Jitter.draw(rng, cfg.jitter) if cfg.jitter > 0 else None
        img2 = self.cam2.render(scene, jitter, rng)
        img3 = self.cam3.render(scene, jitter, rng)
        pts = self.lidar.scan(scene, rng)
        objects, per_vehicle = self.labels(scene)
        tr = out / frame_folder(info["split"])
        write_bytes(tr / "image_2" / f"{fid}.png", encode_png_fast(img2, cfg.png_compression))
        write_bytes(tr / "image_3" / f"{fid}.png", encode_png_fast(img3, cfg.png_compression))
        write_velodyne(tr / "velodyne" / f"{fid}.bin", pts)
        write_labels(tr / "label_2" / f"{fid}.txt", objects)
        veh = scene.vehicles
        hx, hy, hyaw = scene.host_pose
        ch, sh = np.cos(hyaw), np.sin(hyaw)
        vehicles = []
        for k in range(len(veh)):
            dx, dy = veh.xy[k, 0] - hx, veh.xy[k, 1] - hy
            vehicles.append({"x_host": float(sh * dx - ch * dy), "y_host": float(ch * dx + sh * dy),
                             "yaw_rel": float(_wrap(veh.yaw[k] - hyaw)), "l": float(veh.lwh[k, 0]),
                             "w": float(veh.lwh[k, 1]), "h": float(veh.lwh[k, 2]), "shape": SHAPES[int(veh.shape[k])],
                             "class": SHAPE_CLASS[int(veh.shape[k])], "colour": veh.colour[k].tolist(),
                             "label_index": per_vehicle[k]})
        # compact JSON: the C encoder (indented JSON goes through Python's, ~5 ms a frame)
        write_text(out / "sim" / f"{fid}.json",
                   json.dumps({"frame_id": fid, **info, "vehicles": vehicles}, separators=(",", ":"), allow_nan=False) + "\n")
        write_text(tr / "calib" / f"{fid}.txt", self.calib.to_text())
        return {"frame_id": fid, "split": info["split"], "labels": sum(not o.is_dontcare for o in objects),
                "dontcare": sum(o.is_dontcare for o in objects), "points": int(len(pts))}


def encode_png_fast(rgb: np.ndarray, level: int = 1) -> bytes:
    """H×W×3 uint8 RGB → PNG bytes (lossless): zlib ``level`` (0 = stored), Huffman coding only,
    the PNG "sub" filter. At level 1 as small as OpenCV's default for the (noisy) rendered
    images and about 20 % faster to write; level 0 is ~8× faster and ~1.9× larger."""
    params = [cv2.IMWRITE_PNG_COMPRESSION, int(level), cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_SUB,
              cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY]
    ok, buf = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR), params)
    if not ok:
        raise ValueError("PNG encoding failed")
    return buf.tobytes()


def frame_folder(split: str) -> str:
    """``testing`` for the test split (ImageSets/test.txt names testing/ frames), else ``training``."""
    return "testing" if split == "test" else "training"


def frame_split(cfg: SyntheticConfig, frame: int) -> str:
    """The split of frame number ``frame`` (its road's place in ``split_cycle``)."""
    return cfg.split_cycle[(frame // cfg.frames_per_road) % len(cfg.split_cycle)]


def frame_complete(out: Path, frame: int, cfg: SyntheticConfig | None = None) -> bool:
    """All five KITTI files of ``frame`` are there (calib is written last)."""
    fid = f"{frame:06d}"
    folder = out / frame_folder(frame_split(cfg or SyntheticConfig(), frame))
    ext = {"image_2": "png", "image_3": "png", "label_2": "txt", "velodyne": "bin", "calib": "txt"}
    return all((folder / f / f"{fid}.{ext[f]}").is_file() for f in FOLDERS) and \
        (out / "sim" / f"{fid}.json").is_file()


_WORKER: dict[str, Any] = {}


def _init_worker(cfg: SyntheticConfig, out: Path, seed: int) -> None:
    _WORKER.update(maker=FrameMaker(cfg), out=out, seed=seed)


def _work(frame: int) -> dict[str, Any]:
    return _WORKER["maker"].make(_WORKER["out"], _WORKER["seed"], frame)


def _run_pool(todo: list[int], workers: int, cfg: SyntheticConfig, out: Path, seed: int, bar: tqdm) -> list[dict[str, Any]]:
    """Write frames ``todo`` in ``workers`` processes; return their summaries.

    Where the OS can fork, the workers are forked from this process after it built the
    cameras and LiDAR (no re-import, no re-initialisation); OpenCV's thread pool is set to one
    thread around the fork (a fork while OpenCV holds worker threads can hang the children) and
    restored afterwards. Elsewhere the workers are spawned and build their own."""
    done = []
    if "fork" in multiprocessing.get_all_start_methods():
        _init_worker(cfg, out, seed)
        ctx, init, args = multiprocessing.get_context("fork"), None, ()
    else:
        ctx, init, args = multiprocessing.get_context("spawn"), _init_worker, (cfg, out, seed)
    n_threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        with ctx.Pool(workers, **worker_initializer(init, args)) as pool:
            for res in pool.imap_unordered(_work, todo):
                done.append(res)
                bar.update()
    finally:
        cv2.setNumThreads(n_threads)
    return done


def make_synthetic_kitti(out: Path, frames: int, seed: int, workers: int = 1,
                         config: SyntheticConfig | None = None, progress: bool = True) -> dict[str, Any]:
    """Write a synthetic KITTI-layout set of ``frames`` frames into ``out``; return the report."""
    t0 = time.time()
    cfg = config or SyntheticConfig()
    out = Path(out)
    if frames < 1:
        raise BadInput(None, f"--frames must be ≥ 1, got {frames}")
    if workers < 1:
        raise BadInput(None, f"--workers must be ≥ 1, got {workers}")
    if out.exists() and not out.is_dir():
        raise BadInput(out, "output path exists and is not a folder")
    for f in FOLDERS:
        for top in {frame_folder(frame_split(cfg, i)) for i in range(0, frames, cfg.frames_per_road)}:
            (out / top / f).mkdir(parents=True, exist_ok=True)
    todo = [i for i in range(frames) if not frame_complete(out, i, cfg)]
    skipped = [{"frame_id": f"{i:06d}", "reason": "already complete"} for i in range(frames) if i not in set(todo)]
    log.info("%d frames to write, %d already complete", len(todo), len(skipped))
    done: list[dict[str, Any]] = []
    bar = progress_bar(total=len(todo), desc="make_synthetic_kitti", unit="frame", disable=not progress)
    if workers == 1 or len(todo) <= 1:
        _init_worker(cfg, out, seed)
        for i in todo:
            done.append(_work(i))
            bar.update()
    else:
        done = _run_pool(todo, workers, cfg, out, seed, bar)
    bar.close()
    splits: dict[str, list[str]] = {s: [] for s in SPLITS}
    for i in range(frames):
        splits[frame_split(cfg, i)].append(f"{i:06d}")
    for name, ids in splits.items():
        write_text(out / "ImageSets" / f"{name}.txt", "".join(f"{fid}\n" for fid in ids))
    done.sort(key=lambda r: r["frame_id"])
    report = {
        "command": "make_synthetic_kitti",
        "inputs": {},
        "outputs": [str(out / d) for d in ("training", "testing", "ImageSets", "sim") if (out / d).is_dir()],
        "did": {"written": len(done), "labels": sum(r["labels"] for r in done),
                "dontcare": sum(r["dontcare"] for r in done), "lidar_points": sum(r["points"] for r in done),
                "splits": {k: len(v) for k, v in splits.items()},
                "roads": -(-frames // cfg.frames_per_road)},
        "skipped": skipped,
        "seconds": round(time.time() - t0, 3),
        "frames_per_second": round(len(done) / max(time.time() - t0, 1e-9), 3),
        "config": asdict(cfg), "seed": seed, "frames": frames,
    }
    write_report(out, report)
    return report


def _wrap(a: np.ndarray | float) -> np.ndarray:
    """Angles wrapped to [−π, π)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _truncation(full: tuple[float, float, float, float], all_front: bool, w_img: int, h_img: int) -> float:
    """KITTI truncation of a projected box ``full`` (u0, v0, u1, v1 px): the share of its area
    outside the image; 1 when part of the box is behind the camera."""
    inter = (max(0.0, min(full[2], w_img - 1) - max(full[0], 0.0))
             * max(0.0, min(full[3], h_img - 1) - max(full[1], 0.0)))
    area = max((full[2] - full[0]) * (full[3] - full[1]), 1e-9)
    return float(np.clip(1.0 - inter / area, 0.0, 1.0)) if all_front else 1.0


def _visible_box(cam: Any, hull: Any, ids: np.ndarray, vid: int, n_visible: int,
                 full: tuple[float, float, float, float] | None) -> tuple[np.ndarray, float]:
    """(2D box u0, v0, u1, v1 px of vehicle ``vid``'s visible pixels in id image ``ids``, visible
    fraction). The box alone (nothing in front) is rendered in its own window, where its visible
    pixels lie; sides that nothing hides take the exact projected extent ``full`` (clipped to the
    image; None: partly behind the camera, keep the raster), the others the rasterised one."""
    alone_mask, x0, y0 = cam.hull_window(hull)
    mh, mw = alone_mask.shape
    vis_v, vis_u = np.nonzero(ids[y0:y0 + mh, x0:x0 + mw] == vid)
    raster = np.array([vis_u.min() + x0, vis_v.min() + y0, vis_u.max() + x0, vis_v.max() + y0], float)
    vis = n_visible / max(int(alone_mask.sum()), 1)
    a_v, a_u = np.nonzero(alone_mask)
    if len(a_u) and full is not None:
        w_img, h_img = cam.camera.width, cam.camera.height
        whole = np.array([a_u.min() + x0, a_v.min() + y0, a_u.max() + x0, a_v.max() + y0], float)
        exact = np.clip(np.array(full), [0, 0, 0, 0], [w_img - 1, h_img - 1, w_img - 1, h_img - 1])
        raster = np.where(raster == whole, exact, raster)
        # a sliver hidden on one side and exact on the other can cross by < 1 px
        raster[2], raster[3] = max(raster[2], raster[0]), max(raster[3], raster[1])
    return raster, vis


def _box_edge_points(box: np.ndarray, steps: int = 16) -> np.ndarray:
    """Points along the 12 edges of a label box ``(h, w, l, x, y, z, ry)`` (rect frame, m)."""
    from kitti_affordance.kitti.labels import box_corners_rect

    c = box_corners_rect(box[None])[0]
    edges = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]])
    t = np.linspace(0.0, 1.0, steps + 1)[None, :, None]
    return (c[edges[:, 0]][:, None] * (1 - t) + c[edges[:, 1]][:, None] * t).reshape(-1, 3)
