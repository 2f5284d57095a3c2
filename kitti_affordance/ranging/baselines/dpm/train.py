"""Training the DPM car detector: a latent SVM with hard-negative mining (Felzenszwalb et al.).

Stages (each SVM is scikit-learn's ``LinearSVC`` with the hinge loss, no intercept: the bias is
a weight on a constant feature):

1. positives: the train split's ``Car`` boxes (and their mirror images); negatives never come
   from windows overlapping a ``Car``, ``Van``, ``Truck`` box (IoU ≥ ``negative_max_iou``) or
   lying mostly inside a ``DontCare`` region;
2. components by aspect ratio (sorted into ``n_components`` equal groups); root filters are
   trained on warped positives against random negatives, then ``root_mining_rounds`` rounds of
   hard negatives (windows scoring above −1);
3. parts: ``n_parts`` square filters at twice the resolution, placed greedily where the
   up-sampled root filter has most positive energy, initialised from it;
4. ``latent_rounds`` rounds: every positive takes its best placement (component, scale,
   position, part displacements) with box overlap ≥ ``positive_overlap``; hard negatives are
   mined with the full model; the SVM is retrained on positives + the negative cache.

Each sample's feature vector is non-zero only in its component's block, so the joint SVM
objective splits exactly into one SVM per component, which is how it is solved.
"""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from sklearn.svm import LinearSVC

from kitti_affordance.core.config import any_number, at_least, fraction, load_config, positive, ranged
from kitti_affordance.core.errors import BadInput
from kitti_affordance.core.fileio import write_report
from kitti_affordance.core.progress import progress_bar
from kitti_affordance.kitti.calib import Calibration
from kitti_affordance.kitti.frames import KittiFolder, KittiFrame
from kitti_affordance.kitti.images import read_image
from kitti_affordance.kitti.labels import Object3D, boxes_in_camera
from kitti_affordance.ranging.baselines.ap import DIFFICULTIES, average_precision, box_iou
from kitti_affordance.ranging.baselines.dpm.detect import (
    GroundBand,
    banded_pyramid,
    detect,
    pyramid_for,
    to_objects,
    write_results,
)
from kitti_affordance.ranging.baselines.dpm.features import NUM_FEATURES, Pyramid, hog31
from kitti_affordance.ranging.baselines.dpm.model import (
    Component,
    DPMModel,
    LevelScores,
    placement_box,
    placement_features,
    score_pyramid,
)

log = logging.getLogger(__name__)

BLOCKING_TYPES = ("Car", "Van", "Truck")


@dataclass(frozen=True)
class DPMTrainConfig:
    """``configs/dpm_car.yaml``: detector shape, pyramid, training schedule."""

    kind: str = "dpm"
    cls: str = "Car"
    n_components: int = at_least(2, 1)
    root_height_cells: int = at_least(4, 1)
    n_parts: int = at_least(6, 0)
    part_size_cells: int = at_least(3, 1)
    sbin: int = at_least(8, 1)
    interval: int = at_least(4, 1)
    max_scale: float = positive(1.0)
    min_scale: float = positive(0.12)
    deform_radius: int = at_least(3, 0)
    svm_c: float = positive(0.01)
    pos_min_height_px: float = at_least(20.0, 0)
    pos_max_truncation: float = fraction(0.3)
    pos_max_occlusion: int = ranged(2, 0, 3)
    mirror: bool = True
    random_negatives_per_frame: int = at_least(20, 0)
    hard_negatives_per_frame: int = at_least(20, 0)
    negative_cache_max: int = at_least(20000, 1)
    negative_max_iou: float = fraction(0.3)
    root_mining_rounds: int = at_least(1, 0)
    latent_rounds: int = at_least(2, 0)
    positive_overlap: float = fraction(0.6)
    max_train_frames: int = at_least(0, 0)  # 0: all
    max_val_frames: int = at_least(0, 0)
    detect_threshold: float = any_number(-0.8)
    seed: int = at_least(0, 0)
    use_image_3: bool = True            # train on both cameras, as the ConvNets are (val: image_2)
    random_negative_frames: int = at_least(1000, 1)  # frames, spread over the split, for the first negatives
    ground_band: bool = True            # mine and detect only where a vehicle on the ground can stand
    camera_height_m: float = positive(1.65)
    band_min_object_height_m: float = positive(1.2)
    band_max_object_height_m: float = positive(3.5)
    band_margin_px: float = at_least(20.0, 0)
    band_margin_frac: float = at_least(0.15, 0)

    def band(self) -> GroundBand | None:
        """The ground band of detection and mining (None: every placement)."""
        if not self.ground_band:
            return None
        return GroundBand(self.camera_height_m, self.band_min_object_height_m, self.band_max_object_height_m,
                          self.band_margin_px, self.band_margin_frac)


# ----------------------------------------------------------------------------- data
@dataclass
class Frame:
    """One training image: one camera of one KITTI frame, its labels in that camera's pixels and
    the horizon row (``P<cam>[1, 2]``, px). The image is read from disk each time it is asked for,
    so that a split of thousands of frames never sits in memory."""

    frame_id: str
    objects: list[Object3D]
    horizon_row: float
    width: int
    load: Callable[[], np.ndarray] = field(repr=False)
    flip: bool = False

    @property
    def rgb(self) -> np.ndarray:
        """H×W×3 uint8 RGB (mirrored left-right for a mirrored frame)."""
        img = self.load()
        return np.ascontiguousarray(img[:, ::-1]) if self.flip else img

    def positives(self, cfg: DPMTrainConfig) -> np.ndarray:
        """K×4 boxes of the class that are good enough to learn from."""
        b = [o.bbox for o in self.objects
             if o.type == cfg.cls and o.truncated <= cfg.pos_max_truncation
             and o.occluded <= cfg.pos_max_occlusion and o.bbox[3] - o.bbox[1] >= cfg.pos_min_height_px]
        return np.array(b, np.float64).reshape(-1, 4)

    def blockers(self) -> tuple[np.ndarray, np.ndarray]:
        """Boxes that negatives must avoid: (vehicles, DontCare regions)."""
        veh = np.array([o.bbox for o in self.objects if o.type in BLOCKING_TYPES], np.float64).reshape(-1, 4)
        dc = np.array([o.bbox for o in self.objects if o.is_dontcare], np.float64).reshape(-1, 4)
        return veh, dc

    def mirrored(self) -> "Frame":
        """The frame mirrored left-right: boxes ``x → width − x``."""
        w = self.width
        objs = [Object3D(o.type, o.truncated, o.occluded, o.alpha, (w - o.bbox[2], o.bbox[1], w - o.bbox[0], o.bbox[3]),
                         o.h, o.w, o.l, o.x, o.y, o.z, o.ry, o.score) for o in self.objects]
        return Frame(self.frame_id + "_m", objs, self.horizon_row, w, self.load, not self.flip)


def _camera_3_labels(objects: list[Object3D], calib: Calibration, camera_height_m: float) -> list[Object3D]:
    """image_2 labels moved to image_3 (:func:`boxes_in_camera`). A DontCare region has no depth: it
    is widened to the left by the disparity of the flat ground at its bottom edge (depth
    ``fy · camera_height / (y2 − cy)``, at least 2 m), so that it covers the region in image_3 too."""
    moved = boxes_in_camera(objects, calib, 3)
    fy, cy = calib.P2[1, 1], calib.P2[1, 2]
    baseline_px = calib.P2[0, 3] - calib.P(3)[0, 3]  # u_2 − u_3 = baseline_px / z
    out = []
    for o in moved:
        if o.is_dontcare:
            x1, y1, x2, y2 = o.bbox
            z = max(fy * camera_height_m / max(y2 - cy, 1e-3), 2.0)
            o = Object3D(o.type, o.truncated, o.occluded, o.alpha, (x1 - abs(baseline_px) / z, y1, x2, y2),
                         o.h, o.w, o.l, o.x, o.y, o.z, o.ry, o.score)
        out.append(o)
    return out


def _frames_of(kf: KittiFrame, cfg: DPMTrainConfig, both_cameras: bool) -> list[Frame]:
    """The training images of one KITTI frame (image_2, and image_3 when asked and present), each
    decoded once now; raises :class:`BadInput` naming the first file that cannot be read."""
    labels, calib, paths = kf.labels, kf.calib, kf.paths
    out = [Frame(kf.frame_id, labels, float(calib.P2[1, 2]), read_image(paths.image_2).shape[1],
                 functools.partial(read_image, paths.image_2))]
    if both_cameras and kf.has_image_3:
        objects = _camera_3_labels(labels, calib, cfg.camera_height_m)
        out.append(Frame(kf.frame_id + "_3", objects, float(calib.P(3)[1, 2]), read_image(paths.image_3).shape[1],
                         functools.partial(read_image, paths.image_3)))
    return out


def _load_frames(folder: KittiFolder, ids: list[str], what: str, cfg: DPMTrainConfig,
                 both_cameras: bool) -> tuple[list[Frame], list[dict]]:
    """The frames of ``ids``: image_2, and image_3 when ``both_cameras`` and the folder has it. Each
    image is decoded once here, so that a corrupt file is skipped and reported before training."""
    frames, skipped = [], []
    for fid in progress_bar(ids, desc=f"read {what}", unit="frame", leave=False):
        try:
            frames += _frames_of(folder.frame(fid), cfg, both_cameras)
        except BadInput as err:
            log.warning("skipping frame %s: %s", fid, err)
            skipped.append({"frame_id": fid, "file": str(err.path), "reason": err.problem})
    return frames, skipped


def negative_ok(boxes: np.ndarray, veh: np.ndarray, dc: np.ndarray, max_iou: float) -> np.ndarray:
    """Which N×4 windows may serve as negatives (no vehicle overlap, not inside DontCare)."""
    ok = np.ones(len(boxes), bool)
    if len(veh):
        ok &= box_iou(boxes, veh).max(axis=1) < max_iou
    if len(dc):
        iw = np.clip(np.minimum(boxes[:, None, 2], dc[None, :, 2]) - np.maximum(boxes[:, None, 0], dc[None, :, 0]), 0, None)
        ih = np.clip(np.minimum(boxes[:, None, 3], dc[None, :, 3]) - np.maximum(boxes[:, None, 1], dc[None, :, 1]), 0, None)
        area = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
        ok &= (iw * ih).max(axis=1) / np.maximum(area, 1e-9) < 0.5
    return ok


# ----------------------------------------------------------------------------- model set-up
def _init_components(frames: list[Frame], cfg: DPMTrainConfig) -> tuple[list[Component], list[np.ndarray]]:
    """Components by aspect ratio; returns them and, per component, the positive boxes' indices."""
    boxes = np.concatenate([f.positives(cfg) for f in frames])
    if len(boxes) < 2 * cfg.n_components:
        raise BadInput(None, f"only {len(boxes)} usable {cfg.cls} boxes in the train split; "
                             f"need at least {2 * cfg.n_components}")
    aspect = (boxes[:, 2] - boxes[:, 0]) / np.maximum(boxes[:, 3] - boxes[:, 1], 1e-6)
    order = np.argsort(aspect)
    groups = np.array_split(order, cfg.n_components)
    comps = []
    for g in groups:
        a = float(np.median(aspect[g]))
        rh = cfg.root_height_cells
        rw = max(2, int(round(a * rh)))
        comps.append(Component(root=np.zeros((rh, rw, NUM_FEATURES), np.float32),
                               parts=np.zeros((0, cfg.part_size_cells, cfg.part_size_cells, NUM_FEATURES), np.float32),
                               anchors=np.zeros((0, 2), np.int64), deform=np.zeros((0, 4), np.float32)))
    lo_hi = [(aspect[g].min(), aspect[g].max()) for g in groups]
    return comps, lo_hi


def _component_of(aspect: float, lo_hi: list[tuple[float, float]]) -> int:
    centres = np.array([(lo + hi) / 2 for lo, hi in lo_hi])
    return int(np.argmin(np.abs(np.log(aspect) - np.log(np.maximum(centres, 1e-6)))))


def warped_features(rgb: np.ndarray, box: np.ndarray, rh: int, rw: int, sbin: int) -> np.ndarray:
    """Root-filter features of a box warped to ``rh×rw`` cells (one cell of context each side)."""
    x1, y1, x2, y2 = box
    cw, ch = (x2 - x1) / rw, (y2 - y1) / rh
    src = np.float32([[x1 - cw, y1 - ch], [x2 + cw, y1 - ch], [x1 - cw, y2 + ch]])
    dst = np.float32([[0, 0], [(rw + 2) * sbin, 0], [0, (rh + 2) * sbin]])
    patch = cv2.warpAffine(rgb, cv2.getAffineTransform(src, dst), ((rw + 2) * sbin, (rh + 2) * sbin),
                           flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return hog31(patch, sbin)[1:-1, 1:-1]


def _root_block(comp: Component, root_feat: np.ndarray, bias_feature: float) -> np.ndarray:
    """A root-only feature vector in the component's block layout (parts/deform zero)."""
    vec = np.zeros(comp.dim(), np.float32)
    vec[: comp.root.size] = root_feat.ravel()
    vec[-1] = bias_feature
    return vec


def init_parts(comp: Component, n_parts: int, size: int, rng: np.random.Generator) -> None:
    """Place ``n_parts`` size×size parts where the 2×-upsampled root has most positive energy."""
    rh, rw = comp.root_shape
    up = np.repeat(np.repeat(comp.root, 2, axis=0), 2, axis=1)  # 2rh×2rw×31, part resolution
    energy = (np.maximum(up, 0) ** 2).sum(axis=2)
    size = min(size, 2 * rh, 2 * rw)
    parts, anchors = [], []
    e = energy.copy()
    for _ in range(n_parts):
        win = cv2.boxFilter(e, -1, (size, size), normalize=False, anchor=(0, 0),
                            borderType=cv2.BORDER_CONSTANT)[: 2 * rh - size + 1, : 2 * rw - size + 1]
        y, x = np.unravel_index(int(np.argmax(win)), win.shape)
        anchors.append((y, x))
        parts.append(up[y: y + size, x: x + size])
        e[y: y + size, x: x + size] = 0.0
    comp.parts = np.stack(parts).astype(np.float32)
    comp.anchors = np.array(anchors, np.int64)
    comp.deform = np.tile(np.array([0.0, 0.1, 0.0, 0.1], np.float32), (n_parts, 1))


def _fit(comp: Component, pos: np.ndarray, neg: np.ndarray, cfg: DPMTrainConfig, bias_feature: float) -> None:
    x = np.concatenate([pos, neg]).astype(np.float64)
    y = np.concatenate([np.ones(len(pos)), -np.ones(len(neg))])
    svm = LinearSVC(C=cfg.svm_c, loss="hinge", fit_intercept=False, dual=True, max_iter=5000,
                    random_state=cfg.seed)
    svm.fit(x, y)
    comp.set_vector(svm.coef_[0], bias_feature)


# ----------------------------------------------------------------------------- mining
def _frame_pyramid(model: DPMModel, frame: Frame, cfg: DPMTrainConfig) -> tuple[Pyramid, list[tuple[int, int]] | None]:
    """The pyramid that detection uses on this frame, and the root rows it scores (None: all):
    only the ground band's rows with ``ground_band``, so that mining sees what detection sees."""
    band = cfg.band()
    if band is None:
        return pyramid_for(model, frame.rgb), None
    return banded_pyramid(model, frame.rgb, frame.horizon_row, band)


def _scored_placements(model: DPMModel, ls: LevelScores) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns, N×4 raw (uncorrected) boxes (px) and scores of the placements that were scored."""
    ys, xs = np.nonzero(np.isfinite(ls.score))
    boxes = placement_box(model, model.components[ls.component], ls.scale, ys, xs, corrected=False)
    return ys, xs, boxes, ls.score[ys, xs]


def _mine_frame(model: DPMModel, frame: Frame, cfg: DPMTrainConfig, latent: bool,
                margin: float = -1.0) -> tuple[list[tuple[int, np.ndarray, np.ndarray]], list[tuple[int, np.ndarray]]]:
    """One pass over a frame → (latent positives ``(component, features, raw box ‖ gt box)``, hard
    negatives ``(component, features)``): each usable box's best-scoring placement overlapping it
    by ``positive_overlap``, and the hardest ``hard_negatives_per_frame`` windows per component
    that score above ``margin`` and touch no vehicle."""
    pyr, rows = _frame_pyramid(model, frame, cfg)
    gts = frame.positives(cfg) if latent else np.zeros((0, 4))
    veh, dc = frame.blockers()
    best: dict[int, tuple[float, LevelScores, int, int, np.ndarray]] = {}
    negs: list[tuple[float, LevelScores, int, int]] = []
    for ls in score_pyramid(model, pyr, rows=rows):
        ys, xs, boxes, sc = _scored_placements(model, ls)
        if len(gts) and len(sc):
            iou = box_iou(boxes, gts)
            for g in range(len(gts)):
                ok = np.flatnonzero(iou[:, g] >= cfg.positive_overlap)
                if ok.size:
                    i = ok[np.argmax(sc[ok])]
                    if g not in best or sc[i] > best[g][0]:
                        best[g] = (float(sc[i]), ls, int(ys[i]), int(xs[i]), boxes[i])
        hard = np.flatnonzero(sc > margin)
        if hard.size:
            hard = hard[np.argsort(-sc[hard])[: 20 * cfg.hard_negatives_per_frame]]
            hard = hard[negative_ok(boxes[hard], veh, dc, cfg.negative_max_iou)]
            negs += [(float(sc[i]), ls, int(ys[i]), int(xs[i])) for i in hard]
    negs.sort(key=lambda t: -t[0])
    taken = np.zeros(len(model.components), int)
    neg_out = []
    for _, ls, y, x in negs:  # the hardest few of each component
        if taken[ls.component] < cfg.hard_negatives_per_frame:
            taken[ls.component] += 1
            neg_out.append((ls.component, placement_features(model, pyr, ls, y, x)))
    pos_out = [(ls.component, placement_features(model, pyr, ls, y, x), np.concatenate([raw, gts[g]]))
               for g, (_, ls, y, x, raw) in best.items()]
    return pos_out, neg_out


def _random_negatives(model: DPMModel, frame: Frame, cfg: DPMTrainConfig, rng: np.random.Generator
                      ) -> list[tuple[int, np.ndarray]]:
    """``random_negatives_per_frame`` root windows at random levels and places (in the ground band's
    rows with ``ground_band``) that touch no vehicle, as root-only feature vectors."""
    pyr, rows = _frame_pyramid(model, frame, cfg)
    veh, dc = frame.blockers()
    levels = pyr.root_levels()
    out = []
    for _ in range(cfg.random_negatives_per_frame):
        ci = int(rng.integers(len(model.components)))
        comp = model.components[ci]
        li = int(rng.integers(len(levels)))
        scale, ri, _ = levels[li]
        feat = pyr.feats[ri]
        rh, rw = comp.root_shape
        r0, r1 = (0, feat.shape[0] - rh + 1) if rows is None else \
            (max(rows[li][0], 0), min(rows[li][1], feat.shape[0] - rh + 1))
        if r1 <= r0 or feat.shape[1] < rw:
            continue
        y = int(rng.integers(r0, r1))
        x = int(rng.integers(feat.shape[1] - rw + 1))
        box = placement_box(model, comp, scale, np.array([y]), np.array([x]), corrected=False)
        if negative_ok(box, veh, dc, cfg.negative_max_iou)[0]:
            out.append((ci, _root_block(comp, feat[y: y + rh, x: x + rw], model.bias_feature)))
    return out


# ----------------------------------------------------------------------------- training
@dataclass
class _Samples:
    """Per component: the positive and the cached negative feature vectors, and the SVM rounds."""

    model: DPMModel
    cfg: DPMTrainConfig
    pos: list[list[np.ndarray]]
    neg: list[list[np.ndarray]]
    rounds: list[dict[str, Any]] = field(default_factory=list)

    def fit(self, tag: str) -> None:
        """Retrain every component's SVM on its positives and negatives."""
        for ci, comp in enumerate(self.model.components):
            if self.pos[ci] and self.neg[ci]:
                _fit(comp, np.stack(self.pos[ci]), np.stack(self.neg[ci]), self.cfg, self.model.bias_feature)
        counts = {"positives": [len(p) for p in self.pos], "negatives": [len(n) for n in self.neg]}
        self.rounds.append({"stage": tag, **counts})
        log.info("%s: positives %s, negatives %s", tag, counts["positives"], counts["negatives"])

    def prune(self) -> None:
        """Keep the negatives that are still hard (score > −1), at most ``negative_cache_max``."""
        for ci, comp in enumerate(self.model.components):
            if not self.neg[ci]:
                continue
            arr = np.stack(self.neg[ci])
            s = arr @ comp.to_vector(self.model.bias_feature).astype(np.float32)
            keep = np.argsort(-s)[: self.cfg.negative_cache_max]
            keep = keep[s[keep] > -1.0] if (s[keep] > -1.0).sum() >= 10 else keep[:10]
            self.neg[ci] = [arr[i] for i in keep]


def _spread(frames: list[Frame], n: int) -> list[Frame]:
    """At most ``n`` frames spread evenly over ``frames``."""
    return frames if len(frames) <= n else [frames[i] for i in np.linspace(0, len(frames) - 1, n).astype(int)]


def _root_stage(model: DPMModel, frames: list[Frame], all_frames: list[Frame], lo_hi: list[tuple[float, float]],
                cfg: DPMTrainConfig, rng: np.random.Generator, progress: bool) -> _Samples:
    """Root filters: warped positives against random negatives, then rounds of hard negatives."""
    comps, bf = model.components, model.bias_feature
    samples = _Samples(model, cfg, [[] for _ in comps], [[] for _ in comps])
    for f in progress_bar(all_frames, desc="warped positives", unit="frame", leave=False, disable=not progress):
        boxes = f.positives(cfg)
        rgb = f.rgb if len(boxes) else None
        for b in boxes:
            ci = _component_of((b[2] - b[0]) / max(b[3] - b[1], 1e-6), lo_hi)
            rh, rw = comps[ci].root_shape
            samples.pos[ci].append(_root_block(comps[ci], warped_features(rgb, b, rh, rw, cfg.sbin), bf))
    for f in progress_bar(_spread(frames, cfg.random_negative_frames), desc="random negatives", unit="frame",
                          leave=False, disable=not progress):
        for ci, v in _random_negatives(model, f, cfg, rng):
            samples.neg[ci].append(v)
    samples.fit("root init")
    for r in range(cfg.root_mining_rounds):
        samples.prune()
        for f in progress_bar(frames, desc=f"root mining {r + 1}", unit="frame", leave=False, disable=not progress):
            for ci, v in _mine_frame(model, f, cfg, latent=False)[1]:
                samples.neg[ci].append(v)
        samples.fit(f"root mining {r + 1}")
    return samples


def _latent_stage(model: DPMModel, samples: _Samples, frames: list[Frame], all_frames: list[Frame],
                  cfg: DPMTrainConfig, rng: np.random.Generator, progress: bool) -> list[list[np.ndarray]]:
    """Parts, then latent rounds: each positive at its best placement, hard negatives with the full
    model. Returns per component the raw boxes beside their ground truth (N×8) of the last round."""
    comps = model.components
    for comp in comps:
        init_parts(comp, cfg.n_parts, cfg.part_size_cells, rng)
    samples.neg = [[] for _ in comps]  # old root-only vectors no longer fit the layout
    boxes_raw_gt: list[list[np.ndarray]] = [[] for _ in comps]
    for r in range(cfg.latent_rounds):
        samples.pos = [[] for _ in comps]
        boxes_raw_gt = [[] for _ in comps]
        for f in progress_bar(all_frames, desc=f"latent round {r + 1}", unit="frame", leave=False, disable=not progress):
            p_list, n_list = _mine_frame(model, f, cfg, latent=True)
            for ci, v, rb in p_list:
                samples.pos[ci].append(v)
                boxes_raw_gt[ci].append(rb)
            for ci, v in n_list:
                samples.neg[ci].append(v)
        for ci in range(len(comps)):  # a component without hard negatives yet gets random ones
            if not samples.neg[ci]:
                for f in _spread(frames, cfg.random_negative_frames):
                    samples.neg[ci] += [v for cj, v in _random_negatives(model, f, cfg, rng) if cj == ci]
        samples.fit(f"latent {r + 1}")
        samples.prune()
    return boxes_raw_gt


def _correct_boxes(model: DPMModel, boxes_raw_gt: list[list[np.ndarray]]) -> None:
    """Box correction per component: the median offset of the ground truth from the raw root box."""
    for ci, comp in enumerate(model.components):
        if boxes_raw_gt[ci]:
            rb = np.stack(boxes_raw_gt[ci])
            raw, gt = rb[:, :4], rb[:, 4:]
            wh = np.stack([raw[:, 2] - raw[:, 0], raw[:, 3] - raw[:, 1]] * 2, axis=1)
            comp.bbox_offsets = np.median((gt - raw) / wh, axis=0)


def train_model(frames: list[Frame], cfg: DPMTrainConfig, progress: bool = True) -> tuple[DPMModel, dict[str, Any]]:
    """Train a DPM on ``frames`` (read from disk pass by pass); returns the model and statistics.

    Returns:
        ``(model, stats)``; ``stats`` has ``frames`` (images trained on), ``warped_positives``
        (per component) and ``rounds`` (per SVM fit: ``stage``, ``positives``, ``negatives``).
    """
    rng = np.random.default_rng(cfg.seed)
    comps, lo_hi = _init_components(frames, cfg)
    model = DPMModel(comps, sbin=cfg.sbin, interval=cfg.interval, max_scale=cfg.max_scale,
                     min_scale=cfg.min_scale, deform_radius=cfg.deform_radius,
                     threshold=cfg.detect_threshold, meta={"cls": cfg.cls})
    all_frames = frames + ([f.mirrored() for f in frames] if cfg.mirror else [])
    samples = _root_stage(model, frames, all_frames, lo_hi, cfg, rng, progress)
    warped = [len(p) for p in samples.pos]
    boxes_raw_gt = _latent_stage(model, samples, frames, all_frames, cfg, rng, progress)
    _correct_boxes(model, boxes_raw_gt)
    return model, {"frames": len(frames), "warped_positives": warped, "rounds": samples.rounds}


def evaluate_detector(model: DPMModel, frames: list[Frame], results_dir: Path | None = None,
                      progress: bool = True, band: GroundBand | None = None) -> dict[str, Any]:
    """Detect on ``frames`` (in ``band`` when given) and score KITTI AP (official rules, Easy /
    Moderate / Hard, R40 and R11, and the exact interpolated R40) for the model's class.

    Returns:
        ``frames``, ``detect_seconds_per_frame``, ``ap_<easy|moderate|hard>`` (official R40),
        ``ap_<…>_r11``, ``ap_<…>_exact``, ``n_gt_<…>``, ``n_gt`` (Moderate) and ``n_det``.
    """
    cls = model.meta.get("cls", "Car")
    dets, gts = {}, {}
    t0 = time.time()
    for f in progress_bar(frames, desc="detect", unit="frame", leave=False, disable=not progress):
        d = detect(model, f.rgb, horizon_row=f.horizon_row, band=band)
        dets[f.frame_id] = to_objects(d, cls)
        gts[f.frame_id] = f.objects
        if results_dir is not None:
            write_results(results_dir / f"{f.frame_id}.txt", d, cls)
    secs = time.time() - t0
    out: dict[str, Any] = {"frames": len(frames), "detect_seconds_per_frame": secs / max(len(frames), 1)}
    for diff in DIFFICULTIES:  # official R40 and R11, and the exact interpolated R40 (see ap.py)
        res = average_precision(gts, dets, cls, diff)
        out.update({f"ap_{diff.name}": res["ap"], f"ap_{diff.name}_r11": res["ap_r11"],
                    f"ap_{diff.name}_exact": res["ap_r40_exact"], f"n_gt_{diff.name}": res["n_gt"]})
    out.update(n_gt=out["n_gt_moderate"], n_det=res["n_det"])
    return out


def _splits(folder: KittiFolder) -> dict[str, list[str]]:
    sets = folder.image_sets()
    if "train" in sets:
        return sets
    ids = folder.frame_ids()
    n_val = max(1, len(ids) // 5) if len(ids) > 1 else 0
    return {"train": ids[: len(ids) - n_val], "val": ids[len(ids) - n_val:]}


def train_dpm(config_path: str | Path, data_root: str | Path, work_dir: str | Path) -> dict[str, Any]:
    """``train configs/dpm_car.yaml --data R --work-dir W``: train on R's train split, save
    ``W/model.npz``, detect on the val split (``W/val_results/``), write ``W/report.json``."""
    t0 = time.time()
    cfg = load_config(config_path, DPMTrainConfig)
    if cfg.kind != "dpm":
        raise BadInput(config_path, f"kind must be 'dpm' for the DPM trainer, got {cfg.kind!r}")
    folder = KittiFolder.find(data_root)
    split_dir = folder.split_dir
    work = Path(work_dir)
    work.mkdir(parents=True, exist_ok=True)
    sets = _splits(folder)
    train_ids = sets.get("train", [])
    val_ids = sets.get("val", [])
    if cfg.max_train_frames:
        train_ids = train_ids[: cfg.max_train_frames]
    if cfg.max_val_frames:
        val_ids = val_ids[: cfg.max_val_frames]
    train_frames, skipped = _load_frames(folder, train_ids, "train", cfg, cfg.use_image_3)
    if not train_frames:
        raise BadInput(split_dir, "no readable train frames")
    n_train = len(train_ids) - len(skipped)  # frames; train_frames holds their images
    model, stats = train_model(train_frames, cfg)
    model.meta.update({"config": asdict(cfg), "data": str(split_dir)})
    model.save(work / "model.npz")
    val_frames, skipped_val = _load_frames(folder, val_ids, "val", cfg, False)
    val = evaluate_detector(model, val_frames, work / "val_results", band=cfg.band()) if val_frames else None
    report = {"command": "train", "inputs": {"config": str(config_path), "data": str(split_dir)},
              "outputs": [str(work / "model.npz")] + ([str(work / "val_results")] if val_frames else []),
              "did": f"DPM of {cfg.n_components} components trained on {n_train} frames "
                     f"({len(train_frames)} images), detected on {len(val_frames)} val frames",
              "kind": "dpm", "config": str(config_path), "data": str(split_dir),
              "work_dir": str(work), "model": str(work / "model.npz"), "train_frames": n_train,
              "train_images": len(train_frames),
              "val_frames": len(val_frames), "val": val, "training": stats,
              "skipped": skipped + skipped_val, "settings": asdict(cfg),
              "seconds": round(time.time() - t0, 3)}
    write_report(work, report)
    log.info("DPM trained on %d frames (%d images); val AP (Moderate, IoU 0.7, official R40) = %s",
             n_train, len(train_frames),
             None if val is None or val["ap_moderate"] is None else round(val["ap_moderate"], 4))
    return report
