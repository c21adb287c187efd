"""F from one depth view: its top-10 picks, confirmed by physics, against F's on the mesh.

Trains two models on one dataset with views (``generate --views K --depth-noise default``), with
the same objects held out (``--split object --hold-out ...``): ``observed`` (rows are (grasp,
view, action), features from the view alone, graspsim.learn.observed) and ``geometric`` (the
mesh's). Then, for each held-out object and each real mesh not in the dataset (imported with
``graspsim objects add``), and for each action:

- observed: one view (``graspsim observe``: the head camera with the default depth noise, the
  head camera without noise, a shell camera with noise), 200 candidates sampled on it, the vote's
  top 10, each labelled by physics with the true object (``label --observation --verify``);
- geometric: 200 antipodal candidates on the mesh, the vote's top 10, physics (``label --verify``).

It also times ``rank_observed_grasps`` without physics (200 candidates, features, the vote) on
each view. The section "From one depth view" of docs/study.md is rewritten
(``docs_sections.write_section``).

    python experiments/observed_study.py --data out/observed/train.h5 --workers 2
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime
from multiprocessing import get_context
from pathlib import Path

from docs_sections import write_section

ROOT = Path(__file__).resolve().parents[1]
HEADING = "## From one depth view: the observed features"
ACTIONS = ("lift", "clean", "serve", "pour", "push", "pull")
HOLD_OUT = "can_slim,cup_small,mug_tall,glass_highball,bottle_wine,pot_small"
REAL = "real_robosuite_can,real_metaworld_mug"
# (label, camera, depth noise) of the observed conditions; the first is the targets' input.
CONDITIONS = (
    ("head camera, default noise", "head", "default"),
    ("head camera, no noise", "head", "none"),
    ("shell camera, default noise", "shell", "default"),
)
GEOMETRIC = "mesh (geometric F)"


def generate_command(args: argparse.Namespace) -> list[str]:
    return [
        "graspsim", "generate", "--objects", "all", "--grasps-per-object", str(args.grasps),
        "--sampler", "mixed", "--uniform-share", "0.25", "--actions", "all", "--seed", "0",
        "--views", "4", "--depth-noise", "default", "--workers", str(args.workers),
        "-o", shown_path(args.data),
    ]  # fmt: skip


def shown_path(path: Path) -> str:
    """``path`` relative to the repository where it lies inside it (the doc's commands)."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def evaluate_object(job: dict) -> dict:
    """Every condition's picks of one object, for every action (run in a worker)."""
    from graspsim.assets.objects import get_object
    from graspsim.learn.apply import rank_grasps, rank_observed_grasps
    from graspsim.views.observation import Observation
    from graspsim.views.observe import observe

    record = get_object(job["object"])
    out: dict = {"object": record.name, "family": record.family, "conditions": {}, "timing": {}}
    for label, camera, noise in CONDITIONS:
        arrays = observe(record, camera=camera, seed=0, depth_noise=noise)
        observation = Observation.from_arrays(arrays, f"{camera} view of {record.name}")
        start = time.perf_counter()
        try:
            rank_observed_grasps(job["observed"], observation, "pour", n=200, top=10)
            out["timing"][label] = time.perf_counter() - start
        except Exception as exc:  # noqa: BLE001  (a view with no candidate is a finding)
            out["timing"][label] = None
            out["conditions"][label] = {"error": str(exc)}
            continue
        per_action = {}
        for action in ACTIONS:
            result = rank_observed_grasps(
                job["observed"], observation, action, n=200, top=10, verify_record=record
            )
            per_action[action] = _summary(result)
        out["conditions"][label] = per_action
    per_action = {}
    for action in ACTIONS:
        result = rank_grasps(job["geometric"], record, action, n=200, top=10, verify=True)
        per_action[action] = _summary(result)
    out["conditions"][GEOMETRIC] = per_action
    return out


def _summary(result: dict) -> dict:
    verified = result["verified"] or {"checked": 0, "confirmed": 0}
    reasons = Counter(g["physics"]["reason"] for g in result["grasps"] if not g["physics"]["valid"])
    return {
        "sampled": result["sampled"],
        "feasible": result["feasible"],
        "checked": verified["checked"],
        "confirmed": verified["confirmed"],
        "rejected": dict(reasons),
    }


def _share(cells: list[dict]) -> tuple[int, int]:
    return sum(c.get("confirmed", 0) for c in cells), sum(c.get("checked", 0) for c in cells)


def _pct(confirmed: int, checked: int) -> str:
    return "–" if checked == 0 else f"{100 * confirmed / checked:.0f} % ({confirmed}/{checked})"


def confirmation_table(results: list[dict], objects: list[str]) -> list[str]:
    """Rows: conditions; columns: actions; cells: confirmed share of the objects' top-10 picks."""
    lines = ["| input | " + " | ".join(ACTIONS) + " |", "|---|" + "---:|" * len(ACTIONS)]
    for label in [c[0] for c in CONDITIONS] + [GEOMETRIC]:
        cells = []
        for action in ACTIONS:
            picked = [
                r["conditions"].get(label, {}).get(action, {})
                for r in results
                if r["object"] in objects
            ]
            cells.append(_pct(*_share(picked)))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def detail_table(results: list[dict]) -> list[str]:
    """Per object: confirmed/checked (feasible) per action, the noisy head view and the mesh."""
    first = CONDITIONS[0][0]
    lines = [
        "| object | input | " + " | ".join(ACTIONS) + " |",
        "|---|---|" + "---:|" * len(ACTIONS),
    ]
    for r in results:
        for label in (first, GEOMETRIC):
            condition = r["conditions"].get(label, {})
            if "error" in condition:
                lines.append(
                    f"| {r['object']} | {label} | " + " | ".join(["no candidate"] * 6) + " |"
                )
                continue
            cells = [
                f"{c['confirmed']}/{c['checked']} ({c['feasible']} of {c['sampled']})"
                for c in (condition[a] for a in ACTIONS)
            ]
            lines.append(f"| {r['object']} | {label} | " + " | ".join(cells) + " |")
    return lines


TARGETS = (("lift", 0.8), ("clean", 0.8), ("push", 0.8), ("pull", 0.8), ("pour", 0.6))


def targets_table(results: list[dict], held: list[str], median_s: float) -> list[str]:
    """The issue's targets against the noisy head view's picks on the held-out objects."""
    first = CONDITIONS[0][0]
    lines = ["| target | measured | verdict |", "|---|---:|---|"]
    for action, share in TARGETS:
        cells = [
            r["conditions"].get(first, {}).get(action, {}) for r in results if r["object"] in held
        ]
        confirmed, checked = _share(cells)
        verdict = "met" if checked and confirmed / checked >= share else "missed"
        lines.append(
            f"| `{action}`: >= {share:.0%} of the top-10 picks confirmed (held-out objects, one "
            f"noisy head view) | {_pct(confirmed, checked)} | {verdict} |"
        )
    verdict = "met" if median_s < 1.0 else "missed"
    lines.append(
        f"| `label --observation` < 1 s for 200 candidates (median of the views) | "
        f"{median_s:.2f} s | {verdict} |"
    )
    return lines


def without_candidates(results: list[dict]) -> list[str]:
    """``object (input)`` for every view on which no candidate was found."""
    return [
        f"{r['object']} ({label})"
        for r in results
        for label, condition in r["conditions"].items()
        if "error" in condition
    ]


def evaluate(ds, held: list[str], real: list[str], workers: int) -> dict:
    """Train both models with ``held`` out, and run every object's conditions on a pool."""
    from graspsim.learn.table import LabelledTable
    from graspsim.learn.train import train

    began = time.time()
    print("computing the observed rows of every view", file=sys.stderr)
    observed_table = LabelledTable.from_dataset_views(ds)
    geometric_table = LabelledTable.from_dataset(ds)
    print("training (observed, geometric), object split", file=sys.stderr)
    observed, observed_report = train(observed_table, "observed", "object", 0, test_groups=held)
    geometric, geometric_report = train(geometric_table, "geometric", "object", 0, test_groups=held)
    jobs = [{"object": name, "observed": observed, "geometric": geometric} for name in held + real]
    results = []
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        for result in pool.map(evaluate_object, jobs):
            print(f"done {result['object']}", file=sys.stderr)
            results.append(result)
    rows = observed_table.rows
    return {
        "results": results,
        "reports": {"observed": observed_report, "geometric": geometric_report},
        "rows": {"rows": len(rows), "grasps": int(rows["grasp"].nunique())},
        "minutes": (time.time() - began) / 60,
    }


def rejections(results: list[dict], label: str) -> str:
    counts: Counter = Counter()
    for r in results:
        for action, cell in r["conditions"].get(label, {}).items():
            if isinstance(cell, dict):
                for reason, n in cell.get("rejected", {}).items():
                    counts[f"{action} {reason}"] += n
    return ", ".join(f"{k}: {v}" for k, v in counts.most_common()) or "none"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=ROOT / "out" / "observed" / "train.h5")
    parser.add_argument("--grasps", type=int, default=60, help="grasps per object if generated")
    parser.add_argument("--hold-out", default=HOLD_OUT)
    parser.add_argument("--real", default=REAL, help="imported real meshes, not in the data")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--doc", type=Path, default=ROOT / "docs" / "study.md")
    parser.add_argument("--json", type=Path, default=None, help="also write the raw results")
    parser.add_argument(
        "--from-json", type=Path, default=None,
        help="rewrite the section from an earlier run's --json (no training, no physics)",
    )  # fmt: skip
    args = parser.parse_args()
    command = generate_command(args)
    if not args.data.exists():
        args.data.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(command, check=True)

    from graspsim import dataset
    from graspsim.bench import cpu_model

    ds = dataset.open(args.data)
    held = [name.strip() for name in args.hold_out.split(",") if name.strip()]
    real = [name.strip() for name in args.real.split(",") if name.strip()]
    if args.from_json is not None:
        raw = json.loads(args.from_json.read_text())
    else:
        raw = evaluate(ds, held, real, args.workers)
        if args.json:
            args.json.write_text(json.dumps(raw, indent=1))
    results, reports = raw["results"], raw["reports"]
    timings = sorted(t for r in results for t in r["timing"].values() if t is not None)
    median = timings[len(timings) // 2] if timings else float("nan")
    lines = [
        HEADING,
        "",
        "The paper's application phase samples grasps on a known model. Here F sees only one depth "
        "view of an object it never saw: candidates are sampled on the view's points "
        "(`graspsim.sampling.observed`), described by what the view shows around the hand "
        "(`graspsim.learn.observed`: the grasp's height over the table, its approach angle, the "
        "visible extents, a GPD-style occupancy grid and the normals between the pads) and ranked "
        "by the vote; physics then labels the top 10 with the true object "
        "(`graspsim label MODEL --observation view.npz --action A --verify --object NAME`).",
        "",
        f"Written {datetime.now(UTC):%Y-%m-%d %H:%M} UTC by `python experiments/"
        f"observed_study.py --data {shown_path(args.data)} --workers {args.workers}`; training "
        f"and physics took {raw['minutes']:.1f} min on {os.cpu_count()} cores ({cpu_model()}).",
        "",
        "The dataset (seed 0; sha256 `" + ds.sha256 + "`):",
        "",
        "```bash",
        " ".join(command),
        "```",
        "",
        f"Observed rows: {raw['rows']['rows']} ((grasp, view, action) of {raw['rows']['grasps']} "
        f"grasps whose view shows something between the pads, of {len(ds)}). Held out (object "
        f"split, `--hold-out`): {', '.join(held)}; real meshes never in the data: "
        f"{', '.join(real)} (`graspsim objects add tests/data/meshes/robosuite_can.stl --name "
        "real_robosuite_can --family can`, and `metaworld_mug.stl` as `real_metaworld_mug`, a "
        "mug).",
        "",
        "The vote on the held-out objects' rows (balanced accuracy, %):",
        "",
        "| features | " + " | ".join(ACTIONS) + " | all |",
        "|---|" + "---:|" * (len(ACTIONS) + 1),
    ]
    for name, key in (("observed (a view)", "observed"), ("geometric (the mesh)", "geometric")):
        vote = reports[key]["vote"]
        per = vote.get("per_action", {})
        cells = [f"{100 * per[a]['balanced_accuracy']:.1f}" if a in per else "–" for a in ACTIONS]
        lines.append(
            f"| {name} | " + " | ".join(cells) + f" | {100 * vote['balanced_accuracy']:.1f} |"
        )
    lines += [
        "",
        "### Top-10 picks physics confirms: held-out objects",
        "",
        *confirmation_table(results, held),
        "",
        "### Top-10 picks physics confirms: real meshes",
        "",
        *confirmation_table(results, real),
        "",
        "### Per object: confirmed / checked (feasible of sampled)",
        "",
        "The noisy head view's picks, and the mesh's.",
        "",
        *detail_table(results),
        "",
        f"Why physics rejected a pick of the noisy head view (action reason: count): "
        f"{rejections(results, CONDITIONS[0][0])}. "
        f"Of the mesh's: {rejections(results, GEOMETRIC)}.",
        "",
        f"`rank_observed_grasps` (200 candidates sampled on the view, their features, the vote; no "
        f"physics) took a median {median:.2f} s over the {len(timings)} views (from "
        f"{timings[0]:.2f} to {timings[-1]:.2f} s), in workers sharing the 2 cores.",
        "",
        "### Targets",
        "",
        *targets_table(results, held, median),
        "",
        "Views that gave no candidate at all: "
        + (", ".join(without_candidates(results)) or "none")
        + ". A pot's or a bowl's grasps pinch its 3 to 5 mm wall or a handle; one view shows a "
        "wall's outer face or its inner one, rarely both, and where it shows both (at the "
        "silhouette) the 3 mm cloud and the normals of 16 nearest points blur the two faces into "
        "one surface: no two visible contacts face each other within the friction cone, and such "
        "a view is refused (`error: no candidate grasp was found on the view`) rather than given "
        "grasps it does not support.",
    ]
    write_section(args.doc, HEADING, "\n".join(lines) + "\n")
    print(f"wrote {args.doc}", file=sys.stderr)


if __name__ == "__main__":
    main()
