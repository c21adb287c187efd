"""The learning curve: the vote's balanced accuracy on fixed held-out objects and families against
the number of objects it may learn from.

One dataset (the cluster run's, docs/benchmarks.md) is cut into libraries of growing size: the 22
built-ins first, then the generated instances in a seeded order that keeps every family in every
library (round-robin over the families). The real meshes (``real_*``) are never trained on.
For each library size, feature set and seed, three splits, their test parts fixed across sizes:

- object: the six built-ins of the study (``HOLD_OUT``) and every real mesh are the test part;
- family: mugs and bowls are the test part, the built-in and real ones alone (the generated mugs
  and bowls are left out of the library, so that the test part does not grow with it);
- random: 80/20 of the library's grasps (its test part grows with the library).

Then, with the largest library's object-split model, ``graspsim label --verify`` on every real
mesh and action: the share of the top 10 that physics confirms. With ``--robust FILE`` (the
object split's test objects labelled again with ``generate --perturb K``, same seed, so the same
grasps), that model is scored against the robust labels too, and apart on the borderline grasps
(perturbed worlds that disagree): how much of its error is label noise near a threshold.

    python experiments/learning_curve.py --data cluster.h5 [more.h5 ...] --sizes 22,72,172,all \\
        --features geometric,contact --seeds 0 --report curve.json

The section "Learning curve" of docs/study.md reads its report.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import graspsim  # noqa: F401  (first: chooses the GL backend)
from graspsim import dataset
from graspsim.learn.persist import save_model
from graspsim.learn.splits import make_split
from graspsim.learn.table import LabelledTable
from graspsim.learn.train import train

HOLD_OUT = ("can_slim", "cup_small", "mug_tall", "glass_highball", "bottle_wine", "pot_small")
HELD_FAMILIES = ("mug", "bowl")
SPLITS = ("object", "family", "random")


def library_order(table: LabelledTable, seed: int) -> list[str]:
    """Built-ins first, then generated instances round-robin over families (seeded)."""
    family_of = dict(zip(table.rows["object"], table.rows["family"], strict=False))
    names = sorted(family_of)
    builtins = [n for n in names if not n.startswith(("gen", "real_"))]
    rng = np.random.default_rng(seed)
    by_family: dict[str, list[str]] = {}
    for name in names:
        if name.startswith("gen"):
            by_family.setdefault(family_of[name], []).append(name)
    queues = {f: list(rng.permutation(v)) for f, v in sorted(by_family.items())}
    generated: list[str] = []
    while any(queues.values()):
        for queue in queues.values():
            if queue:
                generated.append(str(queue.pop(0)))
    return builtins + generated


def subset(table: LabelledTable, names: set[str]) -> LabelledTable:
    rows = table.rows[table.rows["object"].isin(names)].reset_index(drop=True)
    return LabelledTable(rows, table.actions, table.sha256, table.target,
                         table.valid_threshold, table.hands)  # fmt: skip


def split_table(table: LabelledTable, library: list[str], split: str):
    """The rows a split sees for ``library``, and its test groups (None: drawn)."""
    real = [n for n in table.objects if n.startswith("real_")]
    if split == "object":
        return subset(table, set(library) | set(real)), [*HOLD_OUT, *real]
    if split == "family":
        families = dict(zip(table.rows["object"], table.rows["family"], strict=False))
        # The held-out families' built-in and real objects; never a generated one (the test
        # part stays the same) nor a real mesh of another family (real meshes are never learnt).
        kept = {n for n in library if families[n] not in HELD_FAMILIES or not n.startswith("gen")}
        kept |= {n for n in real if families[n] in HELD_FAMILIES}
        return subset(table, kept), list(HELD_FAMILIES)
    return subset(table, set(library)), None


def training_objects(result: dict, table: LabelledTable, test) -> int:
    if test is None:
        return len(table.objects)
    column = "object" if result["split"] == "object" else "family"
    return int(table.rows.loc[~table.rows[column].isin(test), "object"].nunique())


def by_family(model, table: LabelledTable, split: str, seed: int, test) -> dict:
    """The vote on each family of the test part: rows, valid share, called-valid share, accuracy
    (and balanced accuracy where the family has both labels), so a split's shortfall has a name."""
    rows = table.without_actions(list(table.single_class_actions())).rows
    test_rows = rows.iloc[make_split(rows, split, seed, test_groups=test).test]
    out = {}
    for family, part in test_rows.groupby("family"):
        vote = model.evaluate(part)["vote"]
        called = vote["confusion"][0][1] + vote["confusion"][1][1]
        out[str(family)] = {
            "rows": len(part),
            "valid_share": round(float(part["valid"].mean()), 3),
            "called_valid_share": round(called / len(part), 3),
            "accuracy": vote["accuracy"],
            **(
                {"balanced_accuracy": vote["balanced_accuracy"]}
                if part["valid"].nunique() > 1
                else {}
            ),
        }
    return out


def verify_real(model_dir: Path, real: list[str], actions: list[str]) -> list[dict]:
    out = []
    for name in real:
        for action in actions:
            command = [sys.executable, "-m", "graspsim", "label", str(model_dir),
                       "--object", name, "--action", action, "-n", "200", "--top", "10",
                       "--verify", "--json"]  # fmt: skip
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode != 0:
                out.append({"object": name, "action": action, "error": done.stderr.strip()})
                continue
            verified = json.loads(done.stdout).get("verified", {})
            out.append({"object": name, "action": action,
                        "confirmed": verified.get("confirmed", 0),
                        "checked": verified.get("checked", 0)})  # fmt: skip
            print(json.dumps(out[-1]), file=sys.stderr, flush=True)
    return out


def label_noise(model, path: Path, feature: str) -> dict:
    """The model on the robust file's rows: against nominal and robust labels, and on the
    decided (every world agrees) and borderline (worlds disagree) grasps apart."""
    table = LabelledTable.from_dataset(dataset.open(path), contact=feature == "contact")
    robust = LabelledTable.from_dataset(dataset.open(path), target="robust").rows
    rows = table.rows
    rate = robust["robust_successes"] / robust["robust_trials"].clip(lower=1)
    borderline = ((rate > 0) & (rate < 1)).to_numpy()
    out = {"rows": len(rows), "borderline_rows": int(borderline.sum())}
    out["nominal"] = model.evaluate(rows)["vote"]
    out["robust"] = model.evaluate(rows.assign(valid=robust["robust_valid"].to_numpy()))["vote"]
    for name, mask in (("decided", ~borderline), ("borderline", borderline)):
        if mask.any() and len(set(rows["valid"][mask])) > 1:
            out[name] = model.evaluate(rows[mask])["vote"]
    out["nominal_robust_disagree"] = int((rows["valid"] != robust["robust_valid"]).sum())
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--data",
        type=Path,
        nargs="+",
        required=True,
        help="one or more datasets (the same actions), learnt from as one",
    )
    parser.add_argument("--sizes", default="22,72,172,all")
    parser.add_argument("--features", default="geometric,contact")
    parser.add_argument("--seeds", default="0")
    parser.add_argument("--splits", default=",".join(SPLITS))
    parser.add_argument("--order-seed", type=int, default=0)
    parser.add_argument(
        "--folds", type=int, default=1, help="validation folds (train --validation-folds)"
    )
    parser.add_argument("--report", type=Path, required=True)
    parser.add_argument("--no-verify", action="store_true")
    parser.add_argument("--robust", type=Path, help="the test objects under --perturb K")
    args = parser.parse_args()

    features = args.features.split(",")
    opened = [dataset.open(path) for path in args.data]
    start = time.perf_counter()
    tables = {
        f: LabelledTable.concat(
            [LabelledTable.from_dataset(ds, contact=f == "contact") for ds in opened]
        )
        for f in features
    }
    feature_s = time.perf_counter() - start
    first = tables[features[0]]
    order = library_order(first, args.order_seed)
    sizes = [len(order) if s == "all" else int(s) for s in args.sizes.split(",")]
    rows, largest = [], None
    for size in sizes:
        library = order[:size]
        for feature in features:
            for split in args.splits.split(","):
                for seed in map(int, args.seeds.split(",")):
                    table, test = split_table(tables[feature], library, split)
                    t0 = time.perf_counter()
                    model, result = train(table, feature, split, seed, test_groups=test,
                                          folds=args.folds)  # fmt: skip
                    vote = result["vote"]
                    rows.append({"library": size, "features": feature, "split": split,
                                 "seed": seed, "folds": args.folds, "training_objects":
                                 training_objects(result, table, test),
                                 "test_rows": vote["rows"], "accuracy": vote["accuracy"],
                                 "balanced_accuracy": vote["balanced_accuracy"],
                                 "selected": result["selected"],
                                 "models": {name: m["balanced_accuracy"] for name, m in
                                            result["models"].items()},
                                 "per_action": {a: v["balanced_accuracy"] for a, v in
                                                vote.get("per_action", {}).items()},
                                 "by_family": by_family(model, table, split, seed, test),
                                 "seconds": round(time.perf_counter() - t0, 1)})  # fmt: skip
                    print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
                    if size == sizes[-1] and split == "object" and feature == features[0]:
                        largest = model
    report = {"data": [str(path) for path in args.data], "objects": len(order),
              "actions": list(first.actions), "feature_seconds": round(feature_s, 1),
              "rows": rows}  # fmt: skip
    args.report.write_text(json.dumps(report, indent=1))  # the curve, before the slow checks
    real = [n for n in first.objects if n.startswith("real_")]
    if largest is not None and real and not args.no_verify:
        with tempfile.TemporaryDirectory() as tmp:
            save_model(largest, Path(tmp) / "model")
            report["verify_real"] = verify_real(Path(tmp) / "model", real, list(first.actions))
    if largest is not None and args.robust is not None:
        report["label_noise"] = label_noise(largest, args.robust, features[0])
    args.report.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
