"""Does the pour need to tip the object right over (180 degrees), or would a person's tilt do?

    python experiments/pour_tilt.py

A person empties a mug at about 120 to 135 degrees. This labels ``pour`` for the antipodal
grasps of the fidelity fixture's containers at tilts of 120, 135, 150 and 180 degrees (the
default tilt profile scaled to end there; each grasp lifted once, every tilt rolled out from
the same lifted snapshot), and at 180 degrees without the shake at full tilt, and writes to
the section "Pour: 180 degrees or shallower" of ``docs/labels.md`` how the labels change.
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
# (row name, the profile's last tilt, shaken at full tilt)
SETTINGS = (
    ("120", 120.0, True), ("135", 135.0, True), ("150", 150.0, True), ("180", 180.0, True),
    ("180 without the shake", 180.0, False),
)  # fmt: skip
NO_SHAKE = SETTINGS[-1][0]


def _to(tilt: float) -> tuple[tuple[float, float], ...]:
    """The default tilt profile, its tilts scaled to end at ``tilt`` (its times kept)."""
    end = DEFAULT.actions.pour_tilt_deg
    return tuple((t, angle * tilt / end) for t, angle in DEFAULT.actions.pour_profile)


def main() -> None:
    grasps = json.loads(FIXTURE.read_text())["grasps"]
    labels: dict[str, list[str]] = {row: [] for row, _, _ in SETTINGS}
    poured: dict[str, list[float]] = {row: [] for row, _, _ in SETTINGS}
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
            for row, tilt, shaken in SETTINGS:
                actions = dataclasses.replace(
                    DEFAULT.actions,
                    pour_profile=_to(tilt),
                    pour_shakes=DEFAULT.actions.pour_shakes if shaken else 0,
                )
                world.config = dataclasses.replace(DEFAULT, actions=actions)
                result = ACTIONS["pour"](world, lift)
                labels[row].append(result.verdict.reason)
                fraction = getattr(result.metrics, "poured_fraction", None)
                poured[row].append(float("nan") if fraction is None else fraction)
            world.config = DEFAULT
        print(f"{name}: done", flush=True)
    wall = time.perf_counter() - start
    reference = labels["180"]
    reasons = sorted({r for row, _, _ in SETTINGS for r in labels[row]})
    lines = [
        HEADING,
        "",
        f"`python experiments/pour_tilt.py` ({wall / 60:.1f} min): the {len(cases)} antipodal "
        "grasps of the fixture's containers (`tests/data/fidelity_grasps.json`) that hold "
        "after the lift, each poured from the same lifted snapshot at four tilts (shaken at "
        "full tilt, as every pour is), and at 180 degrees without the shake.",
        "",
        "| tilt | " + " | ".join(reasons) + " | same label as 180 | mean poured fraction |",
        "|---|" + "---|" * (len(reasons) + 2),
    ]
    for row, _, _ in SETTINGS:
        counts = Counter(labels[row])
        same = sum(a == b for a, b in zip(labels[row], reference, strict=True))
        lines.append(
            f"| {row} | " + " | ".join(str(counts.get(r, 0)) for r in reasons)
            + f" | {same} of {len(reference)} | {np.nanmean(poured[row]):.2f} |"
        )  # fmt: skip
    for other, title in (
        ("135", "135 and 180 degrees"),
        (NO_SHAKE, "the pour without the shake and with it"),
    ):
        changed = Counter(
            (name, a, b)
            for name, a, b in zip(cases, labels[other], reference, strict=True)
            if a != b
        )
        if changed:
            lines += ["", f"Where {title} disagree (object: label at {other} -> at 180):", ""]
            lines += [f"- {name}: {a} -> {b} ({n})" for (name, a, b), n in sorted(changed.items())]
    text = "\n".join(lines) + "\n"
    print(text)
    write_section(DOC, HEADING, text, title="# Labels a person would sign")


if __name__ == "__main__":
    main()
