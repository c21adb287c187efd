"""Labelling throughput: lift trials and action rollouts against raw ``mj_step`` of the scene.

Every figure is measured in one run on one compiled model, each trial and its raw replay back to
back, so the ratio is meaningful on a shared, noisy machine where absolute rates are not:

- ``trials_per_s``: lift trials per second of wall time (full trial code: checks, early stops);
- ``trial_steps_per_s``: physics steps those trials simulated, per second;
- ``raw_steps_per_s``: the same model stepped by bare ``mj_step(nstep=k)`` calls over the very
  control sequences the trials used (from the same start states), with no checks at all;
- ``overhead_ratio = trial_steps_per_s / raw_steps_per_s`` (1.0 = the trial is physics-bound);
- ``labelled_grasps_per_s``: grasps labelled for lift and all five actions (up to 5 grasps,
  with early termination and branching from the lifted snapshot); ``action_raw_steps_per_s``:
  bare replays of those action rollouts; ``labelled_ratio``: the labelling's steps per second
  against the bare rate of all the same rollouts (lifts and actions).
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np

from graspsim.assets.gripper import OPEN_CTRL
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, Config
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import ACTIONS
from graspsim.sim.trial import run_lift


def _raw_replay(world: TrialWorld, grasp_world: np.ndarray, schedule, steps: int) -> int:
    """Step the trial's own control sequence with bare mj_step; return steps simulated."""
    m, d = world.model, world.data
    mount, fingers = schedule.arrays()
    tick_steps = world.config.trial.control_period_steps
    world.set_state(world.start_state)
    world.place_gripper(grasp_world)
    d.qpos[world.mount_qpos] = mount[0]
    d.qpos[world.finger_qpos] = OPEN_CTRL
    mujoco.mj_forward(m, d)
    ticks = steps // tick_steps
    for tick in range(ticks):
        d.ctrl[world.mount_actuators] = mount[tick]
        d.ctrl[world.finger_actuators] = fingers[tick]
        mujoco.mj_step(m, d, nstep=tick_steps)
    return ticks * tick_steps


def _raw_replay_from(world: TrialWorld, lift, schedule) -> int:
    """Replay an action's schedule from the lifted snapshot with bare mj_step; return steps."""
    m, d = world.model, world.data
    mount, fingers = schedule.arrays()
    tick_steps = world.config.trial.control_period_steps
    world.place_gripper(lift.grasp_world)
    world.set_state(lift.lifted_state)
    for tick in range(len(schedule)):
        d.ctrl[world.mount_actuators] = mount[tick]
        d.ctrl[world.finger_actuators] = fingers[tick]
        mujoco.mj_step(m, d, nstep=tick_steps)
    return len(schedule) * tick_steps


def run(
    object_name: str = "coke_can", *, trials: int = 40, seed: int = 0, config: Config = DEFAULT
) -> dict[str, Any]:
    record = get_object(object_name)
    world = TrialWorld.build(record, config)
    grasps = sample_grasps(record, trials, seed=seed, world=world, config=config)

    # Each grasp's trial and its raw replay are timed back to back, so that the load of a
    # shared machine drifting during the run weighs on both sides of the ratio alike.
    results, trial_time, raw_time, raw_steps = [], 0.0, 0.0, 0
    for pose in grasps.poses:
        start = time.perf_counter()
        result = run_lift(world, pose)
        trial_time += time.perf_counter() - start
        results.append(result)
        if result.schedule is None:
            continue
        start = time.perf_counter()
        raw_steps += _raw_replay(
            world, result.grasp_world, result.schedule, result.metrics["simulated_steps"]
        )
        raw_time += time.perf_counter() - start
    trial_steps = sum(r.metrics["simulated_steps"] for r in results)

    # Fully labelled grasps: lift + the five actions, each branching from the lifted snapshot;
    # every rollout is again followed by the bare replay of its own control sequence.
    labelled = grasps.poses[: max(1, min(5, len(grasps)))]
    label_time, label_steps, action_raw_time, action_raw_steps = 0.0, 0, 0.0, 0
    for pose in labelled:
        start = time.perf_counter()
        lift = run_lift(world, pose)
        label_time += time.perf_counter() - start
        label_steps += lift.metrics["simulated_steps"]
        if not lift.verdict.valid:
            continue
        for run_action in ACTIONS.values():
            start = time.perf_counter()
            run_action(world, lift)
            label_time += time.perf_counter() - start
            start = time.perf_counter()
            steps = _raw_replay_from(world, lift, world.last_schedule)
            action_raw_time += time.perf_counter() - start
            label_steps += steps
            action_raw_steps += steps
    trial_rate = trial_steps / trial_time
    raw_rate = raw_steps / raw_time if raw_time > 0 else float("nan")
    return {
        "object": record.name,
        "n_hulls": record.n_hulls,
        "trials": len(results),
        "lift_valid": sum(r.verdict.valid for r in results),
        "trials_per_s": round(len(results) / trial_time, 2),
        "trial_steps_per_s": round(trial_rate),
        "raw_steps_per_s": round(raw_rate),
        "overhead_ratio": round(trial_rate / raw_rate, 3),
        "mean_steps_per_trial": round(trial_steps / max(len(results), 1)),
        "labelled_grasps_per_s": round(len(labelled) / label_time, 3),
        "labelled_steps_per_s": round(label_steps / label_time),
        "action_raw_steps_per_s": round(action_raw_steps / action_raw_time)
        if action_raw_time
        else None,
        "labelled_ratio": round(
            label_steps
            / label_time
            / ((raw_steps + action_raw_steps) / (raw_time + action_raw_time)),
            3,
        ),
        "particles": world.n_particles,
        "timestep_s": world.model.opt.timestep,
    }
