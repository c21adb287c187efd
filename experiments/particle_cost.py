"""What contents cost, and whether labels depend on how many particles there are.

    python experiments/particle_cost.py          # prints a table, writes docs/particle_cost.md

For 0, 16, 32 (the default) and 64 particles it measures, in one run on the side-grasped coke can
and the mug held around its body, at reference fidelity (every particle simulated throughout):
physics steps per second of the lift + pour + serve rollouts, and their labels. Counts that
change a label are not worth their speed.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import graspsim  # noqa: F401  (first: chooses the GL backend)
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.label import label_grasp

CASES = {
    "coke_can side": ("coke_can", [0, 0, 0.06, 0.5, 0.5, 0.5, 0.5]),
    "mug body": ("mug_classic", [-0.017, 0, 0.045, 0.5, 0.5, 0.5, 0.5]),
}
COUNTS = (0, 16, 32, 64)
OUT = Path(__file__).resolve().parents[1] / "docs" / "particle_cost.md"


def main() -> None:
    rows = []
    for case, (name, pose) in CASES.items():
        for count in COUNTS:
            config = dataclasses.replace(
                DEFAULT, fidelity="reference",
                contents=dataclasses.replace(DEFAULT.contents, count=count),
            )  # fmt: skip
            world = TrialWorld.build(get_object(name), config, contents=count > 0)
            start = time.perf_counter()
            result = label_grasp(name, pose, "pour,serve", config=config, world=world)
            seconds = time.perf_counter() - start
            results = result["results"]
            steps = sum(entry["metrics"].get("simulated_steps", 0) for entry in results.values())
            labels = ", ".join(
                f"{action} {'valid' if entry['valid'] else entry['reason']}"
                for action, entry in results.items()
            )
            rows.append((case, world.n_particles, round(steps / seconds), labels))
            print(rows[-1])
    lines = [
        "| case | particles | steps/s (lift + pour + serve) | labels |",
        "|---|---|---|---|",
        *(f"| {c} | {n} | {rate:,} | {labels} |" for c, n, rate, labels in rows),
    ]
    OUT.write_text("\n".join(["# Particle cost (experiments/particle_cost.py)", "", *lines, ""]))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
