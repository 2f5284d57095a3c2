"""AP of one DPM model with this tree's detector beside an older revision's, on the same frames.

    OMP_NUM_THREADS=2 .venv/bin/python benchmarks/detector_ap.py --model M --root R \
        [--frame-list R/ImageSets/val.txt] [--max-frames 200] [--old-rev d7b4904~1]

Each tree detects in a fresh Python process (``git archive`` of ``--old-rev`` into a temporary
folder, first on ``PYTHONPATH``), with and without the ground band; the benchmark then prints,
per tree, AP (Car, Moderate: official R40 and the exact interpolated R40), the detections'
count and seconds, and how many frames have identical boxes in both trees. The issue-15 aim:
detections identical, or AP within 0.005.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

def detect_frames(split: Path, model_path: Path, ids: list[str], out: Path) -> None:
    """Detect on ``ids`` with and without the ground band (the package first on ``sys.path``: this
    tree's or an old one's) and write AP, box counts, seconds and the boxes to ``out`` (JSON)."""
    from kitti_affordance.kitti.calib import Calibration
    from kitti_affordance.kitti.images import read_image
    from kitti_affordance.kitti.labels import read_labels
    from kitti_affordance.ranging.baselines.ap import MODERATE, average_precision
    from kitti_affordance.ranging.baselines.dpm.detect import GroundBand, detect, to_objects
    from kitti_affordance.ranging.baselines.dpm.model import DPMModel

    model = DPMModel.load(model_path)
    gts, res, boxes = {}, {"band": {}, "whole": {}}, {"band": {}, "whole": {}}
    t0 = time.perf_counter()
    for fid in ids:
        rgb = read_image(split / "image_2" / f"{fid}.png")
        cy = float(Calibration.from_file(split / "calib" / f"{fid}.txt").P2[1, 2])
        gts[fid] = read_labels(split / "label_2" / f"{fid}.txt")
        for name, kw in (("band", {"horizon_row": cy, "band": GroundBand()}), ("whole", {})):
            d = detect(model, rgb, **kw)
            res[name][fid] = to_objects(d)
            boxes[name][fid] = d.boxes.tolist()
    report: dict = {"seconds": time.perf_counter() - t0, "boxes": boxes}
    for name in res:
        r = average_precision(gts, res[name], "Car", MODERATE)
        report[name] = {"ap": r["ap"], "exact": r["ap_r40_exact"], "n_det": sum(len(v) for v in res[name].values())}
    out.write_text(json.dumps(report))


def run_tree(tree: Path | None, split: Path, model: Path, ids: list[str], out: Path) -> dict:
    """:func:`detect_frames` in a fresh process, with ``tree``'s package (None: this one)."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(tree) + os.pathsep + env.get("PYTHONPATH", "")
    subprocess.run([sys.executable, __file__, "--child", str(split), str(model), str(out), ",".join(ids)],
                   env=env, check=True, cwd=tree or REPO)
    return json.loads(out.read_text())


def main() -> None:
    if sys.argv[1:2] == ["--child"]:  # run_tree's fresh process
        split, model, out, ids = sys.argv[2:6]
        detect_frames(Path(split), Path(model), ids.split(","), Path(out))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, required=True)
    ap.add_argument("--root", type=Path, required=True, help="KITTI root or split folder with labels")
    ap.add_argument("--frame-list", type=Path)
    ap.add_argument("--max-frames", type=int, default=200)
    ap.add_argument("--old-rev", default="d7b4904~1")
    args = ap.parse_args()
    args.model, args.root = args.model.resolve(), args.root.resolve()  # the children run in other folders
    split = args.root / "training" if (args.root / "training").is_dir() else args.root
    ids = args.frame_list.read_text().split() if args.frame_list else sorted(p.stem for p in (split / "label_2").glob("*.txt"))
    ids = ids[: args.max_frames or None]
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; {len(ids)} frames of {split}; model {args.model}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        old_tree = tmp / "old"
        old_tree.mkdir()
        tar = subprocess.run(["git", "-C", str(REPO), "archive", args.old_rev, "kitti_affordance"],
                             check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(old_tree)], input=tar, check=True)
        runs = {f"old ({args.old_rev})": run_tree(old_tree, split, args.model, ids, tmp / "old.json"),
                "new": run_tree(None, split, args.model, ids, tmp / "new.json")}
    for name, r in runs.items():
        print(f"{name:>16}: " + "; ".join(f"{k} AP R40 {r[k]['ap']:.4f} exact {r[k]['exact']:.4f} ({r[k]['n_det']} boxes)"
                                           for k in ("band", "whole")) + f"; {r['seconds']:.1f} s")
    old, new = runs.values()
    for k in ("band", "whole"):
        same = sum(np.array(old["boxes"][k][f]).shape == np.array(new["boxes"][k][f]).shape
                   and np.allclose(old["boxes"][k][f], new["boxes"][k][f], atol=1e-6) for f in ids)
        print(f"{k}: frames with identical boxes {same} of {len(ids)}; AP R40 change {new[k]['ap'] - old[k]['ap']:+.4f}")


if __name__ == "__main__":
    main()
