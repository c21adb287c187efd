"""The local backend: work units over a pool of worker processes on this machine.

Each worker process compiles an object's world once and keeps it for the object's next units.
At most ``2 x workers`` units are in flight, and each result is handed to ``on_result`` (which
commits it) as soon as it arrives, so memory stays bounded for any job. One worker runs the
units in this process.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

from graspsim.assets.objects import ObjectRecord
from graspsim.dataset.shards import UnitResult
from graspsim.generate.job import Unit
from graspsim.generate.worker import JobContext, WorldCache, label_unit, record_cache


class _PoolWorker:
    """What a pool process keeps between units: the job, its objects, its compiled worlds."""

    def __init__(self, context: JobContext, folders: Mapping[str, tuple[str, str]]) -> None:
        self.context = context
        self.folders = dict(folders)  # name -> (folder, source): records load lazily
        self.records = record_cache()
        self.worlds = WorldCache()

    def run(self, unit: Unit) -> UnitResult:
        folder, source = self.folders[unit.object_name]
        record = self.records.get(
            unit.object_name, lambda: ObjectRecord.from_folder(Path(folder), source)
        )
        return label_unit(unit, record, self.context, self.worlds)


# The one per-process state of a pool worker, set by the pool's initializer (a process pool
# hands its tasks nothing else).
_WORKER: _PoolWorker | None = None


def _exit_with_parent(parent: int) -> None:
    """A worker whose parent was killed (``kill -9``) would otherwise live on as an orphan."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _init_worker(context: JobContext, folders: dict[str, tuple[str, str]], parent: int) -> None:
    global _WORKER
    _WORKER = _PoolWorker(context, folders)
    _exit_with_parent(parent)


def _run_unit(unit: Unit) -> UnitResult:
    if _WORKER is None:
        raise RuntimeError("a pool task ran before its worker was initialised")
    return _WORKER.run(unit)


def run_local(
    units: Sequence[Unit],
    context: JobContext,
    records: Mapping[str, ObjectRecord],
    workers: int,
    on_result: Callable[[UnitResult], None],
) -> None:
    """Label ``units`` on ``workers`` processes; ``on_result`` receives each, in any order."""
    if workers <= 1 or len(units) <= 1:
        worlds = WorldCache()
        for unit in units:
            on_result(label_unit(unit, records[unit.object_name], context, worlds))
        return
    folders = {name: (str(r.folder), r.source) for name, r in records.items()}
    workers = min(workers, len(units))
    queue = iter(units)
    pending: set[Future] = set()
    context_spawn = multiprocessing.get_context("spawn")  # no forked GL or solver state
    with ProcessPoolExecutor(
        workers, mp_context=context_spawn, initializer=_init_worker,
        initargs=(context, folders, os.getpid()),
    ) as pool:  # fmt: skip
        try:
            for unit in queue:
                pending.add(pool.submit(_run_unit, unit))
                if len(pending) >= 2 * workers:
                    break
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    on_result(future.result())
                    following = next(queue, None)
                    if following is not None:
                        pending.add(pool.submit(_run_unit, following))
        except BaseException:
            # Stop at once (an error, Ctrl-C): committed units stay for --resume.
            for process in list(getattr(pool, "_processes", {}).values()):
                process.terminate()
            raise
