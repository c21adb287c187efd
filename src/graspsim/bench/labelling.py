"""Labelling throughput: fast against reference fidelity on the same grasps, in one run.

For each object (default: the coke can, the classic mug and the tumbler, the three objects
whose labelling time opened issue 6), antipodal grasps are sampled once and then, grasp by
grasp, labelled at both fidelities back to back, so that a shared machine's drifting load
weighs on both sides of every ratio alike. Times are process (CPU) times.

- ``lift_trials_per_s`` / ``lift_trials_per_s_reference`` and ``lift_speedup``: lift trials;
- ``overhead_ratio``: the fast lift loop's physics steps per second against bare
  ``mj_step(nstep=k)`` calls replaying the very same control sequences from the same start
  states in the same model (1.0: the loop is physics-bound);
- ``labelled_grasps_per_s`` / ``labelled_grasps_per_s_reference`` and ``labelled_speedup``:
  grasps labelled for lift and all five actions;
- ``label_agreement``: the fraction of those (grasp, action) labels, (valid, reason), on which
  the two fidelities agree (``labels_compared`` of them);
- ``workers_2_speedup``: the same fast labelling spread over two worker processes against one
  (each worker builds its worlds before the clock starts; wall time, the only time two
  processes share).

The full run: 12 lift trials and 4 fully labelled grasps on each of the three objects (72 labels
compared); the quick run (``quick=True``): 4 and 2 on the coke can alone (12 labels), the same
figures measured the same way.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import mujoco
import numpy as np

from graspsim.assets.objects import get_object
from graspsim.bench.progress import Report
from graspsim.config import DEFAULT, Config
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import LABELS
from graspsim.sim.label import label_in_world
from graspsim.sim.trial import run_lift

DEFAULT_OBJECTS = ("coke_can", "mug_classic", "glass_tumbler")
QUICK_OBJECTS = ("coke_can",)  # the quick run fits the README's five-minute main job
FIDELITIES = ("fast", "reference")
# (lift trials, fully labelled grasps) per object: the full run's and the quick run's
FULL = (12, 4)
QUICK = (4, 2)


def _raw_replay(world: TrialWorld, grasp_world: np.ndarray, schedule, steps: int) -> int:
    """Step the trial's own control sequence with bare mj_step; return steps simulated."""
    m, d = world.model, world.data
    mount, fingers = schedule.arrays()
    tick_steps = world.config.trial.control_period_steps
    world.set_state(world.start_state)
    world.place_gripper(grasp_world)
    d.qpos[world.mount_qpos] = mount[0]
    d.qpos[world.finger_qpos] = world.gripper.open_ctrl
    mujoco.mj_forward(m, d)
    ticks = steps // tick_steps
    for tick in range(ticks):
        d.ctrl[world.mount_actuators] = mount[tick]
        d.ctrl[world.finger_actuators] = fingers[tick]
        mujoco.mj_step(m, d, nstep=tick_steps)
    return ticks * tick_steps


def _clock(work, *args):
    """``(work(*args), process seconds it took)``."""
    start = time.process_time()
    result = work(*args)
    return result, time.process_time() - start


# ------------------------------------------------------------------ worker processes

_WORLDS: dict[str, TrialWorld] = {}


def _init_worker(names: tuple[str, ...], config_dict: dict[str, Any]) -> None:
    config = Config.from_dict(config_dict)
    for name in names:
        _WORLDS[name] = TrialWorld.build(get_object(name), config)


def _label(job: tuple[str, np.ndarray]) -> bool:
    name, pose = job
    return label_in_world(_WORLDS[name], pose, LABELS).lift.verdict.valid


def _pool_seconds(jobs: list, workers: int, names: tuple[str, ...], config: Config) -> float:
    """Wall seconds to label ``jobs`` over ``workers`` processes, worlds built beforehand."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        workers, mp_context=context, initializer=_init_worker, initargs=(names, config.to_dict())
    ) as pool:
        list(pool.map(_label, jobs[:workers]))  # every worker up, its worlds built
        start = time.perf_counter()
        list(pool.map(_label, jobs, chunksize=1))
        return time.perf_counter() - start


# ------------------------------------------------------------------ the section


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    labelled: int | None = None,
    quick: bool = False,
    report: Report | None = None,
    config: Config = DEFAULT,
) -> dict[str, Any]:
    """The figures (module docstring). ``object_name`` may be a comma list (None: the full or
    the quick run's objects); ``trials`` lift trials and ``min(labelled, trials)`` fully
    labelled grasps per object (None: the full or the quick run's, :data:`FULL` /
    :data:`QUICK`)."""
    names = (
        tuple(object_name.split(","))
        if object_name
        else (QUICK_OBJECTS if quick else DEFAULT_OBJECTS)
    )
    default_trials, default_labelled = QUICK if quick else FULL
    trials = default_trials if trials is None else trials
    labelled = min(default_labelled if labelled is None else labelled, trials)
    report = report or (lambda done, total, what: None)
    steps, done = len(names) * (trials + labelled) + 2, 0
    configs = {f: dataclasses.replace(config, fidelity=f) for f in FIDELITIES}
    lift_time = dict.fromkeys(FIDELITIES, 0.0)
    label_time = dict.fromkeys(FIDELITIES, 0.0)
    trial_steps = raw_steps = 0
    trial_seconds = raw_seconds = 0.0
    n_lifts = agree = compared = 0
    jobs = []
    for number, name in enumerate(names, start=1):
        record = get_object(name)
        worlds = {f: TrialWorld.build(record, c) for f, c in configs.items()}
        grasps = sample_grasps(record, trials, seed=seed, world=worlds["fast"])
        for index, pose in enumerate(grasps.poses):
            for fidelity, world in worlds.items():
                lift, seconds = _clock(run_lift, world, pose)
                lift_time[fidelity] += seconds
                if fidelity == "fast" and lift.schedule is not None:
                    trial_steps += lift.metrics.simulated_steps
                    trial_seconds += seconds
                    steps_run, seconds = _clock(
                        _raw_replay, world, lift.grasp_world, lift.schedule,
                        lift.metrics.simulated_steps,
                    )  # fmt: skip
                    raw_steps += steps_run
                    raw_seconds += seconds
            n_lifts += 1
            done += 1
            report(done, steps, f"{name}: lift {index + 1}/{len(grasps)}, both fidelities")
            if index >= labelled:
                continue
            jobs.append((name, pose))
            labels = {}
            for fidelity, world in worlds.items():
                labels[fidelity], seconds = _clock(label_in_world, world, pose, LABELS)
                label_time[fidelity] += seconds
            for action in LABELS:
                agree += labels["reference"].verdict(action) == labels["fast"].verdict(action)
                compared += 1
            done += 1
            report(done, steps, f"{name}: labelled grasp {index + 1}/{labelled}, both fidelities")
        done = number * (trials + labelled)  # a sampler may have found fewer grasps
    one = _pool_seconds(jobs, 1, names, configs["fast"])
    report(steps - 1, steps, f"{len(jobs)} grasps labelled by 1 worker process")
    two = _pool_seconds(jobs, 2, names, configs["fast"])
    report(steps, steps, f"{len(jobs)} grasps labelled by 2 worker processes")
    n_labelled = len(jobs)
    trial_rate = trial_steps / trial_seconds if trial_seconds else float("nan")
    raw_rate = raw_steps / raw_seconds if raw_seconds else float("nan")
    return {
        "objects": ",".join(names),
        "lift_trials": n_lifts,
        "lift_trials_per_s": round(n_lifts / lift_time["fast"], 2),
        "lift_trials_per_s_reference": round(n_lifts / lift_time["reference"], 2),
        "lift_speedup": round(lift_time["reference"] / lift_time["fast"], 2),
        "trial_steps_per_s": round(trial_rate),
        "raw_steps_per_s": round(raw_rate),
        "overhead_ratio": round(trial_rate / raw_rate, 3),
        "labelled_grasps": n_labelled,
        "labelled_grasps_per_s": round(n_labelled / label_time["fast"], 3),
        "labelled_grasps_per_s_reference": round(n_labelled / label_time["reference"], 3),
        "labelled_speedup": round(label_time["reference"] / label_time["fast"], 2),
        "label_agreement": round(agree / compared, 4),
        "labels_compared": compared,
        "workers_1_grasps_per_s": round(n_labelled / one, 3),
        "workers_2_grasps_per_s": round(n_labelled / two, 3),
        "workers_2_speedup": round(one / two, 2),
        "timestep_s": config.physics.timestep,
    }
