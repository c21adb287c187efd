"""F trained on nominal against F trained on robust labels, both scored against robust labels.

    python experiments/robust_study.py --data /tmp/robust.h5          # generates it if absent
    python experiments/robust_study.py --data /tmp/robust.h5 --objects coke_can,mug_classic,\\
        glass_tumbler,cup_small,bottle_beer,can_slim --grasps-per-object 12 --perturb 8

1. ``graspsim generate --perturb K`` labels every grasp nominally (``labels/<action>``) and in K
   perturbed worlds (``robust/<action>/...``; valid when the success rate reaches the file's
   ``perturbation.valid_threshold``), unless ``--data`` exists already;
2. both tables are built from the one file (:class:`~graspsim.learn.table.LabelledTable`,
   ``target="nominal"`` and ``"robust"``: the same rows, only ``valid`` differs), keeping the
   actions with both classes under both targets;
3. for each split (``random``: grasps held out, ``object``: whole objects held out) and each seed,
   the split is drawn once and its test groups are given to every variant, so all of them are fit
   and scored on the same rows: F of nominal labels, F of robust labels unweighted, and F of
   robust labels weighted by label confidence (``graspsim train --target robust``);
4. every variant's hard vote (and the best single classifier) is scored on the test rows against
   the robust labels, and against the nominal ones for reference.

"Flips" are the test rows whose nominal label is not their robust label: a nominal F that
predicted the nominal label perfectly would score ``1 - flips`` against robust labels, so where
flips are many, nominal labels put a ceiling on the robust accuracy that robust training can lift.
The section is written into docs/study.md (``docs_sections.write_section``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from docs_sections import write_section

import graspsim  # noqa: F401  (first: chooses the GL backend)
from graspsim.bench import cpu_model

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "study.md"
HEADING = "## Robust labels: F of nominal labels against F of robust labels"
SPLITS = ("random", "object")
VARIANTS = {  # name: (the table's target, weighting)
    "nominal": ("nominal", "none"),
    "robust, unweighted": ("robust", "none"),
    "robust, weighted": ("robust", "confidence"),
}


def generate_args(args: argparse.Namespace) -> list[str]:
    return [
        "generate", "--objects", args.objects, "--grasps-per-object", str(args.grasps_per_object),
        "--sampler", "mixed", "--actions", "all", "--perturb", str(args.perturb),
        "--perturb-seed", str(args.perturb_seed), "--seed", str(args.seed), "--out",
        str(args.data),
    ]  # fmt: skip


def generate(args: argparse.Namespace) -> float | None:
    """Label the dataset unless it exists; the seconds it took (None: reused)."""
    if args.data.exists():
        print(f"reusing {args.data}", file=sys.stderr)
        return None
    argv = [sys.executable, "-m", "graspsim", *generate_args(args), "--workers",
            str(args.workers), "--json"]  # fmt: skip
    done = subprocess.run(argv, check=True, text=True, stdout=subprocess.PIPE)
    return float(json.loads(done.stdout)["seconds"])


def tables(ds):
    """The nominal and the robust table of ``ds`` over the actions with two classes in both."""
    from graspsim.learn.table import LabelledTable

    nominal = LabelledTable.from_dataset(ds, target="nominal")
    robust = LabelledTable.from_dataset(ds, target="robust")
    dropped = sorted(set(nominal.single_class_actions()) | set(robust.single_class_actions()))
    return nominal.without_actions(dropped), robust.without_actions(dropped), dropped


def flips(rows) -> dict:
    """Overall and per action: the share of rows whose nominal label is not the robust one, and
    the share whose perturbed worlds disagree among themselves (0 < successes < trials)."""
    flipped = (rows["nominal_valid"] != rows["robust_valid"]).to_numpy()
    mixed = (rows["robust_successes"] > 0) & (rows["robust_successes"] < rows["robust_trials"])
    mixed = mixed.to_numpy()
    actions = rows["action"].to_numpy()
    out = {"all": {"flips": float(flipped.mean()), "mixed": float(mixed.mean()), "rows": len(rows)}}
    for action in dict.fromkeys(actions.tolist()):
        m = actions == action
        out[action] = {
            "flips": float(flipped[m].mean()),
            "mixed": float(mixed[m].mean()),
            "rows": int(m.sum()),
        }
    return out


def run(nominal, robust, split: str, seed: int) -> dict:
    """All variants on one split and seed: their test scores against both labels."""
    from graspsim.errors import InputError
    from graspsim.learn.splits import make_split
    from graspsim.learn.train import train

    parts = make_split(robust.rows, split, seed)
    test_groups = parts.groups(robust.rows, "test")
    test_rows = {"robust": robust.rows.iloc[parts.test], "nominal": nominal.rows.iloc[parts.test]}
    out: dict[str, Any] = {
        "seed": seed,
        "flips": flips(robust.rows.iloc[parts.test]),
        "variants": {},
    }
    if split == "object":
        out["test_objects"] = sorted(set(test_groups))
    for name, (target, weighting) in VARIANTS.items():
        table = robust if target == "robust" else nominal
        start = time.perf_counter()
        try:
            model, _ = train(table, "geometric", split, seed, test_groups, weighting=weighting)
        except InputError as exc:  # e.g. a part with a single class under one target
            print(f"{split}/{seed} {name}: not run: {exc}", file=sys.stderr)
            return {"error": f"{name}: {exc}", "seed": seed}
        scored = {label: model.evaluate(rows) for label, rows in test_rows.items()}
        out["variants"][name] = {
            "selected": model.selected,
            "seconds": time.perf_counter() - start,
            **{
                label: {
                    "vote": result["vote"],
                    "best": max(result["models"].values(), key=lambda r: r["accuracy"]),
                }
                for label, result in scored.items()
            },
        }
        vote = scored["robust"]["vote"]
        print(
            f"{split}/{seed} {name}: vs robust acc {vote['accuracy']:.3f} "
            f"bal {vote['balanced_accuracy']:.3f}",
            file=sys.stderr,
        )
    return out


# --------------------------------------------------------------------------- the document


def pct(values) -> str:
    """Mean ± sd over seeds, in %."""
    values = 100 * np.asarray(values, dtype=float)
    return (
        f"{values.mean():.1f}" if len(values) == 1 else f"{values.mean():.1f} ± {values.std():.1f}"
    )


def _gather(runs: list[dict], variant: str, label: str, metric: str, action=None) -> list:
    figures = []
    for r in runs:
        vote = r["variants"][variant][label]["vote"]
        figures.append(vote[metric] if action is None else vote["per_action"][action][metric])
    return figures


def cpu() -> str:
    """The CPU's model name and core count (as the benches print it)."""
    import os

    return f"{cpu_model()}, {os.cpu_count()} cores"


def document(ds, results: dict, args, seconds: float | None, dropped: list[str]) -> str:
    perturbation = ds.sim_config.perturbation
    # From the file's own record: a graspsim without adaptive K does not know the key.
    recorded = ds.config.get("sim", {}).get("perturbation", {})
    adaptive = {True: "on", False: "off"}.get(recorded.get("adaptive"), "not recorded")
    rows_all = results["all_rows"]
    robust_trials = rows_all["mean_trials"]
    command = "graspsim " + " ".join(generate_args(args)) + " --workers 2"
    lines = [
        HEADING,
        "",
        f"`python experiments/robust_study.py --data {args.data} --seeds "
        f"{','.join(map(str, args.seeds))}` (geometric features; "
        f"{datetime.date.today().isoformat()}, {cpu()}). "
        f"The data: `{command}`: {len(ds)} grasps of {len(ds.objects)} objects "
        f"({', '.join(ds.object_names)}), labelled for {', '.join(ds.actions)}, each grasp also "
        f"in up to K = {perturbation.trials} perturbed worlds (adaptive K {adaptive}: "
        f"{robust_trials:.1f} worlds per row on "
        f"average; robustly valid at a success rate >= {perturbation.valid_threshold:g})"
        + (f"; labelling took {seconds:.0f} s" if seconds else "")
        + "."
        + (
            f" Left out (a single class under one target): {', '.join(dropped)}." if dropped else ""
        ),
        "",
        "Three variants, fit and scored on the same rows of the same split (the split is drawn "
        "once per seed and its test groups given to all three): **nominal** (F of "
        "`labels/<action>`, today's `train`), **robust, unweighted** (F of "
        "`robust/<action>/valid`), **robust, weighted** (`train --target robust`: rows weighted "
        "by how far their rate lies from the threshold, normalised per class; LDA and KNN take "
        "no weights). Each is scored against the **robust** labels of the test rows (the vote "
        "of its three; mean ± sd over seeds, %), and against the nominal labels for reference. "
        "*Flips*: test rows whose nominal label is not their robust label; *mixed*: rows whose "
        "perturbed worlds disagree (0 < successes < trials).",
        "",
    ]
    for split in SPLITS:
        runs = [r for r in results["splits"][split] if "error" not in r]
        failed = [r for r in results["splits"][split] if "error" in r]
        what = "grasps held out" if split == "random" else "whole objects held out"
        lines += [f"### {split} split ({what})", ""]
        for r in failed:
            lines += [f"Seed {r['seed']} not run: {r['error']}", ""]
        if not runs:
            continue
        if split == "object":
            held = ["/".join(r["test_objects"]) for r in runs]
            lines += ["Test objects per seed: " + "; ".join(held) + ".", ""]
        flipped = [r["flips"]["all"]["flips"] for r in runs]
        mixed = [r["flips"]["all"]["mixed"] for r in runs]
        lines += [
            f"Test rows per seed: {runs[0]['flips']['all']['rows']}; flips {pct(flipped)} %, "
            f"mixed {pct(mixed)} %, so a perfect nominal F would score "
            f"{pct([1 - f for f in flipped])} % against robust labels.",
            "",
            "| F trained on | vs robust: acc | bal. acc | vs nominal: acc | bal. acc |",
            "|---|---:|---:|---:|---:|",
        ]
        for variant in VARIANTS:
            cells = [
                pct(_gather(runs, variant, label, metric))
                for label in ("robust", "nominal")
                for metric in ("accuracy", "balanced_accuracy")
            ]
            lines.append(f"| {variant} | " + " | ".join(cells) + " |")
        actions = list(runs[0]["flips"])[1:]
        lines += [
            "",
            "Per action, against robust labels (vote accuracy, %; flips of the test rows):",
            "",
            "| action | flips | mixed | " + " | ".join(VARIANTS) + " |",
            "|---|---:|---:|" + "---:|" * len(VARIANTS),
        ]
        for action in actions:
            cells = [
                pct([r["flips"][action]["flips"] for r in runs]),
                pct([r["flips"][action]["mixed"] for r in runs]),
                *(pct(_gather(runs, v, "robust", "accuracy", action)) for v in VARIANTS),
            ]
            lines.append(f"| {action} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += [results["reading"], ""]
    return "\n".join(lines)


def reading(results: dict) -> str:
    """What the numbers say, computed from them (no figure is typed in)."""
    text = ["**Reading.**"]
    for split in SPLITS:
        runs = [r for r in results["splits"][split] if "error" not in r]
        if not runs:
            continue

        def mean(variant: str, metric: str = "accuracy", runs=runs) -> float:
            return 100 * float(np.mean(_gather(runs, variant, "robust", metric)))

        nominal, weighted = mean("nominal"), mean("robust, weighted")
        unweighted = mean("robust, unweighted")
        flipped = 100 * float(np.mean([r["flips"]["all"]["flips"] for r in runs]))
        gains = [
            a - b
            for a, b in zip(
                _gather(runs, "robust, weighted", "robust", "accuracy"),
                _gather(runs, "nominal", "robust", "accuracy"),
                strict=True,
            )
        ]
        rises = sum(g > 0 for g in gains)
        spread = 100 * float(np.std(gains))
        noise = (
            f"within the spread between seeds (sd {spread:.1f})"
            if abs(weighted - nominal) <= spread
            else f"beyond the spread between seeds (sd {spread:.1f})"
        )
        # How far the nominal F stays below what its labels' flips would allow it.
        below_ceiling = 100 - flipped - nominal
        ceiling = (
            "so flips were the ceiling"
            if below_ceiling < flipped
            else f"so flips were not the ceiling: nominal F stays {below_ceiling:.1f} points "
            f"below the {100 - flipped:.1f} % a perfect nominal F would reach"
        )
        text.append(
            f"On the {split} split, against robust labels, F of robust labels scores "
            f"{weighted:.1f} % weighted and {unweighted:.1f} % unweighted against {nominal:.1f} % "
            f"for F of nominal labels ({weighted - nominal:+.1f} points, {noise}; higher on "
            f"{rises} of {len(gains)} seeds), with {flipped:.1f} % of the test rows flipped, "
            f"{ceiling}; balanced accuracy {mean('robust, weighted', 'balanced_accuracy'):.1f} "
            f"against {mean('nominal', 'balanced_accuracy'):.1f}."
        )
    return " ".join(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="the dataset (made if absent)")
    parser.add_argument(
        "--objects", default="coke_can,mug_classic,glass_tumbler,cup_small,bottle_beer,can_slim"
    )
    parser.add_argument("--grasps-per-object", type=int, default=12)
    parser.add_argument("--perturb", type=int, default=8)
    parser.add_argument("--perturb-seed", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0, help="the dataset's seed")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--seeds", type=lambda s: [int(v) for v in s.split(",")], default=[0, 1, 2],
        help="split seeds (comma list)",
    )  # fmt: skip
    parser.add_argument("--seconds", type=float, default=None, help="labelling time to report")
    parser.add_argument("--json", type=Path, default=None, help="also write the figures here")
    parser.add_argument("--no-doc", action="store_true", help="do not write docs/study.md")
    parser.add_argument(
        "--from-json", type=Path, default=None, help="rewrite the section from an earlier --json"
    )
    args = parser.parse_args()

    from graspsim import dataset

    seconds = generate(args) or args.seconds
    ds = dataset.open(args.data)
    if args.from_json:  # the figures of an earlier run: rewrite the section only
        results = json.loads(args.from_json.read_text())
        dropped = results["dropped"]
    else:
        nominal, robust, dropped = tables(ds)
        results = {
            "all_rows": {
                **flips(robust.rows)["all"],
                "mean_trials": float(robust.rows["robust_trials"].mean()),
            },
            "splits": {s: [run(nominal, robust, s, seed) for seed in args.seeds] for s in SPLITS},
            "dropped": dropped,
        }
    results["reading"] = reading(results)
    print(results["reading"], file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2, default=float) + "\n")
    if not args.no_doc:
        write_section(DOC, HEADING, document(ds, results, args, seconds, dropped))
        print(f"wrote {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main()
