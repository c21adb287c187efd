"""What the RGB-D views cost: render rate, stored bytes, and a job's time with and without them.

For each object (default: the coke can, the classic mug and the tumbler; the quick run: the
can), its trial world is built and a renderer made before the clock starts; after one warm-up
view, ``n`` views (the head camera, then seeded shell cameras, as ``generate`` draws them) are
rendered at 640x480 without depth noise, then the same cameras with the default noise model.
Render times are wall times (MuJoCo renders through EGL on the CPU, on threads of its own).

Then the same small job is generated twice in this process, one worker each, back to back:
``views = 0`` and then ``views = 4`` (at 640x480), every other setting the same (the objects
above, ``grasps_per_object`` grasps each, all actions, seed ``seed``), in a temporary folder;
its wall time is the figure (a label does not depend on the views, so the two runs label the
same grasps).

- ``views_per_s``, ``views_per_s_noisy``: views rendered per second (RGB, depth and
  segmentation: three render passes each), noiseless and with ``depth_noise = "default"``;
- ``views_rendered``: how many views each rate rests on; ``views_image_size``: ``[W, H]``;
- ``view_bytes_stored``: bytes per stored view in the file of the ``views = 4`` run (the
  HDF5 storage of ``/views``, gzip 4 with shuffle, over its views);
- ``views_job_s``, ``no_views_job_s``, ``views_job_time_ratio``: the two runs' wall seconds
  and their ratio (``views = 4`` over ``views = 0``); ``views_job_grasps``: grasps per run;
- ``views_added_s_per_object``: the views' added wall seconds per object (a fixed cost: the
  object's trial world and ``views`` renders, whatever its grasps);
- ``observed_candidates_s``, ``observed_features_s``, ``observed_candidates``: what ``label
  --observation`` spends before its vote, per object (the median): 200 candidates sampled on
  one noisy head view (:func:`graspsim.sampling.observed.sample_observed_grasps`, the view
  checked and its cloud made first, outside the clock) and their ``observed`` features, and how
  many candidates the view gave (fewer than 200 where it shows fewer pairs). The vote of three
  fitted classifiers on 200 rows adds a few milliseconds (``docs/study.md`` times the whole);
- ``views_added_share_default_job_est``: an estimate, not a measurement, of the views' added
  share of the default job's time (50 grasps per object): ``views_added_s_per_object`` over 50
  times the ``views = 0`` run's wall seconds per grasp (its start-up included, so a little low).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import h5py

from graspsim.assets.objects import get_object
from graspsim.bench.progress import Report
from graspsim.config import DEFAULT, Config

DEFAULT_OBJECTS = ("coke_can", "mug_classic", "glass_tumbler")
QUICK_OBJECTS = ("coke_can",)
FULL_VIEWS, QUICK_VIEWS = 8, 3  # views rendered per object and noise model
FULL_GRASPS, QUICK_GRASPS = 4, 2  # grasps per object of the generated job
JOB_VIEWS = 4
IMAGE_SIZE = (640, 480)


def render_rate(
    names: tuple[str, ...], views: int, image_size: tuple[int, int], seed: int,
    depth_noise: str, config: Config = DEFAULT,
) -> tuple[float, int]:  # fmt: skip
    """``(views per second, views rendered)`` of ``views`` views of each object (wall time,
    the world and renderer built and one view rendered before the clock)."""
    from graspsim.generate.views import view_rng
    from graspsim.scene.hand_world import TrialWorld
    from graspsim.views.observe import make_camera, render_view
    from graspsim.views.render import ViewRenderer

    elapsed, count = 0.0, 0
    for name in names:
        record = get_object(name)
        world = TrialWorld.build(record, config)
        world.set_state(world.start_state)
        T_world_object = world.start_object_pose_world()
        with ViewRenderer(world.model, *image_size, object_name=record.name) as renderer:
            cameras = [
                make_camera(
                    "head" if k == 0 else "shell",
                    record,
                    T_world_object,
                    image_size,
                    view_rng(seed, record.name, k, 0),
                )  # fmt: skip
                for k in range(views)
            ]
            render_view(world, renderer, cameras[0], depth_noise=depth_noise)  # warm-up
            started = time.perf_counter()
            for k, camera in enumerate(cameras):
                render_view(
                    world, renderer, camera, depth_noise=depth_noise,
                    noise_rng=view_rng(seed, record.name, k, 1),
                )  # fmt: skip
            elapsed += time.perf_counter() - started
            count += len(cameras)
    return count / max(elapsed, 1e-9), count


def observed_ranking_cost(
    names: tuple[str, ...], seed: int, config: Config = DEFAULT, candidates: int = 200
) -> dict[str, Any]:
    """The median seconds of sampling ``candidates`` on a noisy head view of each object and of
    their features, and the median count sampled (module docstring)."""
    import numpy as np

    from graspsim.assets.grippers import DEFAULT_GRIPPER
    from graspsim.learn.features import HandFigures
    from graspsim.learn.observed import observed_columns
    from graspsim.sampling.observed import sample_observed_grasps
    from graspsim.views.observation import Observation
    from graspsim.views.observe import observe

    hand = HandFigures.of_spec(DEFAULT_GRIPPER)
    sampling, features, counts = [], [], []
    for name in names:
        arrays = observe(get_object(name), seed=seed, depth_noise="default", config=config)
        observation = Observation.from_arrays(arrays, f"the head view of {name}")
        started = time.perf_counter()
        grasps = sample_observed_grasps(observation, candidates, seed=seed, config=config)
        sampled = time.perf_counter()
        observed_columns(observation, grasps.T_world_grasp, hand)
        sampling.append(sampled - started)
        features.append(time.perf_counter() - sampled)
        counts.append(len(grasps))
    return {
        "observed_candidates_s": round(float(np.median(sampling)), 3),
        "observed_features_s": round(float(np.median(features)), 3),
        "observed_candidates": int(np.median(counts)),
    }


def stored_view_bytes(path: Path) -> tuple[int, int]:
    """``(bytes, views)``: the HDF5 storage of ``/views`` and how many views it holds."""
    total, count = 0, 0
    with h5py.File(path, "r") as f:
        for group in f["views"].values():
            for item in group.values():
                total += item.id.get_storage_size()
            count += group["depth"].shape[0]
    return total, count


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    quick: bool = False,
    report: Report | None = None,
    views: int | None = None,
    image_size: tuple[int, int] = IMAGE_SIZE,
    job_views: int = JOB_VIEWS,
    actions: str = "all",
    config: Config = DEFAULT,
) -> dict[str, Any]:
    """The figures (module docstring); ``trials`` caps the job's grasps per object."""
    from graspsim.generate import RunOptions, job_from_settings
    from graspsim.generate import run as generate
    from graspsim.generate.job import DEFAULT_GRASPS_PER_OBJECT

    if object_name:
        names = tuple(part.strip() for part in object_name.split(",") if part.strip())
    else:
        names = QUICK_OBJECTS if quick else DEFAULT_OBJECTS
    for name in names:
        get_object(name)  # unknown names refused before any work
    per_object = views or (QUICK_VIEWS if quick else FULL_VIEWS)
    grasps = trials or (QUICK_GRASPS if quick else FULL_GRASPS)
    steps, done = 5, 0

    def step(what: str) -> None:
        nonlocal done
        done += 1
        if report is not None:
            report(done, steps, what)

    rate, rendered = render_rate(names, per_object, image_size, seed, "none", config)
    step("views, no noise")
    rate_noisy, _ = render_rate(names, per_object, image_size, seed, "default", config)
    step("views, default depth noise")
    settings = {
        "objects": ",".join(names), "grasps_per_object": grasps, "actions": actions,
        "seed": seed, "image_size": "x".join(map(str, image_size)),
    }  # fmt: skip
    seconds = {}
    with tempfile.TemporaryDirectory(prefix="graspsim-bench-views-") as folder:
        for count in (0, job_views):
            out = Path(folder) / f"views_{count}.h5"
            job = job_from_settings({**settings, "views": count})
            started = time.perf_counter()
            generate(job, RunOptions(out=out, workers=1), progress=False)
            seconds[count] = time.perf_counter() - started
            step(f"generate --views {count}")
        stored, stored_views = stored_view_bytes(Path(folder) / f"views_{job_views}.h5")
    observed = observed_ranking_cost(names, seed, config)
    step("candidates and features on a view")
    added_per_object = (seconds[job_views] - seconds[0]) / len(names)
    per_grasp = seconds[0] / (grasps * len(names))  # the job's wall time per grasp, all in
    return {
        "views_per_s": round(rate, 2),
        "views_per_s_noisy": round(rate_noisy, 2),
        "views_rendered": rendered,
        "views_image_size": list(image_size),
        "view_bytes_stored": round(stored / max(stored_views, 1)),
        "views_job_grasps": grasps * len(names),
        "views_job_views": job_views,
        "no_views_job_s": round(seconds[0], 2),
        "views_job_s": round(seconds[job_views], 2),
        "views_job_time_ratio": round(seconds[job_views] / max(seconds[0], 1e-9), 3),
        "views_added_s_per_object": round(added_per_object, 2),
        **observed,
        "views_added_share_default_job_est": round(
            added_per_object / max(DEFAULT_GRASPS_PER_OBJECT * per_grasp, 1e-9), 4
        ),
    }
