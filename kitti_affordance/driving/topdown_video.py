"""The drive video: the ego image beside the paper's Figure-10 top-down view.

Top-down view (pixels, ``SCALE`` px/m): the host fixed at the bottom centre, the road ahead
drawn straight (curvature is not shown), lanes from the road's lane count and width; true cars
as solid boxes (Frenet placement relative to the host), the cars that the indicators estimate
(``dist_*`` of the active system, placed on the lanes' centres) as empty boxes.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from kitti_affordance.core.indicators import DIST_CAP, INDEX, active_mask
from kitti_affordance.driving.video import Mp4Writer

SCALE = 3.0  # px per m
VIEW_H, VIEW_W = 210, 120  # px: 70 m ahead of the host's bumper, 40 m wide


def topdown(world, estimates: np.ndarray | None) -> np.ndarray:
    """RGB uint8 VIEW_H×VIEW_W top-down view of ``world`` (host at the bottom centre)."""
    img = np.full((VIEW_H, VIEW_W, 3), (40, 110, 40), np.uint8)
    st, road, tr = world.host.state, world.road, world.traffic
    W = road.lane_width
    cx, base = VIEW_W / 2, VIEW_H - 12

    def px(ds: np.ndarray, dd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return cx - dd * SCALE, base - ds * SCALE

    x0, _ = px(np.array(0.0), np.array(-st.d))
    x1, _ = px(np.array(0.0), np.array(road.width - st.d))
    cv2.rectangle(img, (int(x1), 0), (int(x0), VIEW_H), (90, 90, 95), -1)
    for k in range(road.n_lanes + 1):
        xk, _ = px(np.array(0.0), np.array(k * W - st.d))
        cv2.line(img, (int(xk), 0), (int(xk), VIEW_H), (235, 235, 235), 1)
    hl, hw = world.host.params.length, world.host.params.width
    for s, d, ln, wd, fill, col in (
            [(0.0, 0.0, hl, hw, True, (230, 60, 40))]
            + [(float(a - st.s), float(b - st.d), float(c), float(e), True, (40, 120, 230))
               for a, b, c, e in zip(tr.s, tr.d, tr.length, tr.width)]):
        xa, ya = px(np.array(s + ln / 2), np.array(d + wd / 2))
        xb, yb = px(np.array(s - ln / 2), np.array(d - wd / 2))
        cv2.rectangle(img, (int(xa), int(ya)), (int(xb), int(yb)), col, -1 if fill else 1)
    if estimates is not None:
        act = active_mask(estimates)
        lane_of_host = np.floor(st.d / W)
        for name, dl in (("dist_LL", 1), ("dist_MM", 0), ("dist_RR", -1)):
            g = float(estimates[INDEX[name]])
            if act[INDEX[name]] and g < DIST_CAP - 0.5:
                d_rel = (lane_of_host + dl + 0.5) * W - st.d
                s_rel = g + hl / 2 + 2.25
                xa, ya = px(np.array(s_rel + 2.25), np.array(d_rel + 0.9))
                xb, yb = px(np.array(s_rel - 2.25), np.array(d_rel - 0.9))
                cv2.rectangle(img, (int(xa), int(ya)), (int(xb), int(yb)), (255, 230, 0), 1)
    return img


class VideoWriter:
    """Writes ``ego | top-down`` frames to an .mp4 (:class:`~kitti_affordance.driving.video.Mp4Writer`:
    atomic, checked at :meth:`close`); a run that stops before (Ctrl-C, an error) leaves no video."""

    def __init__(self, path: Path, fps: float = 10.0) -> None:
        self.path = Path(path)
        self.fps = fps
        self._mp4 = Mp4Writer(self.path, fps)

    def add(self, ego: np.ndarray | None, world, estimates: np.ndarray | None) -> None:
        """Append one frame (``ego`` RGB image or None, the world, 13 estimated indicators or None)."""
        view = topdown(world, estimates)
        if ego is not None:
            view = cv2.resize(view, (int(VIEW_W * ego.shape[0] / VIEW_H), ego.shape[0]))
            frame = np.concatenate([ego, view], axis=1)
        else:
            frame = view
        self._mp4.write(frame)

    def close(self) -> None:
        """Finish the video and put it under its final name (BadInput when it is incomplete)."""
        self._mp4.close()

    def discard(self) -> None:
        """Drop the video (a stopped run)."""
        self._mp4.discard()
