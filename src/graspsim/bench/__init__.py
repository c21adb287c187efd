"""``graspsim bench``: every throughput figure of graspsim, each against a baseline of the same run.

The machines this runs on are shared and noisy, so no section reports an absolute rate alone:
each also measures what it is compared with (raw ``mj_step`` of the same scene, the reference
fidelity on the same grasps, ...) in the same process, back to back, and reports the ratio.

Sections (one module each, one concept each) return flat dicts of figures; :func:`run_bench`
merges them in order. A section's keys are its own (no two sections share a key).
"""

from __future__ import annotations

import importlib
from typing import Any

from graspsim.errors import InputError

# name -> module with ``run(object_name, *, trials, seed) -> dict``, in report order
# (``object_name``: one name, a comma list, or None for the section's own default).
SECTIONS: dict[str, str] = {
    "labelling": "graspsim.bench.labelling",
    "learning": "graspsim.bench.learning",
    "planning": "graspsim.bench.planning",
}


def run_bench(
    object_name: str | None = None,
    *,
    trials: int = 12,
    seed: int = 0,
    sections: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """Run the asked sections (default: all) and merge their figures."""
    unknown = [name for name in sections or () if name not in SECTIONS]
    if unknown:
        choices = ", ".join(SECTIONS)
        raise InputError(f"unknown bench section {unknown[0]!r} (choose from {choices})")
    figures: dict[str, Any] = {}
    for name in sections or tuple(SECTIONS):
        module = importlib.import_module(SECTIONS[name])
        figures.update(module.run(object_name, trials=trials, seed=seed))
    return figures


__all__ = ["SECTIONS", "run_bench"]
