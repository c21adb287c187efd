"""``graspsim bench``: every throughput figure of graspsim, each against a baseline of the same run.

The machines this runs on are shared and noisy, so no section reports an absolute rate alone:
each also measures what it is compared with (raw ``mj_step`` of the same scene, the reference
fidelity on the same grasps, ...) in the same process, back to back, and reports the ratio.
The labelling and planning sections time the work in process (CPU) time, which a busy
neighbour on a shared machine stretches less than wall time; the learning section and the
two-worker ratio are wall time (each module says which).

Sections (one module each, one concept each) return flat dicts of figures; :func:`run_bench`
merges them in order, after the figures of the machine they were measured on
(:func:`machine`: ``cpu``, ``cpu_cores``, ``blas``, the load average) and the run's
``bench_mode``, and before the wall seconds each section took. A section's keys are its own
(no two sections share a key).

``quick=True`` is the short run (``graspsim bench --quick``): fewer lift trials and labelled
grasps per object, the same figures and the same fast-against-reference agreement, measured
the same way in the same run; ``bench_mode`` says ``quick``, and each section's counts
(``lift_trials``, ``labels_compared``, ``robust_labels_compared``, ``planning_attempts``) say
how many measurements a figure rests on.
"""

from __future__ import annotations

import importlib
import os
import platform
import time
from pathlib import Path
from typing import Any

from graspsim.bench.progress import BenchProgress
from graspsim.errors import InputError

# name -> module with ``run(object_name, *, trials, seed, quick, report) -> dict``, in report
# order (``object_name``: one name, a comma list, or None for the section's own default;
# ``trials``: None for the section's own default, which ``quick`` makes smaller).
SECTIONS: dict[str, str] = {
    "labelling": "graspsim.bench.labelling",
    "robust": "graspsim.bench.robust",
    "learning": "graspsim.bench.learning",
    "planning": "graspsim.bench.planning",
    "views": "graspsim.bench.views",
}
# Sections run only when asked for (``--section NAME``; ``grippers`` also by ``--gripper``).
ON_REQUEST: dict[str, str] = {"grippers": "graspsim.bench.grippers"}


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name: /proc/cpuinfo's ``model name`` (Linux x86), else its
    ``Hardware``/``Processor`` line (ARM), else what :mod:`platform` knows."""
    try:
        lines = cpuinfo.read_text(errors="replace").splitlines()
    except OSError:
        lines = []
    for key in ("model name", "hardware", "processor", "cpu model"):
        for line in lines:
            name, _, value = line.partition(":")
            value = value.strip()
            # "processor : 0" is a CPU's index on x86, not its name
            if name.strip().lower() == key and value and not value.isdigit():
                return value
    return platform.processor() or platform.machine() or "unknown"


def blas() -> str | None:
    """numpy's BLAS as threadpoolctl sees it (library, version, kernel, threads), and any
    environment variable that overrides it (``OPENBLAS_CORETYPE`` picks another CPU's kernels)."""
    import numpy  # noqa: F401  (threadpoolctl sees the libraries loaded so far)

    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    pools = [pool for pool in threadpool_info() if pool.get("user_api") == "blas"]
    text = ", ".join(
        f"{pool.get('internal_api')} {pool.get('version')} {pool.get('architecture')}"
        f" x{pool.get('num_threads')}"
        for pool in pools
    )
    overrides = sorted(
        f"{key}={value}"
        for key, value in os.environ.items()
        if key.startswith(("OPENBLAS_", "GOTO_", "MKL_")) or key == "OMP_NUM_THREADS"
    )
    return " ".join([text or "none", *overrides])


def machine() -> dict[str, Any]:
    """Which machine the figures come from: CPU model, cores (and those this process may use),
    numpy's BLAS, the load average over the last minute when the run started."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 1
    try:
        load = round(os.getloadavg()[0], 2)
    except (AttributeError, OSError):
        load = None
    return {
        "cpu": cpu_model(),
        "cpu_cores": os.cpu_count(),
        "cpu_cores_usable": usable,
        "blas": blas(),
        "load_average_start": load,
    }


def run_bench(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    sections: tuple[str, ...] | None = None,
    quick: bool = False,
    progress: BenchProgress | None = None,
    grippers: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """Run the asked sections (default: all of :data:`SECTIONS`; with ``grippers`` and no
    sections, the ``grippers`` section alone, timing those hands beside TIAGo's) and merge
    their figures (module docstring); ``progress`` (optional) hears of every step."""
    known = {**SECTIONS, **ON_REQUEST}
    unknown = [name for name in sections or () if name not in known]
    if unknown:
        choices = ", ".join(known)
        raise InputError(f"unknown bench section {unknown[0]!r} (choose from {choices})")
    names = sections or (("grippers",) if grippers else tuple(SECTIONS))
    figures: dict[str, Any] = {**machine(), "bench_mode": "quick" if quick else "full"}
    seconds: dict[str, float] = {}
    progress = progress or BenchProgress(enabled=False)
    started = time.perf_counter()
    for index, name in enumerate(names, start=1):
        module = importlib.import_module(known[name])
        extra = {"grippers": grippers} if name in ON_REQUEST else {}
        section_started = time.perf_counter()
        with progress.section(name, index, len(names)) as report:
            figures.update(
                module.run(
                    object_name, trials=trials, seed=seed, quick=quick, report=report, **extra
                )
            )
        seconds[name] = round(time.perf_counter() - section_started, 1)
    try:
        figures["load_average_end"] = round(os.getloadavg()[0], 2)
    except (AttributeError, OSError):
        figures["load_average_end"] = None
    figures["bench_section_wall_s"] = seconds
    figures["bench_wall_s"] = round(time.perf_counter() - started, 1)
    return figures


__all__ = ["ON_REQUEST", "SECTIONS", "BenchProgress", "blas", "cpu_model", "machine", "run_bench"]
