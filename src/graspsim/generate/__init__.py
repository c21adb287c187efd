"""Dataset generation: a :class:`Job` split into work units, labelled by a backend (a local
process pool or Ray), committed unit by unit, merged into one HDF5 file.

    job = job_from_settings({"objects": "coke_can,mug", "grasps_per_object": 20})
    summary = run(job, RunOptions(out=Path("data.h5"), workers=2))

Crash safety: every finished unit is committed to ``<out>.parts/`` (see
:mod:`graspsim.dataset.writer`) before the next result is handled; ``resume=True`` checks that
the job equals the interrupted one, skips the committed units and merges. The merged file is the
same, label for label and metric for metric, whatever the workers, backend or interruptions.
"""

from __future__ import annotations

import json
import time
from datetime import UTC, datetime
from typing import Any

import numpy as np

import graspsim
from graspsim.assets.grippers import get_gripper
from graspsim.assets.objects import get_object
from graspsim.dataset import schema
from graspsim.dataset.grippers import StoredGripper
from graspsim.dataset.objects import StoredObject
from graspsim.dataset.reader import open as open_dataset
from graspsim.dataset.shards import ShardStore, UnitResult
from graspsim.dataset.writer import write_dataset
from graspsim.errors import GraspsimError, InputError
from graspsim.generate.job import DEFAULT_GRIPPERS, Job, RunOptions, first_difference
from graspsim.generate.progress import Progress
from graspsim.generate.settings import job_from_settings, run_options_from_settings, settings_from
from graspsim.generate.worker import JobContext
from graspsim.scene.staging import spawn_position_world, staged_config


def _with_hands(config: Any) -> Any:
    """A stored job config, ``job.grippers`` filled in as TIAGo's where a file or an interrupted
    run made before hands were stored has none (its labels are TIAGo's)."""
    if isinstance(config, dict) and isinstance(config.get("job"), dict):
        job = config["job"]
        if "grippers" not in job:
            config = {**config, "job": {**job, "grippers": list(DEFAULT_GRIPPERS)}}
    return config


def _manifest(job: Job, objects: dict[str, StoredObject]) -> dict[str, Any]:
    """What ``<out>.parts/job.json`` records, JSON-normalised so that it compares to itself."""
    data = {
        "config": job.to_dict(),
        "objects_sha256": {name: stored.content_sha256 for name, stored in objects.items()},
    }
    return json.loads(json.dumps(data))


def _prepare(store: ShardStore, options: RunOptions, manifest: dict[str, Any]) -> bool:
    """Check the output against the options before anything is written. Returns False when
    ``--resume`` finds the dataset already complete (nothing to do)."""
    out = options.out
    if store.exists():
        if options.overwrite:
            with store.locked():  # refuses while another run writes it
                pass
            store.remove()
        elif not options.resume:
            raise InputError(
                f"{out} has an unfinished run in {store.dir}: --resume finishes it, "
                "--overwrite starts again"
            )
        else:
            found = store.manifest()
            diff = first_difference(_with_hands(found.get("config")), manifest["config"])
            if diff:
                raise InputError(f"--resume: the job differs from the interrupted run's: {diff}")
            for name, sha in manifest["objects_sha256"].items():
                if found.get("objects_sha256", {}).get(name) != sha:
                    raise InputError(
                        f"--resume: object {name!r} changed since the run began "
                        "(record, mesh or hulls differ); --overwrite starts again"
                    )
            return True
    elif out.exists() and not options.overwrite:
        if not options.resume:
            raise InputError(
                f"{out} exists: --resume checks or finishes it, --overwrite replaces it"
            )
        existing = open_dataset(out)  # refuses truncated, foreign and newer files
        diff = first_difference(_with_hands(existing.config), manifest["config"])
        if diff:
            raise InputError(f"--resume: the job differs from {out}'s: {diff}")
        return False
    store.create(manifest)
    return True


def _summary(job: Job, options: RunOptions, **extra: Any) -> dict[str, Any]:
    dataset = open_dataset(options.out)
    counts = np.bincount(dataset.object_index, minlength=len(dataset.objects))
    asked = {name: 0 for name in job.objects}
    for unit in job.units():
        asked[unit.object_name] += unit.size
    return {
        "out": str(options.out),
        "n_grasps": len(dataset),
        "objects": dataset.object_names,
        "grippers": dataset.gripper_names,
        "actions": dataset.actions,
        "n_valid": {a: int(dataset.labels[a].sum()) for a in dataset.actions},
        # Objects whose sampler found fewer collision-free grasps than asked.
        "short": {
            name: {"asked": asked[name], "got": int(count)}
            for name, count in zip(dataset.object_names, counts, strict=True)
            if count < asked.get(name, 0)
        },
        "backend": options.backend,
        "workers": options.workers,
        **extra,
    }


def run(
    job: Job, options: RunOptions, *, progress: bool = True, log_every_s: float = 10.0
) -> dict[str, Any]:
    """Generate (or, with ``options.resume``, finish) the dataset; returns a summary dict."""
    if options.backend == "ray":
        from graspsim.generate.ray_backend import require_ray

        require_ray()
    started = time.monotonic()
    store = ShardStore(options.out)
    objects = {name: StoredObject.from_record(get_object(name)) for name in job.objects}
    if job.config.staging.spot == "edge":  # every object must stand there: refused up front
        for name in job.objects:
            spawn_position_world(get_object(name), job.config.staging)
    if not _prepare(store, options, _manifest(job, objects)):
        n = len(job.units())
        return _summary(
            job, options, units=n, units_run=0, units_resumed=n, seconds=0.0,
            already_complete=True,
        )  # fmt: skip

    units = job.units()
    with store.locked():
        store.clean_temporaries()
        done = store.done()
        todo = [unit for unit in units if unit.key not in done]
        planned = {unit.key: unit.size for unit in units}
        per_object = {name: sum(u.object_name == name for u in units) for name in job.objects}
        meter = Progress(
            per_object, sum(planned.values()), len(job.actions), every_s=log_every_s,
            enabled=progress,
        )  # fmt: skip
        for unit in units:
            if unit.key in done:
                meter.skip(unit.object_name, unit.size)
        context = JobContext(job.seed, job.actions, job.config.to_dict(), tuple(job.grippers))

        def commit(result: UnitResult) -> None:
            store.commit(result)
            meter.advance(result.object_name, len(result), planned[result.key])

        with meter:
            if options.backend == "ray":
                from graspsim.generate.ray_backend import run_ray

                run_ray(todo, context, objects, options.workers, options.ray_address, commit)
            else:
                from graspsim.generate.local import run_local

                records = {name: stored.materialize() for name, stored in objects.items()}
                run_local(todo, context, records, options.workers, commit)

        missing = [unit.key for unit in units if not store.path(unit.key).is_file()]
        if missing:
            raise GraspsimError(f"work units missing after the run: {', '.join(missing[:5])}")
        views = None
        if job.views is not None and job.views.count:
            from graspsim.generate.views import commit_views

            # In this process, after the labels: the worlds are those the labels came from
            # (materialized records, the job's config), rebuilt once per object.
            records = {name: stored.materialize() for name, stored in objects.items()}
            # Each object's first unit recorded where the object stood.
            first: dict[str, str] = {}
            for unit in units:
                first.setdefault(unit.object_name, unit.key)
            configs = {
                name: staged_config(job.config, UnitResult.load(store.path(key)).staging)
                for name, key in first.items()
            }
            views = commit_views(
                store.dir / "views", records, job.objects, configs, job.views, job.seed
            )
        attrs = {
            "format_version": schema.format_version_for(job.grippers),
            "graspsim_version": graspsim.__version__,
            "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
            "seed": job.seed,
            "config": json.dumps(job.to_dict(), sort_keys=True),
        }
        write_dataset(
            options.out, attrs=attrs, actions=job.actions,
            objects=[objects[name] for name in job.objects],
            units=[(u.object_index, u.gripper_index, store.path(u.key)) for u in units],
            grippers=[StoredGripper.from_spec(get_gripper(name)) for name in job.grippers],
            views=views,
        )  # fmt: skip
    store.remove()
    return _summary(
        job, options, units=len(units), units_run=len(todo), units_resumed=len(units) - len(todo),
        seconds=round(time.monotonic() - started, 2), already_complete=False,
    )  # fmt: skip


__all__ = [
    "Job",
    "RunOptions",
    "job_from_settings",
    "run",
    "run_options_from_settings",
    "settings_from",
]
