"""Which stopping rule for adaptive K: every label of seeded antipodal grasps in all K = 8
perturbed worlds of two seeds, then each rule replayed on those outcomes.

    python experiments/adaptive_k.py --out out/adaptive_k.json   # simulate (minutes), report
    python experiments/adaptive_k.py --from out/adaptive_k.json  # report only

Each grasp is labelled nominally and in all 8 worlds of seeds 0 and 1 (lift and the five
actions; per world and label, the verdict and the physics steps). A rule
(:class:`graspsim.sim.perturb.StoppingRule` with ``min_trials`` m, the nominal verdict a vote
or not) is then replayed on seed 0's outcomes in world order, rolling a world out only for the
labels it leaves open, exactly as :func:`graspsim.sim.perturb.robust_labels` does (world k's
outcome of a label does not depend on which other labels share its lift, tests/test_perturb.py).
Reported per rule: the cost ratio ``(nominal + perturbed steps) / nominal steps`` (a perturbed
world's settling included), the worlds per label, the agreement with all 8 worlds, and the
agreement of the rule's verdicts under the two seeds; then every label that is not 8 of 8 or
0 of 8 under both seeds. ``docs/benchmarks.md`` (section *Robust labels*) quotes the report.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from graspsim.assets.objects import get_object
from graspsim.config import PerturbationConfig
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import LABELS
from graspsim.sim.label import label_in_world
from graspsim.sim.perturb import StoppingRule, perturbed_labels, settle_steps
from graspsim.sim.results import LabelResult

K = 8
OBJECTS = {"coke_can": 8, "mug_classic": 4, "glass_tumbler": 4}
RULES = ((2, True), (2, False), (3, True), (3, False), (K + 1, False))  # (min_trials, vote)


def _steps(result: LabelResult) -> dict[str, int]:
    return {"lift": result.lift.metrics.simulated_steps,
            **{a: r.simulated_steps for a, r in result.actions.items()}}  # fmt: skip


def simulate(objects: dict[str, int]) -> list[dict[str, Any]]:
    rows = []
    for name, count in objects.items():
        record = get_object(name)
        world = TrialWorld.build(record)
        settle = settle_steps(world)
        for index, pose in enumerate(sample_grasps(record, count, seed=0, world=world).poses):
            nominal = label_in_world(world, pose, LABELS)
            row: dict[str, Any] = {
                "object": name, "grasp": index, "settle_steps": settle,
                "nominal": {a: v.valid for a, v in nominal.verdicts().items()},
                "nominal_steps": _steps(nominal), "seeds": {},
            }  # fmt: skip
            for seed in (0, 1):
                config = PerturbationConfig(trials=K, seed=seed, adaptive=False)
                row["seeds"][str(seed)] = [
                    {"valid": {a: v.valid for a, v in r.verdicts().items()}, "steps": _steps(r)}
                    for _, r in perturbed_labels(world, pose, LABELS, config)
                ]
            rows.append(row)
            print(f"{name} grasp {index}: simulated", flush=True)
    return rows


def replay(
    rule: StoppingRule, row: dict[str, Any], seed: str, vote: bool
) -> tuple[dict[str, bool], int, int]:
    """The rule's verdict per label on ``row``'s worlds of ``seed``, the steps it costs and the
    worlds it rolls out, summed over the labels."""
    counts = {a: [0, 0] for a in LABELS}
    steps = 0
    for world in row["seeds"][seed]:
        open_ = [
            a for a in LABELS
            if rule.verdict(*counts[a], row["nominal"][a] if vote else None) is None
        ]  # fmt: skip
        if not open_:
            break
        steps += row["settle_steps"] + world["steps"]["lift"]
        steps += sum(world["steps"][a] for a in open_ if a != "lift")
        for a in open_:
            counts[a][0] += world["valid"][a]
            counts[a][1] += 1
    verdicts = {a: s / n >= rule.threshold for a, (s, n) in counts.items()}
    return verdicts, steps, sum(n for _, n in counts.values())


def report(rows: list[dict[str, Any]]) -> None:
    nominal = sum(sum(row["nominal_steps"].values()) for row in rows)
    labels = len(rows) * len(LABELS)
    print(f"{len(rows)} grasps, {labels} labels, K = {K}")
    print("| min_trials | nominal votes | cost ratio | worlds per label | agreement with all K "
          "| retest agreement |")  # fmt: skip
    print("|---:|---|---:|---:|---:|---:|")
    for m, vote in RULES:
        rule = StoppingRule(K, 0.8, m)
        spent = agree = retest = rolled = 0
        for row in rows:
            mine, steps, worlds = replay(rule, row, "0", vote)
            other, _, _ = replay(rule, row, "1", vote)
            spent, rolled = spent + steps, rolled + worlds
            full = {a: sum(w["valid"][a] for w in row["seeds"]["0"]) >= rule.need for a in LABELS}
            agree += sum(mine[a] == full[a] for a in LABELS)
            retest += sum(mine[a] == other[a] for a in LABELS)
        print(f"| {m if m <= K else 'exact'} | {'yes' if vote else 'no'} | "
              f"{(nominal + spent) / nominal:.2f} | {rolled / labels:.2f} | {agree}/{labels} = "
              f"{agree / labels:.3f} | {retest / labels:.3f} |")  # fmt: skip
    print("\nlabels not 8/8 or 0/8 under both seeds (nominal, seed 0, seed 1):")
    for row in rows:
        for a in LABELS:
            runs = ["".join("1" if w["valid"][a] else "0" for w in row["seeds"][s]) for s in "01"]
            if any(r not in ("1" * K, "0" * K) for r in runs):
                print(
                    f"  {row['object']} grasp {row['grasp']} {a}: "
                    f"{'valid' if row['nominal'][a] else 'invalid'}, {runs[0]}, {runs[1]}"
                )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the simulated outcomes here (JSON)")
    parser.add_argument("--from", dest="source", type=Path, help="report on these outcomes")
    args = parser.parse_args()
    if args.source:
        rows = json.loads(args.source.read_text())
    else:
        rows = simulate(OBJECTS)
        if args.out:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            args.out.write_text(json.dumps(rows))
    report(rows)


if __name__ == "__main__":
    main()
