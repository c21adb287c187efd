"""The Ray backend: the same work units as Ray tasks, on a local Ray or a cluster.

``ray`` is an optional extra (``pip install 'graspsim[ray]'``), imported only here. Each task
gets the unit, the job context and the stored object (record, mesh, hulls) through Ray's object
store, so cluster nodes need graspsim installed but not the user's objects; a worker process
materializes each object once and keeps its compiled world for the object's next units. Results
return to the driver, which commits them; at most ``2 x CPUs`` tasks are in flight. A task is
named by its unit's key, and a task whose worker dies is retried by Ray (up to 3 times): a unit's
labels depend on its unit alone, so the retry writes what the first attempt would have.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence

from graspsim.dataset.objects import StoredObject
from graspsim.dataset.shards import UnitResult
from graspsim.errors import InputError
from graspsim.generate.job import Unit
from graspsim.generate.worker import JobContext, WorldCache, label_unit, record_cache

HINT = "the ray backend needs Ray: pip install 'graspsim[ray]'"
# What a Ray worker process keeps between tasks: the latest objects, by content, and worlds.
_RECORDS = record_cache()
_WORLDS = WorldCache()


def require_ray():
    """The ``ray`` module, or InputError with the install hint."""
    try:
        import ray
    except ImportError:
        raise InputError(HINT) from None
    return ray


def _ray_unit(unit: Unit, context: JobContext, stored: StoredObject) -> UnitResult:
    record = _RECORDS.get(stored.content_sha256, stored.materialize)
    return label_unit(unit, record, context, _WORLDS)


def run_ray(
    units: Sequence[Unit],
    context: JobContext,
    objects: Mapping[str, StoredObject],
    workers: int,
    address: str | None,
    on_result: Callable[[UnitResult], None],
) -> None:
    """Label ``units`` as Ray tasks. Without a running Ray, connect to ``address`` or start a
    local one with ``workers`` CPUs, and shut it down afterwards; a Ray the caller started
    (``ray.init`` before) is used as it is and left running."""
    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        quiet = {"logging_level": logging.ERROR, "log_to_driver": False}
        if address:
            ray.init(address=address, **quiet)
        else:
            # "local": a new Ray of our own, even where a cluster runs on this machine (Ray
            # would join that one and refuse num_cpus).
            ray.init(address="local", num_cpus=workers, include_dashboard=False, **quiet)
    try:
        task = ray.remote(num_cpus=1)(_ray_unit)
        context_ref = ray.put(context)
        object_refs = {name: ray.put(stored) for name, stored in objects.items()}
        window = 2 * max(1, int(ray.cluster_resources().get("CPU", workers)))
        queue = iter(units)
        pending: dict = {}

        def submit() -> None:
            unit = next(queue, None)
            if unit is not None:
                # Named by its unit: `ps` on a node shows `ray::<object>-<chunk>` per busy worker.
                ref = task.options(name=unit.key).remote(
                    unit, context_ref, object_refs[unit.object_name]
                )
                pending[ref] = unit

        for _ in range(window):
            submit()
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                pending.pop(ref)
                on_result(ray.get(ref))
                submit()
    except BaseException:
        for ref in pending:  # committed units stay for --resume; the rest stops
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
