"""``zoo [list | show NAME | verify | add NAME --from W --card C | average | soup --out W A B … | route --out W --on-marking A --in-lane B]``: the trained nets shipped with the package.

``list`` (the default) prints one line per shipped net; ``show`` its card; ``verify`` checks every
file against its card's sha256 (exit 2 on a mismatch). ``add`` (for maintainers) copies a
finished run into the zoo: the checkpoint without its optimiser state (or the DPM model.npz),
and a card = the hand-written provenance of ``--card`` (data and training commands, machine,
measured metrics) + what the run itself says (iterations, the shipped weights' iteration, minutes,
best val) + size and sha256. ``average`` (for maintainers, beyond the paper) writes the output average
of affordance nets of one spec as one checkpoint in a folder that ``add`` ships
(``driving/ensemble.py``); ``soup`` (the same, beyond the paper) their weight average, one net
(``driving/soup.py``); ``route`` (the same) two nets read by system (``driving/routing.py``).
Any command that reads a checkpoint or a detector model takes ``zoo:NAME`` in its place.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from kitti_affordance.cli.common import add_examples, add_output_flags, run_command, setup_logging
from kitti_affordance.core.errors import BadInput

EXAMPLES = """
# the shipped nets, one line each; one card in full; every file checked against its sha256
zoo list
zoo show affordance
zoo verify
# (maintainers) ship a finished run: runs/near holds best.pt and report.json
zoo add near --from runs/near --card provenance/near.yaml
# (maintainers) two affordance nets of one spec read as one (outputs averaged): runs/avg/best.pt
# is then scored (evaluate --affordance), driven (drive --checkpoint) or shipped (zoo add)
zoo average --out runs/avg runs/a/best.pt runs/b/best.pt
# (maintainers) their weight average, one net (for nets fine-tuned from one ancestor): runs/soup/best.pt
zoo soup --out runs/soup runs/a/best.pt runs/b/best.pt
# (maintainers) each indicator system read by its own net, each at its own width: runs/route/best.pt
zoo route --out runs/route --on-marking runs/a/best.pt --in-lane runs/b/best.pt
"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="zoo", description=__doc__)
    sub = p.add_subparsers(dest="action")
    sub.add_parser("list", help="one line per shipped net (the default)")
    show = sub.add_parser("show", help="print one card")
    show.add_argument("name")
    sub.add_parser("verify", help="check every shipped file against its card's sha256")
    add = sub.add_parser("add", help="(maintainers) ship a finished run with its card")
    add.add_argument("name", help="zoo name (near, far, affordance, reflex, dpm)")
    add.add_argument("--from", dest="source", type=Path, required=True,
                     help="the run's work dir (best.pt or model.npz, report.json)")
    add.add_argument("--card", type=Path, required=True, help="YAML: description, data, training, metrics")
    add.add_argument("--zoo-dir", type=Path, default=None, help="zoo folder (default: the package's)")
    add.add_argument("--mirror-tta", action="store_true",
                     help="affordance / reflex: ship it read with mirror TTA by default (its spec's mirror_tta; "
                          "readers may still turn it off)")
    for action, what in (("average", "the output average of affordance nets as one checkpoint"),
                         ("soup", "the weight average of affordance nets as one net")):
        combined = sub.add_parser(action, help=f"(maintainers) {what}")
        combined.add_argument("members", nargs="+", help="checkpoints of one spec (paths or zoo:NAME), at least two")
        combined.add_argument("--out", type=Path, required=True, help="folder W for best.pt and report.json")
    route = sub.add_parser("route", help="(maintainers) two affordance nets read by system as one checkpoint")
    route.add_argument("--on-marking", required=True, help="the net that reads angle and the on-marking system")
    route.add_argument("--in-lane", required=True, help="the net that reads the in-lane system")
    route.add_argument("--out", type=Path, required=True, help="folder W for best.pt and report.json")
    add_output_flags(p, progress=False)
    add_examples(p, EXAMPLES)
    return p


def _headline(card: dict[str, Any]) -> str:
    m = card.get("metrics") or {}
    values = m.get("values") or {}
    shown = ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in list(values.items())[:3])
    return f"{shown} ({m.get('split', '?')} split)" if shown else "no metrics"


def list_zoo() -> list[str]:
    """One line per shipped net: name, kind, size, headline metrics."""
    from kitti_affordance.core.zoo import read_card, zoo_names

    lines = []
    for name in zoo_names():
        card = read_card(name)
        size = card.get("size_bytes", 0) / 1e6
        lines.append(f"zoo:{name:<14} {card['kind']:<12}{size:6.2f} MB  {_headline(card)}")
    return lines


def verify_zoo() -> list[str]:
    """``name: ok`` per shipped net; raises BadInput (after checking all) when one differs."""
    from kitti_affordance.core.zoo import zoo_file, zoo_names

    lines, bad = [], []
    for name in zoo_names():
        try:
            zoo_file(name)
            lines.append(f"zoo:{name}: ok")
        except BadInput as err:
            bad.append(str(err))
    if bad:
        raise BadInput(None, "; ".join(bad))
    return lines


def _run_facts(source: Path) -> tuple[Path, dict[str, Any]]:
    """The file to ship from a finished run's folder and what its report.json says."""
    if not source.is_dir():
        raise BadInput(source, "not a run folder (expected best.pt or model.npz and report.json)")
    report_path = source / "report.json"
    report = json.loads(report_path.read_text()) if report_path.is_file() else {}
    for name in ("best.pt", "model.npz"):
        if (source / name).is_file():
            return source / name, report
    raise BadInput(source, "holds neither best.pt nor model.npz")


def _training_facts(given: dict[str, Any], run: dict[str, Any], minutes: float | None,
                    stopped: str | None) -> dict[str, Any]:
    """The card's ``training``: the hand-written keys, then what the run says; a fact the run does not
    have (an output average has no iterations or minutes of its own) keeps the hand-written value."""
    facts = {"iterations": run["iterations"], "best_iteration": run["best_iteration"], "minutes": minutes,
             "stopped": stopped, "best_val": run["best_val"]}
    return {**given, **{k: v if v is not None else given.get(k) for k, v in facts.items()}}


def add_to_zoo(name: str, source: Path, card_path: Path, zoo_dir: Path | None = None,
               mirror_tta: bool = False) -> dict[str, Any]:
    """Ship the run in ``source`` as ``zoo:<name>``: writes ``<zoo>/<name>.pt|.npz`` and the card
    ``<zoo>/<name>.yaml``; returns the card. ``mirror_tta``: the net's spec (and card) say it is read
    with mirror TTA unless a reader says otherwise. Its ``training.iterations`` is how far the run went
    (report.json's ``iterations_to``), ``best_iteration`` the iteration of the shipped best.pt (of an
    output average, ``zoo average``: each member's, and ``best_val`` each member's; no minutes)."""
    import yaml

    from kitti_affordance.core.config import read_yaml_mapping
    from kitti_affordance.core.fileio import write_bytes, write_text
    from kitti_affordance.core.zoo import sha256_file
    from kitti_affordance.core.zoo import zoo_dir as package_zoo

    zoo = Path(zoo_dir) if zoo_dir is not None else package_zoo()
    given = read_yaml_mapping(card_path)  # a missing or broken card: one line naming it, nothing written
    src, report = _run_facts(Path(source))
    zoo.mkdir(parents=True, exist_ok=True)
    if src.suffix == ".pt":
        from kitti_affordance.training.checkpoints import export_weights

        dst = zoo / f"{name}.pt"
        kept = export_weights(src, dst, {"mirror_tta": True} if mirror_tta else None)
        run = {"kind": kept["kind"], "iterations": report.get("iterations_to", kept.get("iteration")),
               "best_iteration": kept.get("iteration"), "best_val": kept.get("best_val")}
        if "members" in report:  # zoo average: no run (nor minutes) of its own; each member's iteration and val
            run.update(best_iteration=[m["iteration"] for m in report["members"]],
                       best_val=[m["best_val"] for m in report["members"]], minutes=None)
    elif mirror_tta:
        raise BadInput(src, "--mirror-tta applies to affordance / reflex checkpoints only")
    else:
        from kitti_affordance.ranging.baselines.dpm.model import DPMModel

        DPMModel.load(src)  # refuse a file the loader would refuse
        dst = zoo / f"{name}.npz"
        write_bytes(dst, src.read_bytes())
        st = report.get("settings") or {}
        rounds = (f"{st.get('root_mining_rounds')} root-mining + {st.get('latent_rounds')} latent rounds on "
                  f"{report.get('train_frames')} train frames") if st else None
        run = {"kind": "dpm", "iterations": rounds, "best_iteration": None, "best_val": None}
    minutes = run.get("minutes", round(float(report["seconds"]) / 60.0, 1) if "seconds" in report else None)
    card = {"name": name, "file": dst.name, "kind": run["kind"], "description": given.get("description", ""),
            "data": given.get("data", {}),
            "training": _training_facts(given.get("training", {}), run, minutes, report.get("stopped")),
            "metrics": given.get("metrics", {}), "code": given.get("code", ""),
            **({"mirror_tta": True} if mirror_tta else {}),
            "size_bytes": dst.stat().st_size, "sha256": sha256_file(dst)}
    write_text(zoo / f"{name}.yaml", yaml.safe_dump(card, sort_keys=False, allow_unicode=True, width=100))
    return card


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``zoo`` command."""
    args = build_parser().parse_args(argv)
    setup_logging(args.verbose)

    def body() -> int:
        from kitti_affordance.core.zoo import read_card

        action = args.action or "list"
        if action == "list":
            print("\n".join(list_zoo()))
        elif action == "show":
            print(json.dumps(read_card(args.name), indent=1))
        elif action == "verify":
            print("\n".join(verify_zoo()))
        elif action == "average":
            from kitti_affordance.driving.ensemble import average_checkpoints

            rep = average_checkpoints(args.members, args.out)
            print(f"{args.out / 'best.pt'}: the output average of {len(rep['members'])} {rep['kind']} nets")
        elif action == "soup":
            from kitti_affordance.driving.soup import soup_checkpoints

            rep = soup_checkpoints(args.members, args.out)
            print(f"{args.out / 'best.pt'}: the weight average of {len(rep['members'])} {rep['kind']} nets, one net")
        elif action == "route":
            from kitti_affordance.driving.routing import route_checkpoints

            route_checkpoints(args.on_marking, args.in_lane, args.out)
            print(f"{args.out / 'best.pt'}: {args.on_marking} reads angle and the on-marking system, "
                  f"{args.in_lane} the in-lane system")
        else:
            card = add_to_zoo(args.name, args.source, args.card, args.zoo_dir, mirror_tta=args.mirror_tta)
            print(f"zoo:{card['name']}: {card['file']} ({card['size_bytes'] / 1e6:.2f} MB, sha256 {card['sha256'][:12]}…)")
        return 0

    return run_command("zoo", body)


if __name__ == "__main__":
    raise SystemExit(main())
