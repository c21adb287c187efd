"""Robust labels: adaptive K against all K worlds, two seeds, and the nominal label, in one run.

For each object (the labelling section's: the coke can, the classic mug and the tumbler),
antipodal grasps are sampled once (seeded) and each is labelled for lift and the five actions
four ways, back to back: nominally (:func:`~graspsim.sim.label.label_in_world`); adaptively in
up to K = 8 perturbed worlds of seed S (:func:`~graspsim.sim.perturb.robust_labels`, the
default :class:`~graspsim.sim.perturb.StoppingRule`, the nominal labels a vote in it, as
``trial`` and ``generate`` label); in all K worlds of seed S (adaptive off); and adaptively in
the worlds of seed S + 1. Steps are physics steps as the results carry them
(``simulated_steps`` of the lift, approach and close included, and of every rollout) plus, for
a perturbed world, the settling of its start; times are process (CPU) times.

- ``robust_cost_ratio``: ``(nominal + adaptive steps) / nominal steps``, summed over the grasps:
  what a dataset with robust labels costs against one without (target <= 3);
  ``robust_cost_ratio_full_k``: the same with all K worlds; ``robust_cpu_ratio``: the adaptive
  ratio in process time (a rollout with simulated particles costs more per step);
- ``robust_worlds_per_label``: the worlds an adaptive label was rolled out in, on average (of K);
  ``robust_all_k_share``: the share of labels that got all K;
- ``robust_full_k_agreement``: the share of (grasp, label) robust verdicts on which adaptive K
  and all K agree (target >= 0.98); ``robust_disagreements`` lists the others;
- ``robust_retest_agreement``: adaptive verdicts under seeds S and S + 1 (target >= 0.97);
  ``robust_retest_disagreements`` lists the others;
- ``nominal_retest_agreement``: the nominal verdict against perturbed world 0's alone (of the
  all-K run), what a single real execution would confirm;
- ``robust_nominal_agreement``: the nominal verdict against the all-K robust one;
- counts: ``robust_grasps``, ``robust_labels_compared`` (grasps x 6), ``robust_k``,
  ``robust_min_trials``.

The full run: 4 grasps on each of the three objects, all six labels (72 labels compared); the
quick run (``quick=True``): 1 grasp of the coke can, lift, clean and push (3 labels), the same
figures measured the same way.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

from graspsim.assets.objects import get_object
from graspsim.bench.labelling import DEFAULT_OBJECTS, QUICK_OBJECTS
from graspsim.bench.progress import Report
from graspsim.config import DEFAULT, Config
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import LABELS
from graspsim.sim.label import label_in_world
from graspsim.sim.perturb import RobustTally, robust_labels

K = 8
FULL_GRASPS = 4  # per object
QUICK_GRASPS = 1
# The quick run's labels: lift and the two cheapest rollouts (rigid, no particles), so that the
# all-K reference (8 worlds) fits the README's main job.
QUICK_LABELS = ("lift", "clean", "push")


def _verdicts(tally: RobustTally) -> dict[str, bool]:
    return {label: rate.valid for label, rate in tally.rates().items()}


def _share(count: int, total: int) -> float:
    return round(count / total, 4) if total else float("nan")


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    quick: bool = False,
    report: Report | None = None,
    config: Config = DEFAULT,
    worlds: int = K,
    labels: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """The figures (module docstring). ``object_name`` may be a comma list (None: the full or
    the quick run's objects); :data:`FULL_GRASPS` or :data:`QUICK_GRASPS` grasps per object,
    at most ``trials`` (the bench's lift trials, which cap them as they cap the labelled grasps);
    ``worlds``: K; ``seed`` seeds the grasps and is S; ``labels``: lift and the actions (None:
    all six, :data:`QUICK_LABELS` in the quick run)."""
    names = (
        tuple(object_name.split(","))
        if object_name
        else (QUICK_OBJECTS if quick else DEFAULT_OBJECTS)
    )
    per_object = QUICK_GRASPS if quick else FULL_GRASPS
    per_object = per_object if trials is None else min(per_object, trials)
    labels = labels or (QUICK_LABELS if quick else LABELS)
    report = report or (lambda done, total, what: None)
    base = dataclasses.replace(config.perturbation, trials=worlds, seed=seed)
    settings = {
        "adaptive": base,
        "full": dataclasses.replace(base, adaptive=False),
        "retest": dataclasses.replace(base, seed=seed + 1),
    }
    steps = dict.fromkeys(("nominal", *settings), 0)
    seconds = dict.fromkeys(("nominal", *settings), 0.0)
    compared = agree_full = agree_retest = agree_world0 = agree_nominal = 0
    rolled = all_k = grasps_done = 0
    disagreements: list[str] = []
    retest_disagreements: list[str] = []
    total, done = len(names) * per_object * 4, 0
    for number, name in enumerate(names, start=1):
        record = get_object(name)
        world = TrialWorld.build(record, config)
        grasps = sample_grasps(record, per_object, seed=seed, world=world)
        for index, pose in enumerate(grasps.poses):
            started = time.process_time()
            nominal = label_in_world(world, pose, labels)
            seconds["nominal"] += time.process_time() - started
            steps["nominal"] += nominal.simulated_steps
            done += 1
            report(done, total, f"{name}: grasp {index + 1}/{len(grasps)}, nominal")
            tallies: dict[str, RobustTally] = {}
            for run_name, perturbation in settings.items():
                started = time.process_time()
                tallies[run_name] = robust_labels(world, pose, labels, perturbation, nominal)
                seconds[run_name] += time.process_time() - started
                steps[run_name] += tallies[run_name].simulated_steps
                done += 1
                report(done, total, f"{name}: grasp {index + 1}/{len(grasps)}, {run_name}")
            adaptive, full = _verdicts(tallies["adaptive"]), _verdicts(tallies["full"])
            retest = _verdicts(tallies["retest"])
            world0 = {a: outcomes[0] for a, outcomes in tallies["full"].outcomes.items()}
            for label, verdict in nominal.verdicts().items():
                compared += 1
                agree_full += adaptive[label] == full[label]
                agree_retest += adaptive[label] == retest[label]
                agree_world0 += verdict.valid == world0[label]
                agree_nominal += verdict.valid == full[label]
                rate = tallies["adaptive"].rate(label)
                rolled += rate.trials
                all_k += rate.trials == worlds
                whole, other = tallies["full"].rate(label), tallies["retest"].rate(label)
                where = f"{name} grasp {index} {label}: adaptive {rate.successes}/{rate.trials}"
                if adaptive[label] != full[label]:
                    disagreements.append(f"{where}, all K {whole.successes}/{whole.trials}")
                if adaptive[label] != retest[label]:
                    retest_disagreements.append(
                        f"{where}, seed {seed + 1} {other.successes}/{other.trials}"
                        f" (all K {whole.successes}/{whole.trials})"
                    )
            grasps_done += 1
        done = number * per_object * 4  # a sampler may have found fewer grasps
    nominal_steps = steps["nominal"] or 1
    return {
        "robust_objects": ",".join(names),
        "robust_k": worlds,
        "robust_min_trials": base.min_trials,
        "robust_grasps": grasps_done,
        "robust_labels_compared": compared,
        "robust_cost_ratio": round((steps["nominal"] + steps["adaptive"]) / nominal_steps, 3),
        "robust_cost_ratio_full_k": round((steps["nominal"] + steps["full"]) / nominal_steps, 3),
        "robust_cpu_ratio": round(
            (seconds["nominal"] + seconds["adaptive"]) / (seconds["nominal"] or 1e-9), 3
        ),
        "robust_worlds_per_label": round(rolled / compared, 3) if compared else float("nan"),
        "robust_all_k_share": _share(all_k, compared),
        "robust_full_k_agreement": _share(agree_full, compared),
        "robust_retest_agreement": _share(agree_retest, compared),
        "nominal_retest_agreement": _share(agree_world0, compared),
        "robust_nominal_agreement": _share(agree_nominal, compared),
        "robust_disagreements": disagreements,
        "robust_retest_disagreements": retest_disagreements,
        "robust_steps": steps,
    }
