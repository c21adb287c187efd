"""Does the pour need to tip the object right over (180 degrees), or would a person's tilt do?

    python experiments/pour_tilt.py

A person empties a mug at about 120 to 135 degrees. This labels ``pour`` for the antipodal
grasps of the fidelity fixture's containers at tilts of 120, 135, 150 and 180 degrees (the
default tilt profile scaled to end there; each grasp lifted once, every tilt rolled out from
the same lifted snapshot) and writes to the
section "Pour: 180 degrees or shallower" of ``docs/labels.md`` how the labels change.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections import Counter
from pathlib import Path

import numpy as np
from docs_sections import write_section

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import ACTIONS
from graspsim.sim.trial import run_lift

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "data" / "fidelity_grasps.json"
DOC = ROOT / "docs" / "labels.md"
HEADING = "## Pour: 180 degrees or shallower"
TILTS = (120.0, 135.0, 150.0, 180.0)


def _to(tilt: float) -> tuple[tuple[float, float], ...]:
    """The default tilt profile, its tilts scaled to end at ``tilt`` (its times kept)."""
    end = DEFAULT.actions.pour_tilt_deg
    return tuple((t, angle * tilt / end) for t, angle in DEFAULT.actions.pour_profile)


def main() -> None:
    grasps = json.loads(FIXTURE.read_text())["grasps"]
    labels: dict[float, list[str]] = {tilt: [] for tilt in TILTS}
    poured: dict[float, list[float]] = {tilt: [] for tilt in TILTS}
    cases = []
    start = time.perf_counter()
    for name, by_sampler in grasps.items():
        record = get_object(name)
        if record.opening is None:
            continue
        world = TrialWorld.build(record, DEFAULT)
        for pose in np.asarray(by_sampler["antipodal"]):
            lift = run_lift(world, pose)
            if not lift.held:
                continue
            cases.append(name)
            for tilt in TILTS:
                world.config = dataclasses.replace(
                    DEFAULT, actions=dataclasses.replace(DEFAULT.actions, pour_profile=_to(tilt))
                )
                result = ACTIONS["pour"](world, lift)
                labels[tilt].append(result.verdict.reason)
                fraction = getattr(result.metrics, "poured_fraction", None)
                poured[tilt].append(float("nan") if fraction is None else fraction)
            world.config = DEFAULT
        print(f"{name}: done", flush=True)
    wall = time.perf_counter() - start
    reference = labels[180.0]
    reasons = sorted({r for tilt in TILTS for r in labels[tilt]})
    lines = [
        HEADING,
        "",
        f"`python experiments/pour_tilt.py` ({wall / 60:.1f} min): the {len(cases)} antipodal "
        "grasps of the fixture's containers (`tests/data/fidelity_grasps.json`) that hold "
        "after the lift, each poured from the same lifted snapshot at four tilts.",
        "",
        "| tilt | " + " | ".join(reasons) + " | same label as 180 | mean poured fraction |",
        "|---|" + "---|" * (len(reasons) + 2),
    ]
    for tilt in TILTS:
        counts = Counter(labels[tilt])
        same = sum(a == b for a, b in zip(labels[tilt], reference, strict=True))
        lines.append(
            f"| {tilt:.0f} | " + " | ".join(str(counts.get(r, 0)) for r in reasons)
            + f" | {same} of {len(reference)} | {np.nanmean(poured[tilt]):.2f} |"
        )  # fmt: skip
    changed = Counter(
        (name, a, b) for name, a, b in zip(cases, labels[135.0], reference, strict=True) if a != b
    )
    if changed:
        lines += ["", "Where 135 and 180 degrees disagree (object: label at 135 -> at 180):", ""]
        lines += [f"- {name}: {a} -> {b} ({n})" for (name, a, b), n in sorted(changed.items())]
    text = "\n".join(lines) + "\n"
    print(text)
    write_section(DOC, HEADING, text, title="# Labels a person would sign")


if __name__ == "__main__":
    main()
