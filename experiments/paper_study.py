"""The paper's study, end to end, on physics labels: writes docs/study.md and docs/study/*.png.

    python experiments/paper_study.py                        # the full study (hours of CPU)
    python experiments/paper_study.py --objects coke_can,can_slim,mug_classic,mug_tall,\\
        glass_tumbler,cup_small --grasps-per-object 24       # a small configuration

1. ``graspsim generate`` labels ``--grasps-per-object`` grasps of every object (antipodal with a
   ``--uniform-share`` of uniform ones) for lift and the five actions, seeded;
2. for both feature sets (``paper``, ``geometric``) and the three splits (``random``, ``object``,
   ``family``) the nine classifiers are trained, the three best chosen on validation and the
   votes scored on test (``graspsim.learn.train.train``, exactly what ``graspsim train`` runs);
3. the application phase on objects held out of training: the geometric model of the object
   split ranks ``--verify-sample`` antipodal grasps of each test object for each action and
   physics labels its top ``--verify-top`` (``graspsim label --verify``);
4. with ``--with-generated K``, ``graspsim objects generate FAMILY --count K`` adds K new
   instances of every family, a second dataset covers built-ins plus those, and the object and
   family splits are run again on it.

The dataset files are kept (``--data``); rerunning finishes them (``graspsim generate --resume``,
which refuses a file made with other physics settings), or, with ``--reuse-data``, takes them as
they are, so the document can be rewritten without labelling anything again.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import graspsim  # noqa: F401  (first: chooses the GL backend)

ROOT = Path(__file__).resolve().parents[1]
FEATURES = ("paper", "geometric")
SPLITS = ("random", "object", "family")
FAMILIES = ("cup", "mug", "glass", "bottle", "jug", "can", "plate", "bowl", "pan", "pot")
TARGETS = {"random_accuracy": 0.95, "object_balanced_accuracy": 0.90, "verify_rate": 0.80}


def graspsim_cli(*args: str, capture: bool = False) -> str:
    """Run ``graspsim ARGS`` in a subprocess (its progress goes to our stderr)."""
    command = [sys.executable, "-m", "graspsim", *args]
    print("$ graspsim " + " ".join(args), file=sys.stderr, flush=True)
    done = subprocess.run(
        command, check=False, text=True, stdout=subprocess.PIPE if capture else None
    )
    if done.returncode != 0:
        raise SystemExit(f"graspsim {args[0]} failed (exit {done.returncode})")
    return done.stdout or ""


def generate_args(objects: str, args: argparse.Namespace, out: Path) -> list[str]:
    """The ``graspsim generate`` command of a dataset (also printed in the document)."""
    return [
        "generate", "--objects", objects, "--grasps-per-object", str(args.grasps_per_object),
        "--sampler", "mixed", "--uniform-share", str(args.uniform_share), "--actions",
        args.actions, "--seed", str(args.seed), "--out", str(out),
    ]  # fmt: skip


def generate(objects: str, args: argparse.Namespace, out: Path) -> float:
    """Label (or finish, or reuse) a dataset; the seconds its labelling took, over all runs.

    The seconds are kept beside the file (``<out>.seconds``), so a reused file still reports
    what labelling it cost.
    """
    seconds_file = out.with_name(out.name + ".seconds")
    if args.reuse_data and out.exists():
        print(f"reusing {out} as it is (--reuse-data)", file=sys.stderr)
        return float(seconds_file.read_text()) if seconds_file.is_file() else 0.0
    flags = ["--workers", str(args.workers), "--json"]
    if out.exists():
        flags.append("--overwrite" if args.overwrite_data else "--resume")
    earlier = 0.0
    if out.exists() and not args.overwrite_data and seconds_file.is_file():
        earlier = float(seconds_file.read_text())
    summary = json.loads(graspsim_cli(*generate_args(objects, args, out), *flags, capture=True))
    total = earlier + (0.0 if summary.get("already_complete") else float(summary["seconds"]))
    seconds_file.write_text(f"{total:.1f}\n")
    return total


def run_splits(table, seed: int, splits=SPLITS, test_groups: dict | None = None) -> dict:
    """Every (features, split): the trained model, the test report and the seconds it took.

    ``test_groups`` maps a split to the groups to hold out (default: drawn by the seed).
    """
    from graspsim.errors import InputError
    from graspsim.learn.train import train

    runs = {}
    for features in FEATURES:
        for split in splits:
            start = time.perf_counter()
            try:
                held_out = (test_groups or {}).get(split)
                model, result = train(table, features, split, seed, test_groups=held_out)
            except InputError as exc:
                runs[features, split] = {"error": str(exc)}
                print(f"{features}/{split}: not run: {exc}", file=sys.stderr)
                continue
            seconds = time.perf_counter() - start
            runs[features, split] = {"model": model, "result": result, "seconds": seconds}
            print(
                f"{features}/{split}: vote acc {result['vote']['accuracy']:.3f}, balanced "
                f"{result['vote']['balanced_accuracy']:.3f} ({seconds:.0f} s)",
                file=sys.stderr,
            )
    return runs


def plot_runs(runs: dict, figures: Path, prefix: str) -> dict:
    from graspsim.learn.evaluate import plot_accuracy, plot_confusions

    paths = {}
    for (features, split), run in runs.items():
        if "result" not in run:
            continue
        name = f"{prefix}{features}_{split}"
        title = f"{split} split, {features} features: test part"
        paths[features, split] = (
            plot_accuracy(run["result"], figures / f"{name}_accuracy.png", title),
            plot_confusions(run["result"], figures / f"{name}_confusion.png", title),
        )
    return paths


def verify_held_out(ds, run: dict, args: argparse.Namespace) -> dict:
    """`graspsim label --verify` on every test object of the object split, for every action."""
    from graspsim.errors import InputError
    from graspsim.learn.apply import rank_grasps
    from graspsim.scene.hand_world import TrialWorld

    model = run["model"]
    objects = model.card["split"].get("test_objects", [])[: args.verify_objects or None]
    cells, failures = {}, Counter()
    for name in objects:
        record = ds.record(name)  # from the file: exactly the object the labels came from
        world = TrialWorld.build(record)
        for action in model.actions:
            start = time.perf_counter()
            try:
                result = rank_grasps(
                    model, record, action, n=args.verify_sample, top=args.verify_top,
                    seed=args.seed, verify=True, world=world,
                )  # fmt: skip
            except InputError as exc:
                cells[name, action] = {"error": str(exc)}
                continue
            for grasp in result["grasps"]:
                if not grasp["physics"]["valid"]:
                    failures[action, grasp["physics"]["reason"]] += 1
            cells[name, action] = {
                **result["verified"],
                "feasible": result["feasible"],
                "sampled": result["sampled"],
                "seconds": time.perf_counter() - start,
            }
            v = result["verified"]
            print(f"verify {name}/{action}: {v['confirmed']} of {v['checked']}", file=sys.stderr)
    return {"objects": objects, "cells": cells, "failures": failures}


def generated_objects(count: int, families: list[str], seed: int) -> list[str]:
    """``graspsim objects generate FAMILY --count K`` for each family; the new objects' names.

    ``--overwrite`` makes a rerun regenerate the same instances (their hulls come from the
    decomposition cache), so the study can be run again as it is.
    """
    names = []
    for family in families:
        argv = ["objects", "generate", family, "--count", str(count), "--seed", str(seed)]
        rows = json.loads(graspsim_cli(*argv, "--overwrite", "--json", capture=True))
        names += [row["name"] for row in rows]
    return names


# --------------------------------------------------------------------------- the document


def pct(value: float | None) -> str:
    return "–" if value is None else f"{100 * value:.1f}"


def scores_table(runs: dict, split: str) -> list[str]:
    from graspsim.learn.evaluate import SHORT
    from graspsim.learn.models import MODEL_NAMES

    head = "| classifier |" + "".join(f" {f} acc | {f} bal. acc |" for f in FEATURES)
    lines = [head, "|---|" + "---:|---:|" * len(FEATURES)]
    for name in [*MODEL_NAMES, "vote", "soft_vote"]:
        cells = []
        for features in FEATURES:
            run = runs.get((features, split), {})
            if "result" not in run:
                cells += ["–", "–"]
                continue
            result = run["result"]
            figures = (
                result["vote"]
                if name == "vote"
                else result["soft_vote"]
                if name == "soft_vote"
                else result["models"][name]
            )
            mark = " *" if name in result["selected"] else ""
            cells += [pct(figures["accuracy"]) + mark, pct(figures["balanced_accuracy"])]
        label = f"{name} ({SHORT[name]})" if name in SHORT and SHORT[name] != name else name
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    errors = [
        f"{f}: {runs[(f, split)]['error']}" for f in FEATURES if "error" in runs.get((f, split), {})
    ]
    if errors:
        lines += ["", "Not run: " + "; ".join(errors)]
    return lines


def per_action_table(runs: dict, actions: list[str]) -> list[str]:
    lines = [
        "| split | features | " + " | ".join(actions) + " |",
        "|---|---|" + "---:|" * len(actions),
    ]
    for split in SPLITS:
        for features in FEATURES:
            run = runs.get((features, split), {})
            if "result" not in run:
                continue
            per = run["result"]["vote"]["per_action"]
            cells = [pct(per[a]["balanced_accuracy"]) if a in per else "–" for a in actions]
            lines.append(f"| {split} | {features} | " + " | ".join(cells) + " |")
    return lines


def data_table(ds) -> list[str]:
    summary = ds.summary()
    actions = list(summary["actions"])
    lines = ["| object | family | grasps | " + " | ".join(actions) + " |",
             "|---|---|---:|" + "---:|" * len(actions)]  # fmt: skip
    for name, row in summary["objects"].items():
        cells = [pct(row["valid_fraction"][a]) for a in actions]
        lines.append(
            f"| {name} | {row['family']} | {row['n_grasps']} | " + " | ".join(cells) + " |"
        )
    cells = [pct(summary["actions"][a]["valid_fraction"]) for a in actions]
    lines.append(f"| **all** | | **{summary['n_grasps']}** | " + " | ".join(cells) + " |")
    lines += ["", "Reasons (count) per action:", ""]
    for action, row in summary["actions"].items():
        reasons = ", ".join(f"{r} {n}" for r, n in row["reasons"].items())
        lines.append(f"- `{action}`: {reasons}")
    return lines


def target_lines(runs: dict, verified: dict | None) -> list[str]:
    from graspsim.learn.evaluate import SHORT

    lines = ["| target | measured | verdict |", "|---|---:|---|"]

    def row(text: str, value: float | None, goal: float, why: str = "") -> None:
        if value is None:
            lines.append(f"| {text} | – | not measured{why} |")
            return
        gap = 100 * (goal - value)
        verdict = "met" if value >= goal else f"missed by {gap:.1f} points"
        lines.append(f"| {text} | {pct(value)} | {verdict} |")

    for features in FEATURES:
        for split in SPLITS:
            run = runs.get((features, split), {})
            if "result" not in run:
                continue
            result = run["result"]
            models = result["models"]
            vote = result["vote"]["balanced_accuracy"]
            # The vote against the best of its three; the best of all nine is picked on the test
            # part itself, so it is shown as an optimistic yardstick only.
            best = max(result["selected"], key=lambda n: models[n]["balanced_accuracy"])
            nine = max(models, key=lambda n: models[n]["balanced_accuracy"])
            gap = models[best]["balanced_accuracy"] - vote
            verdict = "met" if gap <= 0 else f"missed by {100 * gap:.1f} points ({SHORT[best]})"
            lines.append(
                f"| vote >= best single model ({split}, {features}; balanced acc.) | "
                f"{pct(vote)} vs {pct(models[best]['balanced_accuracy'])} "
                f"(best of nine: {SHORT[nine]} {pct(models[nine]['balanced_accuracy'])}) | "
                f"{verdict} |"
            )
    for features in FEATURES:
        run = runs.get((features, "random"), {})
        value = run["result"]["vote"]["accuracy"] if "result" in run else None
        row(f"random split >= 95 % accuracy ({features}, vote)", value, TARGETS["random_accuracy"])
        run = runs.get((features, "object"), {})
        row(f"object split >= 90 % balanced accuracy ({features}, vote)",
            run["result"]["vote"]["balanced_accuracy"] if "result" in run else None,
            TARGETS["object_balanced_accuracy"])  # fmt: skip
    if verified is not None:
        checked = sum(c.get("checked", 0) for c in verified["cells"].values())
        confirmed = sum(c.get("confirmed", 0) for c in verified["cells"].values())
        row("`label --verify` confirms >= 80 % of its top 10 on held-out objects",
            confirmed / checked if checked else None, TARGETS["verify_rate"])  # fmt: skip
    return lines


def why_lines(runs: dict, generated: dict | None) -> list[str]:
    """Why the targets are missed, from the runs' own figures."""
    lines = []
    result = runs.get(("geometric", "random"), {}).get("result")
    if result:
        per = result["vote"]["per_action"]
        order = sorted(per, key=lambda a: per[a]["balanced_accuracy"])
        lines.append(
            "- **The random split.** Physics labels are exact but not smooth in the pose: a lift "
            "is `slipped` at 1.0 cm and `ok` just under it, a pour `ok` with a quarter of its "
            "particles in the glass and `missed_target` with one fewer, and such grasps lie side "
            "by side; a small change of the simulation itself flips 1.6 % of the labels (fast "
            "against reference fidelity, docs/benchmarks.md). The vote is weakest on "
            + ", ".join(f"`{a}` ({pct(per[a]['balanced_accuracy'])})" for a in order[:2])
            + ". The paper's 400 hand labels were of grasps a person could judge at a glance."
        )
    if generated:
        before = runs.get(("geometric", "object"), {}).get("result")
        after = generated["runs"].get(("geometric", "object"), {}).get("result")
        if before and after:
            lines.append(
                "- **The object split.** An unseen object's grasps are judged from the geometry "
                "of a handful of training objects. More objects, not more grasps, is what it "
                "needs: with the generated instances the geometric vote rose from "
                f"{pct(before['vote']['balanced_accuracy'])} to "
                f"{pct(after['vote']['balanced_accuracy'])} with the same test objects."
            )
    gaps = []
    for run in runs.values():
        if "result" not in run:
            continue
        models, vote = run["result"]["models"], run["result"]["vote"]["balanced_accuracy"]
        best = max(run["result"]["selected"], key=lambda n: models[n]["balanced_accuracy"])
        gaps.append((models[best]["balanced_accuracy"] - vote, best))
    if gaps and max(g for g, _ in gaps) > 0:
        from graspsim.learn.evaluate import SHORT

        names = sorted({SHORT[b] for g, b in gaps if g > 0})
        lines.append(
            f"- **The vote against the best of its three** ({', '.join(names)}): the three err "
            "on many of the same rows (trees on the same features), so a majority adds no "
            "independent evidence, and where the best is a forest its two partners outvote it on "
            f"the rows it alone gets right; the largest gap is {100 * max(gaps)[0]:.1f} points."
        )
    return lines


def verify_lines(verified: dict, actions: list[str]) -> list[str]:
    lines = ["| held-out object | " + " | ".join(actions) + " |", "|---|" + "---:|" * len(actions)]
    for name in verified["objects"]:
        cells = []
        for action in actions:
            cell = verified["cells"].get((name, action), {})
            if "error" in cell:
                cells.append("–")
            else:
                cells.append(f"{cell['confirmed']}/{cell['checked']} ({cell['feasible']} feasible)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    errors = {(n, a): c["error"] for (n, a), c in verified["cells"].items() if "error" in c}
    if errors:
        lines += ["", "Not verified: " + "; ".join(f"{n}/{a}: {e}" for (n, a), e in errors.items())]
    if verified["failures"]:
        lines += ["", "Why physics rejected a pick (action, reason: count): " + ", ".join(
            f"{a} {r}: {n}" for (a, r), n in verified["failures"].most_common())]  # fmt: skip
    return lines


def write_document(context: dict, path: Path) -> None:
    args, ds, runs = context["args"], context["ds"], context["runs"]
    figures = context["figures"]
    rel = lambda p: os.path.relpath(p, path.parent)  # noqa: E731
    # How the data files are made or reused changes no number: left out of the command.
    shown = [a for a in context["argv"] if a not in ("--overwrite-data", "--reuse-data")]
    command = "python experiments/paper_study.py " + " ".join(shown)
    data = Path(args.data).resolve()
    data = data.relative_to(ROOT) if data.is_relative_to(ROOT) else data
    gen = "graspsim " + " ".join(generate_args(context["objects"], args, data))
    actions = list(ds.actions)
    lines = [
        "# The paper's study on physics labels",
        "",
        "*Learning Action-oriented Grasping for Manipulation* benchmarks nine scikit-learn "
        "classifiers on (grasp pose, object, action) → valid, keeps the three best (GBC, DTC and "
        "RFC scored above 90 %) and calls a grasp valid when at least two of the three say so; it "
        "trained on 20 objects × 20 grasps labelled by hand, split 80/20 at random. Here the "
        "labels come from physics (`graspsim generate`), the split is also made by whole objects "
        "and whole families (how F transfers to objects it never saw), the three are chosen on a "
        "validation part of the training data (never on the test part), and F's picks on held-out "
        "objects are checked with physics.",
        "",
        f"Written {context['when']} by `{command}` in {context['total_s'] / 60:.1f} min on "
        f"{os.cpu_count()} cores ({platform.machine()}), graspsim {graspsim.__version__}.",
        "",
        *(
            [
                f"**A small configuration** ({len(ds.objects)} objects, {args.grasps_per_object} "
                "grasps each), run to validate the study end to end; the full study (every "
                "built-in, 100 grasps each, 5 generated instances per family) is "
                f"`python experiments/paper_study.py --with-generated 5`.",
                "",
            ]
            if args.objects != "all" or args.grasps_per_object < 100
            else []
        ),
        "## Regenerating it",
        "",
        "```bash",
        command,
        "```",
        "",
        f"The dataset (seed {args.seed}) is the file of:",
        "",
        "```bash",
        gen,
        "```",
        "",
        f"sha256 `{ds.sha256}`; the training seed is {args.seed}. Labels are deterministic for a "
        "seed and a graspsim version, whatever the number of workers.",
        "",
        "## The data",
        "",
        "Valid share (%) of each action per object:",
        "",
        *data_table(ds),
        "",
        "Rows are (grasp, action) pairs of every action above, `lift` included: the paper's F "
        "covers the five actions; `lift` is the stability label every action needs, so F learns it "
        "too and `graspsim label --action lift` asks for stable grasps. Actions with a single "
        "class are left out of training and listed here: "
        + (", ".join(f"{a} ({why})" for a, why in context["skipped"].items()) or "none")
        + ".",
        "",
        "## The nine and the votes",
        "",
        "Test-part accuracy and balanced accuracy (%, the mean of the recall of valid and of "
        "invalid rows); `*` marks the three chosen on the validation part (by balanced accuracy). "
        "`vote`: valid iff at least 2 of the 3; `soft_vote`: the mean P(valid) of the 3 ≥ 0.5. "
        "Feature sets: `paper` is the paper's vector (pose, label-encoded object and action); "
        "`geometric` is the pose, the action and what transfers to unseen objects "
        "(`graspsim.learn.features`).",
        "",
    ]
    split_text = {
        "random": "80/20 of grasps at random (all actions of a grasp on one side), as in the paper",
        "object": "whole objects held out",
        "family": "whole families held out",
    }
    for split in SPLITS:
        lines += [f"### {split} split: {split_text[split]}", "", *scores_table(runs, split), ""]
        card_split = next(
            (r["model"].card["split"] for (f, s), r in runs.items() if s == split and "model" in r),
            None,
        )
        if card_split and split != "random":
            column = "objects" if split == "object" else "families"
            test, validation = card_split[f"test_{column}"], card_split[f"validation_{column}"]
            lines += [f"Test {column}: {', '.join(test)}; validation: {', '.join(validation)}.", ""]
        for features in FEATURES:
            if (features, split) in figures:
                bars, confusion = figures[features, split]
                lines += [f"![{split}, {features}: accuracy]({rel(bars)})",
                          f"![{split}, {features}: confusion]({rel(confusion)})", ""]  # fmt: skip
    lines += [
        "### The vote per action (balanced accuracy, %)",
        "",
        *per_action_table(runs, actions),
        "",
    ]
    if context["verified"] is not None:
        lines += [
            "## The application phase on held-out objects",
            "",
            f"The geometric model of the object split samples {args.verify_sample} antipodal "
            "grasps of each test object, keeps those the vote calls valid for the action and for "
            "lift, ranks them by the smaller of the two mean P(valid) of the three and physics "
            f"labels the top {args.verify_top} "
            "(`graspsim label --verify`). Confirmed / checked:",
            "",
            *verify_lines(context["verified"], actions),
            "",
        ]
    lines += ["## Targets", "", *target_lines(runs, context["verified"]), ""]
    if context.get("generated"):
        gen_ctx = context["generated"]
        lines += [
            f"## With {args.with_generated} generated instance"
            f"{'s' if args.with_generated > 1 else ''} per family",
            "",
            f"`graspsim objects generate FAMILY --count {args.with_generated} --seed {args.seed}` "
            f"added {len(gen_ctx['names'])} objects ({', '.join(gen_ctx['names'])}). Their "
            f"{gen_ctx['grasps']} grasps (sha256 `{gen_ctx['sha256']}`) are the file of",
            "",
            "```bash",
            gen_ctx["command"],
            "```",
            "",
            "and are learnt from together with the first dataset's rows"
            + (
                ""
                if gen_ctx["same_physics"]
                else " (**labelled with other physics settings than the first**: rerun both)"
            )
            + ". The test part is the "
            "same as above (the same held-out built-in objects, or families, whose new instances "
            "are left out), so only the training side grows. The vote's balanced accuracy (%), "
            "built-ins only → with the generated objects:",
            "",
            "| split | features | built-ins | with generated |",
            "|---|---|---:|---:|",
        ]
        for split in ("object", "family"):
            for features in FEATURES:
                a = runs.get((features, split), {}).get("result")
                b = gen_ctx["runs"].get((features, split), {}).get("result")
                cells = [pct(r["vote"]["balanced_accuracy"]) if r else "–" for r in (a, b)]
                lines.append(f"| {split} | {features} | {cells[0]} | {cells[1]} |")
        lines.append("")
    why = why_lines(runs, context.get("generated"))
    if why:
        lines += ["## Why the targets are missed", "", *why, ""]
    lines += ["## Run time", "", "| stage | seconds |", "|---|---:|"]
    lines += [f"| {stage} | {seconds:.0f} |" for stage, seconds in context["times"].items()]
    lines += [f"| **total** | **{context['total_s']:.0f}** |", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--objects", default="all", help="comma list for `graspsim generate`, or all"
    )
    parser.add_argument("--grasps-per-object", type=int, default=100)
    parser.add_argument("--uniform-share", type=float, default=0.25)
    parser.add_argument("--actions", default="all")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--data", default=str(ROOT / "out" / "study" / "data.h5"))
    parser.add_argument("--overwrite-data", action="store_true", help="relabel instead of resuming")
    parser.add_argument("--reuse-data", action="store_true",
                        help="take an existing --data file as it is")  # fmt: skip
    parser.add_argument("--with-generated", type=int, default=0, metavar="K",
                        help="also on built-ins + K generated objects per family")  # fmt: skip
    parser.add_argument("--generated-grasps-per-object", type=int, default=0, metavar="N",
                        help="grasps per generated object (default: as the built-ins)")  # fmt: skip
    parser.add_argument("--generated-families", default="",
                        help="comma list (default: every family)")  # fmt: skip
    parser.add_argument("--verify-top", type=int, default=10)
    parser.add_argument("--verify-sample", type=int, default=200)
    parser.add_argument("--verify-objects", type=int, default=0, help="at most this many (0: all)")
    parser.add_argument("--doc", default=str(ROOT / "docs" / "study.md"))
    parser.add_argument("--figures", default=str(ROOT / "docs" / "study"))
    args = parser.parse_args(argv)

    from graspsim import dataset
    from graspsim.learn.table import LabelledTable

    times = {}
    data = Path(args.data)
    data.parent.mkdir(parents=True, exist_ok=True)
    objects = args.objects
    if objects == "all":  # the built-ins, named: `generate --objects all` adds user objects too
        from graspsim.assets.objects import list_objects

        objects = ",".join(r.name for r in list_objects() if r.source == "builtin")
    times["generate (physics labels)"] = generate(objects, args, data)
    ds = dataset.open(data)
    t = time.perf_counter()
    table = LabelledTable.from_dataset(ds)
    times["features"] = time.perf_counter() - t
    runs = run_splits(table, args.seed)
    for (features, split), run in runs.items():
        if "seconds" in run:
            times[f"train {features} / {split}"] = run["seconds"]
    figures = plot_runs(runs, Path(args.figures), "")
    verified = None
    if (
        ("geometric", "object") in runs
        and "model" in runs["geometric", "object"]
        and args.verify_top > 0
    ):
        t = time.perf_counter()
        verified = verify_held_out(ds, runs["geometric", "object"], args)
        times["label --verify on held-out objects"] = time.perf_counter() - t

    generated = None
    if args.with_generated > 0:
        t = time.perf_counter()
        families = args.generated_families.split(",") if args.generated_families else FAMILIES
        names = generated_objects(args.with_generated, list(families), args.seed)
        times["objects generate"] = time.perf_counter() - t
        # Only the new objects are labelled: the built-ins' rows come from the first dataset.
        gen_data = data.with_name(data.stem + "_generated.h5")
        per_object = args.generated_grasps_per_object or args.grasps_per_object
        gen_args = argparse.Namespace(**{**vars(args), "grasps_per_object": per_object})
        times["generate (the generated objects)"] = generate(",".join(names), gen_args, gen_data)
        gen_ds = dataset.open(gen_data)
        both = LabelledTable.concat([table, LabelledTable.from_dataset(gen_ds)])
        gen_runs = {}
        for split, column in (("object", "objects"), ("family", "families")):
            # The same test rows as the built-ins' run: its held-out objects (families); the
            # new objects only ever train, and new instances of a held-out family are left out.
            first = next((r for (_, s), r in runs.items() if s == split and "model" in r), None)
            if first is None:
                continue
            held_out = first["model"].card["split"][f"test_{column}"]
            rows = both.rows
            if split == "family":
                rows = rows[~(rows["object"].isin(names) & rows["family"].isin(held_out))]
            subset = LabelledTable(rows.reset_index(drop=True), both.actions, both.sha256)
            gen_runs.update(run_splits(subset, args.seed, (split,), {split: held_out}))
        for (features, split), run in gen_runs.items():
            if "seconds" in run:
                times[f"train {features} / {split} (with generated)"] = run["seconds"]
        generated = {
            "names": names,
            "runs": gen_runs,
            "grasps": len(gen_ds),
            "sha256": gen_ds.sha256,
            "command": "graspsim " + " ".join(generate_args(",".join(names), gen_args, gen_data)),
            "same_physics": gen_ds.config.get("sim") == ds.config.get("sim"),
        }

    skipped = next((r["result"]["skipped_actions"] for r in runs.values() if "result" in r), {})
    context = {
        "args": args, "argv": argv, "ds": ds, "runs": runs, "figures": figures,
        "verified": verified, "generated": generated, "skipped": skipped, "times": times,
        "objects": objects, "total_s": sum(times.values()),
        "when": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }  # fmt: skip
    write_document(context, Path(args.doc))
    print(f"wrote {args.doc}", file=sys.stderr)


if __name__ == "__main__":
    main()
