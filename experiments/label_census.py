"""A label census: what the physics says about sampled grasps on every built-in object.

    python experiments/label_census.py [--grasps 24] [--workers 2] [--seed 0] [--perturb K]
    python experiments/label_census.py --gripper tiago,panda,robotiq_2f85 [--rows ROWS.json]

Samples ``--grasps`` antipodal grasps of every built-in object, labels each for lift and the
five actions (default fidelity), and writes to ``docs/labels.md`` a table of valid fractions
per object and action, the reasons behind the invalid labels, and the run time. The table is
read against what a person expects (``EXPECTATIONS``): every family a parallel gripper can
hold has valid grasps for clean, push and pull; every cup, mug, glass, jug, bottle and can has
valid pour grasps; plates serve and never pour. The document explains every miss (``EXPLAINED``).

``--perturb K`` labels each grasp also in up to K perturbed worlds (adaptive, as ``generate
--perturb``) and writes the section "Census under perturbation" instead: per object and action
the nominal and the robust valid fraction, and per action how the success rates spread (how
many grasps are borderline).

``--gripper A,B,...`` samples and labels each object's grasps for each hand (the grasps are the
hand's own: its stroke and pads decide what the sampler finds) and writes the section "Census
per hand": the valid fractions side by side, then each hand's reasons. ``--rows FILE`` keeps
each finished (object, hand) in a JSON file and skips those already there, so a long census
resumes where it stopped.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing
import time
from collections import Counter, defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from docs_sections import write_section

from graspsim.assets.families import BUILTIN_OBJECTS
from graspsim.assets.grippers import DEFAULT_GRIPPER, checked_gripper_names, get_gripper
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.sampling import sample_grasps
from graspsim.sampling.staging import auto_staged
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.staging import staging_label, staging_record
from graspsim.sim.actions import LABELS as ACTIONS
from graspsim.sim.label import label_in_world
from graspsim.sim.perturb import robust_labels

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "labels.md"
TITLE = "# Labels a person would sign"
HEADING = "## Census"
ROBUST_HEADING = "## Census under perturbation"
HANDS_HEADING = "## Census per hand"
RATE_BINS = ("rate 0", "(0, 0.5)", "[0.5, 0.8)", "[0.8, 1)", "rate 1")
POURING_FAMILIES = {"cup", "mug", "glass", "jug", "bottle", "can"}

# Why a family misses an expectation: what physics showed when the grasps were watched.
EXPLAINED: dict[tuple[str, str], str] = {
    ("jug", "pour"): (
        "a jug's body (100 and 124 mm) is wider than the 85 mm the pads close around, so its "
        "antipodal grasps are rim pinches from above with a finger in the mouth, or pinches of "
        "the handle's top with the palm over the mouth: `blocked_opening`. The grasp that pours "
        "is a side pinch of the handle's outer bar with the fingertips short of the body (the "
        "sanity suite's *jug by its handle*: held, and its contents reach the glass); it is "
        "rare among antipodal grasps: 2 of 100 for jug_milk (`python "
        "experiments/label_census.py --objects jug_milk --grasps 100`)."
    ),
}


# The plates, staged at the table's edge: how their rows read (watched: graspsim replay of the
# census's grasps, and the medians of a 16-grasp run of each).
PLATE_READING = (
    "- **plate** rows are those of a plate pinched at its rim where it overhangs the table's "
    "edge (`--staging auto`). The 325 g side plate turns about 6 degrees in the pads as it is "
    "lifted (median slip 12 mm at its centre, 10 cm away: the strict lift's `slipped`, as a bowl "
    "held at its rim) and is carried: clean 0.75. The 657 g dinner plate, its weight 13.5 cm "
    "from the pinch (0.87 N m against TIAGo's two 16 N pads), turns about 22 degrees and mostly "
    "slides out on the way (`dropped`). A serve sets the plate down 30 cm on, on the table, with "
    "a finger under its rim: it lands on that finger and the opening hand drags it or it ends "
    "off the spot. A push carries that finger into the table's edge (`collision`). A pull "
    "draws the plate towards the robot, off the edge: the side plate's foot leaves the table "
    "(`lifted_off`: no point of it rests on the top), the dinner plate's wider foot still rests "
    "on it after 15 cm. None pours (no mouth)."
)

# Per hand: why its census reads as it does, where a person would ask (written once the census
# was read; see the section's text).
HAND_EXPLAINED: dict[str, str] = {
    "tiago": "Its cells are the section *Census* above (the same rows).",
    "panda": (
        "The 70 N squeeze holds what TIAGo's 16 N lets turn: lift valid for bowl_cereal 0.83 "
        "(TIAGo 0.00), bowl_salad 0.50 (0.00), pan_small 0.88 (0.08), jug_water 0.92 (0.33): the "
        "weight's torque about the grasp against the pads' friction (docs/grippers.md, *The "
        "frying pan by its handle*). Its pours are fewer, for three reasons seen. Bodies wider "
        "than its 80 mm stroke (cup_large 84 mm, the mugs 76 to 100 mm across) leave only wall "
        "and rim pinches, a finger in the mouth or the palm over it (cup_large: median width "
        "3 mm, 0 of 24 grasps wider than 40 mm, where TIAGo's 90 mm has 22): `blocked_opening` "
        "24 of 24. On cup_small (66 mm) 17 of its 24 grasps approach from above near the rim "
        "(median height 0.86 of the cup's; TIAGo 12), the palm over the mouth: `blocked_opening` "
        "22. glass_highball and bottle_wine pour none (`spilled` 17 and 19): watched on one "
        "(glass_highball, the sampler's seed-0 grasp 6), the hand holds the glass at its top and "
        "its 204 mm housing lies in the stream's path from 45 degrees (`clear_tilt_deg` 44 in "
        "every variant): 0 of 16 particles reach the glass."
    ),
    "robotiq_2f85": (
        "Its 43.6 N holds between the other two (bowl_cereal 0.54, pan_small 0.21), and its cans "
        "pour best (coke_can 0.88, can_slim 0.92). It slips more mug grasps in the lift "
        "(mug_classic and mug_wide 10 of 24; TIAGo 2 and 0, panda 1 and 0): on 16 sampled mug "
        "grasps, 8 slipped at the 2 ms step and 4 at 1 ms (docs/grippers.md, *The side pour*: "
        "the step's give of short pads' contact), so about half are the step's; the other half "
        "are pinches of 11 to 26 mm with the linkage near open, where the Franka hand holds the "
        "same poses: not explained yet."
    ),
}
HANDS_NOTES: list[str] = [
    "The sections *Pour: 180 degrees or shallower*, *Pour before and after the pour about the "
    "lip, and the shake* and *Census under perturbation* were measured before the pour's mouth "
    "check sampled the hand at 4 mm and its travel was timed by its turn (2026-12-18); they "
    "are not re-run (the *Census* above is).",
    "",
    "Read across the hands, the census says what the issue expected of them: a wider stroke "
    "or a stronger squeeze holds more of the heavy bodies (bowls, pans, the water jug), and "
    "shorter fingers and a bulkier palm near the mouth block or spill more pours. The grasps "
    "are each hand's own (sampled for its stroke, pads and palm), so a cell compares what each "
    "hand's sampler finds, not the same grasps held by different hands.",
]


def census_object(job: tuple[str, int, int, int, str]) -> dict:
    """Sample and label one object's grasps by one hand: counts of (action, reason); with
    ``perturb`` K > 0 also each grasp's robust rate and verdict per action."""
    name, count, seed, perturb, hand = job
    record = get_object(name)
    gripper = get_gripper(hand)
    # Where generate stands it: a plate, which the centre gives no grasp, at the table's edge.
    config = auto_staged(record, gripper)
    world = TrialWorld.build(record, config, gripper=gripper)
    grasps = sample_grasps(record, count, seed=seed, gripper=gripper, world=world)
    perturbation = dataclasses.replace(DEFAULT.perturbation, trials=perturb, seed=seed)
    start = time.process_time()
    reasons: dict[str, Counter] = defaultdict(Counter)
    rates: dict[str, list[float]] = defaultdict(list)
    robust_valid: Counter = Counter()
    for pose in grasps.poses:
        labels = label_in_world(world, pose, ACTIONS)
        for action, verdict in labels.verdicts().items():
            reasons[action][verdict.reason] += 1
        if perturb:
            tally = robust_labels(world, pose, ACTIONS, perturbation, nominal=labels)
            for action in ACTIONS:
                rate = tally.rate(action)
                if rate.trials:  # every label is rolled out in world 0 at least
                    rates[action].append(rate.rate)
                robust_valid[action] += rate.valid
    return {
        "name": name,
        "gripper": hand,
        "family": record.family,
        "grasps": len(grasps),
        "staging": staging_record(record, config.staging),
        "reasons": {a: dict(c) for a, c in reasons.items()},
        "rates": dict(rates),
        "robust_valid": dict(robust_valid),
        "seconds": time.process_time() - start,
    }


def render_robust(rows: list[dict], args: argparse.Namespace, wall_s: float) -> str:
    """The section of a ``--perturb`` census: nominal / robust valid fractions, rate spread."""
    rows = sorted(rows, key=lambda r: (r["family"], r["name"]))
    p = DEFAULT.perturbation
    lines = [
        ROBUST_HEADING,
        "",
        f"`python experiments/label_census.py --grasps {args.grasps} --workers {args.workers} "
        f"--seed {args.seed} --perturb {args.perturb}`: {args.grasps} antipodal grasps of each "
        f"of the {len(rows)} built-in objects, each labelled at its pose (nominal) and in up to "
        f"{args.perturb} perturbed worlds (pose sigma {1000 * p.translation_sigma_m:.0f} mm and "
        f"{p.rotation_sigma_deg:.0f} deg, friction, mass, finger force and the contents' "
        "placement drawn as `generate --perturb` draws them; adaptive: an action stops once its "
        f"robust verdict is decided), in {wall_s / 60:.1f} min of wall time on the 2-core "
        f"development machine. A cell is nominal / robust valid fraction (robust: success rate "
        f">= {p.valid_threshold}).",
        "",
        "| object | family | grasps | " + " | ".join(ACTIONS) + " |",
        "|---|---|---|" + "---|" * len(ACTIONS),
    ]
    spread: dict[str, Counter] = defaultdict(Counter)
    for row in rows:
        cells = []
        for action in ACTIONS:
            if not row["grasps"]:
                cells.append("–")
                continue
            nominal = row["reasons"].get(action, {}).get("ok", 0) / row["grasps"]
            robust = row["robust_valid"].get(action, 0) / row["grasps"]
            cells.append(f"{nominal:.2f} / {robust:.2f}")
            for rate in row["rates"].get(action, []):
                spread[action][_bin(rate)] += 1
        lines.append(_table_row(row, cells))
    labels = list(RATE_BINS)
    lines += [
        "",
        "How the success rates spread: grasps per action and rate (all objects). Under "
        "adaptive K a grasp whose first perturbed world agrees with its nominal label stops "
        "there (rate 0 or 1 of one or two worlds), so the middle columns count the grasps "
        "rolled out further: the borderline ones, which a single rollout labels by chance.",
        "",
        "| action | " + " | ".join(labels) + " |",
        "|---|" + "---|" * len(labels),
    ]
    for action in ACTIONS:
        lines.append(
            f"| {action} | " + " | ".join(str(spread[action][b]) for b in RATE_BINS) + " |"
        )
    return "\n".join(lines) + "\n"


def _bin(rate: float) -> str:
    """The rate's column of RATE_BINS: exactly 0 or 1, else split at a coin flip and at the
    robust threshold (0.8)."""
    if rate <= 0.0:
        return "rate 0"
    if rate >= 1.0:
        return "rate 1"
    if rate < 0.5:
        return "(0, 0.5)"
    return "[0.5, 0.8)" if rate < 0.8 else "[0.8, 1)"


def expectations(family: str, action: str) -> bool | None:
    """True: a person expects valid grasps; False: expects none; None: no expectation."""
    if action in ("clean", "push", "pull"):
        return True
    if action == "serve" and family == "plate":  # set down elsewhere: what a plate is for
        return True
    if action == "pour":
        if family == "plate":
            return False
        return True if family in POURING_FAMILIES else None
    return None


def render(rows: list[dict], args: argparse.Namespace, wall_s: float) -> str:
    rows = sorted(rows, key=lambda r: (r["family"], r["name"]))
    lines = [
        HEADING,
        "",
        f"`python experiments/label_census.py --grasps {args.grasps} --workers {args.workers} "
        f"--seed {args.seed}`: {args.grasps} antipodal grasps of each of the "
        f"{len(rows)} built-in objects, labelled for lift and the five actions at the default "
        f"(`{DEFAULT.fidelity}`) fidelity: {_cost(rows, wall_s)} on the 2-core development "
        "machine. A cell is the share of grasps valid for that action. Each object stands where "
        "`generate` stands it (`--staging auto`): at the table's centre, or, where the centre "
        "allows no collision-free grasp (the plates), at its near edge, overhanging it "
        "(`graspsim.scene.staging`).",
        "",
        "| object | family | grasps | " + " | ".join(ACTIONS) + " |",
        "|---|---|---|" + "---|" * len(ACTIONS),
    ]
    misses = []
    by_family: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for row in rows:
        cells = []
        for action in ACTIONS:
            counts = row["reasons"].get(action, {})
            valid = counts.get("ok", 0)
            by_family[row["family"]][action] += valid
            cells.append(f"{valid / row['grasps']:.2f}" if row["grasps"] else "–")
        lines.append(_table_row(row, cells))
    lines += ["", "Why the others are invalid (reason: count):", ""]
    for row in rows:
        summary = _reasons(row) if row["grasps"] else "no grasp sampled (below)"
        lines.append(f"- **{row['name']}**: {summary}")
    lines += ["", "Read as a person:", ""]
    families = sorted(by_family)
    for family in families:
        for action in ACTIONS:
            expected = expectations(family, action)
            if expected is None:
                continue
            has = by_family[family][action] > 0
            if has != expected:
                misses.append((family, action, expected))
    if not misses:
        lines.append(
            "Every expectation holds: each family has valid grasps for clean, push and pull; "
            "every cup, mug, glass, jug, bottle and can has valid pour grasps; plates have valid "
            "serve grasps and none pours."
        )
    if "plate" in by_family:
        lines.append(PLATE_READING)
    # One line per family and explanation (a family may miss several actions for one reason).
    grouped: dict[tuple[str, bool, str], list[str]] = defaultdict(list)
    for family, action, expected in misses:
        why = EXPLAINED.get((family, action), "not yet explained: watch a video of it")
        grouped[(family, expected, why)].append(f"`{action}`")
    for (family, expected, why), actions in grouped.items():
        state = "has no valid" if expected else "has valid"
        listed = actions[0] if len(actions) == 1 else ", ".join(actions[:-1]) + " or " + actions[-1]
        lines.append(f"- **{family}** {state} {listed} grasps: {why}")
    return "\n".join(lines) + "\n"


def render_hands(rows: list[dict], hands: tuple[str, ...], args: argparse.Namespace,
                 wall_s: float) -> str:  # fmt: skip
    """The section of a ``--gripper`` census: each hand's valid fractions side by side, its
    totals per action, its reasons, and the expectations read per hand."""
    by_key = {(r["name"], r["gripper"]): r for r in rows}
    names = sorted({r["name"] for r in rows}, key=lambda n: (by_key[n, hands[0]]["family"], n))
    order = " / ".join(f"`{h}`" for h in hands)
    lines = [
        HANDS_HEADING,
        "",
        f"`python experiments/label_census.py --gripper {','.join(hands)} --grasps "
        f"{args.grasps} --workers {args.workers} --seed {args.seed}`: for each hand, "
        f"{args.grasps} antipodal grasps of each of the {len(names)} built-in objects, sampled "
        "for that hand (its stroke, pads and palm decide which grasps exist) and labelled for "
        f"lift and the five actions at the default (`{DEFAULT.fidelity}`) fidelity: "
        f"{_cost(rows, wall_s)} on the 2-core development machine. A cell is the share of "
        f"grasps valid for that action, {order}.",
        "",
        "| object | family | grasps | " + " | ".join(ACTIONS) + " |",
        "|---|---|---|" + "---|" * len(ACTIONS),
    ]
    totals: dict[str, Counter] = defaultdict(Counter)  # hand -> action -> valid (and "grasps")
    valid_by_family: dict[tuple[str, str], Counter] = defaultdict(Counter)
    for name in names:
        cells = [" / ".join(str(by_key[name, h]["grasps"]) for h in hands)]
        for action in ACTIONS:
            shares = []
            for hand in hands:
                row = by_key[name, hand]
                valid = row["reasons"].get(action, {}).get("ok", 0)
                totals[hand][action] += valid
                valid_by_family[hand, row["family"]][action] += valid
                shares.append(f"{valid / row['grasps']:.2f}" if row["grasps"] else "–")
            cells.append(" / ".join(shares))
        for hand in hands:
            totals[hand]["grasps"] += by_key[name, hand]["grasps"]
        family = by_key[name, hands[0]]["family"]
        lines.append(f"| {name} | {family} | " + " | ".join(cells) + " |")
    lines += ["", "All objects together (valid grasps / grasps sampled):", ""]
    lines += [
        "| hand | grasps | " + " | ".join(ACTIONS) + " |",
        "|---|---|" + "---|" * len(ACTIONS),
    ]
    for hand in hands:
        n = totals[hand]["grasps"]
        cells = [f"{totals[hand][a]} ({totals[hand][a] / n:.2f})" if n else "–" for a in ACTIONS]
        lines.append(f"| `{hand}` | {n} | " + " | ".join(cells) + " |")
    lines += ["", "Read as a person (the expectations of the census above, per hand):", ""]
    for hand in hands:
        misses: dict[tuple[str, bool], list[str]] = defaultdict(list)
        for (h, family), valid in sorted(valid_by_family.items()):
            if h != hand:
                continue
            for action in ACTIONS:
                expected = expectations(family, action)
                if expected is not None and (valid[action] > 0) != expected:
                    misses[family, expected].append(action)
        parts = []
        for (family, expected), actions in misses.items():
            known = all((family, a) in EXPLAINED for a in actions)
            listed = ", ".join(f"`{a}`" for a in actions)
            state = "has no valid" if expected else "has valid"
            parts.append(f"{family} {state} {listed}" + (" (*Census* says why)" if known else ""))
        why = HAND_EXPLAINED.get(hand, "")
        listed = "; ".join(parts) if parts else "every expectation holds"
        lines.append(f"- **`{hand}`**: {listed}." + (f" {why}" if why else ""))
    for hand in hands:
        lines += ["", f"<details><summary>Why <code>{hand}</code>'s others are invalid "
                  "(reason: count)</summary>", ""]  # fmt: skip
        for name in names:
            row = by_key[name, hand]
            summary = _reasons(row) if row["grasps"] else "no grasp sampled"
            lines.append(f"- **{name}**: {summary}")
        lines += ["", "</details>"]
    if HANDS_NOTES:
        lines += ["", *HANDS_NOTES]
    return "\n".join(lines) + "\n"


def _reasons(row: dict) -> str:
    """A row's invalid labels, per action: ``reason count``, the most frequent first."""
    parts = []
    for action in ACTIONS:
        counts = {r: n for r, n in row["reasons"].get(action, {}).items() if r != "ok"}
        if counts:
            ordered = sorted(counts.items(), key=lambda x: -x[1])
            parts.append(f"{action}: " + ", ".join(f"{r} {n}" for r, n in ordered))
    return "; ".join(parts) or "all valid"


def _table_row(row: dict, cells: list[str]) -> str:
    """A census table's row: the object (and where it stood), family, grasps, the cells."""
    name = row["name"] + staging_label(row.get("staging"))
    return f"| {name} | {row['family']} | {row['grasps']} | " + " | ".join(cells)


def _cost(rows: list[dict], wall_s: float) -> str:
    """What the census cost: the workers' CPU time, and this run's wall time (a run that
    resumed from ``--rows`` did only part of the work)."""
    cpu_min = sum(r["seconds"] for r in rows) / 60
    if wall_s < 5.0:  # nothing labelled now: every row came from --rows
        return f"{cpu_min:.0f} CPU-minutes of labelling (the rows of an earlier run, `--rows`)"
    fresh = sum(bool(r.get("fresh")) for r in rows)
    if fresh < len(rows):  # resumed: some rows came from --rows
        return (
            f"{cpu_min:.0f} CPU-minutes of labelling ({fresh} of the {len(rows)} rows labelled "
            f"in this run, in {wall_s / 60:.1f} min of wall time; the others from `--rows`)"
        )
    return f"{cpu_min:.0f} CPU-minutes of labelling (this run's wall time {wall_s / 60:.1f} min)"


def _load_rows(path: Path | None) -> list[dict]:
    if path is None or not path.exists():
        return []
    return json.loads(path.read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=24)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", default=None, help="comma list (default: every built-in)")
    parser.add_argument("--perturb", type=int, default=0, metavar="K",
                        help="also K perturbed worlds a grasp: the robust section")  # fmt: skip
    parser.add_argument(
        "--gripper",
        default=None,
        metavar="A,B,...",
        help="the census per hand, side by side (section 'Census per hand')",
    )
    parser.add_argument(
        "--rows",
        type=Path,
        default=None,
        metavar="ROWS.json",
        help="keep finished rows here and skip those already in it (resume)",
    )
    args = parser.parse_args()
    names = args.objects.split(",") if args.objects else [s.name for s in BUILTIN_OBJECTS]
    hands = (
        checked_gripper_names(args.gripper.split(","), "--gripper")
        if args.gripper
        else (DEFAULT_GRIPPER.name,)
    )
    done = _load_rows(args.rows)
    have = {(r["name"], r["gripper"]) for r in done}
    jobs = [
        (name, args.grasps, args.seed, args.perturb, hand)
        for hand in hands
        for name in names
        if (name, hand) not in have
    ]
    start = time.perf_counter()
    context = multiprocessing.get_context("spawn")
    rows = [r for r in done if r["name"] in names and r["gripper"] in hands]
    with ProcessPoolExecutor(args.workers, mp_context=context) as pool:
        for row in pool.map(census_object, jobs):
            rows.append({**row, "fresh": True})
            if args.rows is not None:
                done.append(row)
                args.rows.write_text(json.dumps(done))
            print(f"{row['name']} ({row['gripper']}): {row['grasps']} grasps, "
                  f"{row['seconds']:.0f} s", flush=True)  # fmt: skip
    wall_s = time.perf_counter() - start
    if args.gripper:
        heading, text = HANDS_HEADING, render_hands(rows, hands, args, wall_s)
    elif args.perturb:
        heading, text = ROBUST_HEADING, render_robust(rows, args, wall_s)
    else:
        heading, text = HEADING, render(rows, args, wall_s)
    if args.objects:
        print(text)
    else:
        write_section(DOC, heading, text, title=TITLE)
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
