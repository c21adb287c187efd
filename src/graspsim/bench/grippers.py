"""Lift trials per second per hand, side by side on the same grasps, in one run.

For each object (default: the coke can, the classic mug and the tumbler; the quick run: the
can), antipodal grasps are sampled once for the compared hand whose pads leave the contacts the
least room along the approach (the Franka hand's 17 mm pads:
:func:`~graspsim.sampling.antipodal.contact_depth_range`) and kept where their contact width
fits every compared hand's opening (less the sampler's clearance), so that every hand is timed
on the very same poses, each of them on every hand's pads. Each hand's world is compiled
before the clock starts; then, grasp by grasp, every hand runs the lift trial back to back (the
order turning by one each grasp), so that a shared machine's drifting load weighs on every hand
alike. Times are process (CPU)
times, at the default (fast) fidelity.

- ``gripper_lift_trials_per_s``: ``{hand: lift trials per second}``;
- ``gripper_lift_rate_vs_tiago``: each hand's rate over TIAGo's (measured in the same run);
- ``gripper_lift_valid``: ``{hand: valid lifts}`` of the ``gripper_lift_trials`` trials each
  (what physics made of the same poses with each hand: a rate says nothing without it).

TIAGo's hand is always among those timed: it is the baseline.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from graspsim.assets.grippers import DEFAULT_GRIPPER, GRIPPERS, get_gripper
from graspsim.assets.objects import get_object
from graspsim.bench.progress import Report
from graspsim.config import DEFAULT, Config
from graspsim.sampling import sample_grasps
from graspsim.sampling.antipodal import contact_depth_range
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.trial import run_lift

DEFAULT_OBJECTS = ("coke_can", "mug_classic", "glass_tumbler")
QUICK_OBJECTS = ("coke_can",)
FULL, QUICK = 12, 4  # lift trials per object and hand


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    quick: bool = False,
    report: Report | None = None,
    grippers: Sequence[str] | None = None,
    config: Config = DEFAULT,
) -> dict[str, Any]:
    """The figures (module docstring) for ``grippers`` (default: every built-in hand)."""
    names = [DEFAULT_GRIPPER.name] + [
        n for n in (grippers or list(GRIPPERS)) if n != DEFAULT_GRIPPER.name
    ]
    hands = [get_gripper(n) for n in names]
    if object_name:
        objects = tuple(part.strip() for part in object_name.split(",") if part.strip())
    else:
        objects = QUICK_OBJECTS if quick else DEFAULT_OBJECTS
    per_object = trials or (QUICK if quick else FULL)
    settings = config.sampler
    widest = min(h.max_opening_m for h in hands) - settings.width_clearance_m
    seconds = dict.fromkeys(names, 0.0)
    valid = dict.fromkeys(names, 0)
    total = len(objects) * per_object * len(hands)
    done = 0
    count = 0
    for name in objects:
        record = get_object(name)
        worlds = [TrialWorld.build(record, config, gripper=hand) for hand in hands]
        sampler = min(range(len(hands)), key=lambda i: contact_depth_range(settings, hands[i]))
        sampled = sample_grasps(
            record, 4 * per_object, seed=seed, config=config, world=worlds[sampler]
        )
        poses = [p for p, w in zip(sampled.poses, sampled.widths_m, strict=True) if w <= widest]
        poses = poses[:per_object]
        count += len(poses)
        for k, pose in enumerate(poses):
            for j in range(len(hands)):
                i = (j + k) % len(hands)
                start = time.process_time()
                result = run_lift(worlds[i], pose)
                seconds[names[i]] += time.process_time() - start
                valid[names[i]] += bool(result.verdict.valid)
                done += 1
                if report is not None:
                    report(done, total, f"{name} · {names[i]}")
    rates = {n: round(count / seconds[n], 2) if seconds[n] else None for n in names}
    base = rates[DEFAULT_GRIPPER.name]
    return {
        "gripper_lift_trials": count,
        "gripper_lift_trials_per_s": rates,
        "gripper_lift_rate_vs_tiago": {
            n: round(r / base, 3) if r and base else None for n, r in rates.items()
        },
        "gripper_lift_valid": valid,
    }
