"""How often the fast fidelity's labels agree with the reference's, on a fixed set of grasps.

    python experiments/fidelity_agreement.py --make-fixture   # (re)write the grasp fixture
    python experiments/fidelity_agreement.py                  # label them both ways, report

The fixture (``tests/data/fidelity_grasps.json``) holds antipodal and uniform grasps of six
objects (a can, a mug, a glass, a bowl, a pan and a jug): at least 500 (grasp, action) labels.
Every grasp is labelled for lift and the five actions at ``reference`` and at ``fast``
fidelity, one after the other in the same process, so the times compare; the agreement, the
disagreements and the timings go to the section "Fast and reference fidelity" of
``docs/benchmarks.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections import Counter
from pathlib import Path

import numpy as np
from docs_sections import write_section

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import LABELS as ACTIONS
from graspsim.sim.label import label_in_world

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "data" / "fidelity_grasps.json"
DOC = ROOT / "docs" / "benchmarks.md"
HEADING = "## Fast and reference fidelity"
OBJECTS = ("coke_can", "mug_classic", "glass_tumbler", "bowl_cereal", "pan_small", "jug_milk")
PER_OBJECT = {"antipodal": 10, "uniform": 4}
SEED = 2026


def make_fixture() -> None:
    grasps: dict[str, dict[str, list]] = {}
    for name in OBJECTS:
        record = get_object(name)
        grasps[name] = {
            sampler: np.round(
                sample_grasps(record, n, seed=SEED, sampler=sampler).poses, 6
            ).tolist()
            for sampler, n in PER_OBJECT.items()
        }
    FIXTURE.write_text(
        json.dumps({"seed": SEED, "command": "python experiments/fidelity_agreement.py "
                    "--make-fixture", "grasps": grasps}, indent=1) + "\n"
    )  # fmt: skip
    print(f"wrote {FIXTURE}")


def load_fixture() -> dict[str, dict[str, np.ndarray]]:
    data = json.loads(FIXTURE.read_text())["grasps"]
    return {
        name: {s: np.asarray(p, dtype=float) for s, p in by.items()} for name, by in data.items()
    }


def label_both(objects: dict[str, dict[str, np.ndarray]]) -> tuple[list[dict], dict[str, float]]:
    """Label every fixture grasp at both fidelities; return per-grasp rows and total seconds."""
    configs = {f: dataclasses.replace(DEFAULT, fidelity=f) for f in ("reference", "fast")}
    seconds = dict.fromkeys(configs, 0.0)
    rows = []
    for name, by_sampler in objects.items():
        record = get_object(name)
        worlds = {f: TrialWorld.build(record, c) for f, c in configs.items()}
        for sampler, poses in by_sampler.items():
            for index, pose in enumerate(poses):
                labels = {}
                for fidelity, world in worlds.items():
                    start = time.process_time()
                    labels[fidelity] = label_in_world(world, pose, ACTIONS).to_dict()
                    seconds[fidelity] += time.process_time() - start
                rows.append({"object": name, "sampler": sampler, "index": index, **labels})
        print(f"{name}: {sum(len(p) for p in by_sampler.values())} grasps", flush=True)
    return rows, seconds


def verdict(result: dict) -> tuple[bool, str]:
    return result["valid"], result["reason"]


def report(rows: list[dict], seconds: dict[str, float], wall_s: float) -> str:
    total = agree = 0
    by_action: Counter = Counter()
    by_action_total: Counter = Counter()
    disagreements = []
    for row in rows:
        for action in ACTIONS:
            ref, fast = row["reference"][action], row["fast"][action]
            same = verdict(ref) == verdict(fast)
            total += 1
            agree += same
            by_action_total[action] += 1
            by_action[action] += same
            if not same:
                disagreements.append((row, action))
    n_grasps = len(rows)
    lines = [
        HEADING,
        "",
        f"`python experiments/fidelity_agreement.py` labelled the {n_grasps} grasps of the "
        f"fixture `tests/data/fidelity_grasps.json` ({', '.join(OBJECTS)}; "
        f"{PER_OBJECT['antipodal']} antipodal and {PER_OBJECT['uniform']} uniform grasps each) "
        f"for lift and the five actions at both fidelities, one after the other in one process "
        f"({wall_s / 60:.0f} min of wall time on the 2-core development machine).",
        "",
        f"- **Agreement: {agree} of {total} labels ({100 * agree / total:.1f} %)**; a label is "
        "(valid, reason).",
        f"- Process time: reference {seconds['reference']:.0f} s, fast {seconds['fast']:.0f} s: "
        f"**{seconds['reference'] / seconds['fast']:.1f}x** "
        f"({seconds['reference'] / n_grasps:.2f} s and {seconds['fast'] / n_grasps:.2f} s "
        "per fully labelled grasp).",
        "",
        "| action | agree | of |",
        "|---|---|---|",
        *(f"| {a} | {by_action[a]} | {by_action_total[a]} |" for a in ACTIONS),
        "",
    ]
    if disagreements:
        lines += [
            "Disagreements (reference -> fast), with what each fidelity measured:",
            "",
            "| object | grasp | action | reference | fast | metrics (reference / fast) |",
            "|---|---|---|---|---|---|",
        ]
        for row, action in disagreements:
            ref, fast = row["reference"][action], row["fast"][action]
            keys = [k for k in _telling(action) if k in ref["metrics"] or k in fast["metrics"]]
            shown = "; ".join(
                f"{k} {ref['metrics'].get(k, '-')} / {fast['metrics'].get(k, '-')}" for k in keys
            )
            lines.append(
                f"| {row['object']} | {row['sampler']} {row['index']} | {action} | "
                f"{ref['reason']} | {fast['reason']} | {shown} |"
            )
        lines.append("")
    return "\n".join(lines)


def _telling(action: str) -> tuple[str, ...]:
    """The metrics that show why a label came out as it did."""
    return {
        "lift": ("slip_m", "rotation_deg", "closed_width_m", "approach_shift_m"),
        "pour": ("particles_poured", "poured_fraction", "drop_tilt_deg", "mirrored"),
        "serve": ("particles_spilled", "tilt_deg", "target_error_m", "drag_m"),
        "clean": ("in_bin", "released"),
        "push": ("tracking_error_m", "tilt_deg", "table_contact_fraction", "object_travel_m"),
        "pull": ("tracking_error_m", "tilt_deg", "table_contact_fraction", "object_travel_m"),
    }[action]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--make-fixture", action="store_true")
    parser.add_argument("--objects", default=None, help="comma list (default: the fixture's)")
    args = parser.parse_args()
    if args.make_fixture:
        make_fixture()
        return
    objects = load_fixture()
    if args.objects:
        objects = {n: objects[n] for n in args.objects.split(",")}
    start = time.perf_counter()
    rows, seconds = label_both(objects)
    text = report(rows, seconds, time.perf_counter() - start)
    print(text)
    if not args.objects:
        write_section(DOC, HEADING, text, title="# Benchmarks")


if __name__ == "__main__":
    main()
