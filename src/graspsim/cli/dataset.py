"""``graspsim generate``, ``inspect`` and ``replay``: labelled HDF5 datasets."""

from __future__ import annotations

import argparse
import sys

from graspsim.cli.common import (
    add_command,
    add_gripper_argument,
    add_staging_arguments,
    gripper_names,
    positive_int,
    print_json,
)

GENERATE_FLAGS = (
    "objects", "grasps_per_object", "sampler", "uniform_share", "grasps", "actions", "seed",
    "chunk_size", "fidelity", "perturb", "perturb_seed", "perturb_max", "perturb_full",
    "workers", "backend", "ray_address", "out", "views", "image_size", "depth_noise", "staging",
    "overhang",
)  # fmt: skip


def cmd_generate(args: argparse.Namespace) -> int:
    from graspsim.generate import job_from_settings, run, run_options_from_settings, settings_from

    flags = {name: getattr(args, name) for name in GENERATE_FLAGS}
    flags["resume"] = True if args.resume else None
    flags["overwrite"] = True if args.overwrite else None
    flags["perturb_full"] = True if args.perturb_full else None
    flags["view_props"] = False if args.no_view_props else None
    flags["view_randomize"] = True if args.view_randomize else None
    hands = gripper_names(args.gripper, several=True)  # given twice: refused here
    flags["gripper"] = None if hands is None else ",".join(hands)
    settings = settings_from(args.config, flags)
    job = job_from_settings(settings)
    options = run_options_from_settings(settings)
    try:
        summary = run(job, options)
    except KeyboardInterrupt:
        sys.stderr.write(f"error: interrupted; finished units are kept: rerun with --resume "
                         f"to finish {options.out}\n")  # fmt: skip
        return 130
    for name, short in summary["short"].items():
        sys.stderr.write(
            f"warning: only {short['got']} of {short['asked']} collision-free grasps of {name}\n"
        )
    if args.json:
        print_json(summary)
        return 0
    if summary["already_complete"]:
        print(f"{summary['out']} is complete: {summary['n_grasps']} grasps, nothing to do")
        return 0
    objects = len(summary["objects"])
    line = (
        f"wrote {summary['out']}: {summary['n_grasps']} grasps of {objects} "
        f"object{'s' * (objects != 1)} in {summary['seconds']:.0f} s"
    )
    if summary["units_resumed"]:
        line += f" ({summary['units_resumed']} of {summary['units']} units from the earlier run)"
    print(line + "; valid: " + ", ".join(f"{a} {v}" for a, v in summary["n_valid"].items()))
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    from graspsim.dataset import open as open_dataset

    summary = open_dataset(args.dataset).summary()
    if args.json:
        print_json(summary)
        return 0
    from rich.console import Console
    from rich.table import Table

    from graspsim.scene.staging import staging_label

    console = Console(width=None if sys.stdout.isatty() else 120)
    console.print(
        f"{summary['path']}: {summary['n_grasps']} grasps of {summary['n_objects']} objects, "
        f"seed {summary['seed']}, fidelity {summary['fidelity']}, graspsim "
        f"{summary['graspsim_version']}, {summary['created_utc']}"
    )
    console.print("samplers: " + ", ".join(f"{s} {n}" for s, n in summary["samplers"].items()))
    hands = summary["gripper"] if isinstance(summary["gripper"], list) else [summary["gripper"]]
    console.print(
        ("grippers: " if len(hands) > 1 else "gripper: ")
        + "; ".join(
            f"{h['name']} ({1000 * h['max_opening_m']:.1f} mm, {h['finger_force_n']:.1f} N a pad, "
            f"{h['n_grasps']} grasps)"
            for h in hands
        )
    )
    views = summary.get("views")
    if views:
        counts = sorted(set(views["count"].values()))
        each = (f"{counts[0]} of each object" if len(counts) == 1
                else ", ".join(f"{n} {k}" for n, k in views["count"].items()))  # fmt: skip
        size = "x".join(map(str, views["image_size"])) if views["image_size"] else "?"
        extras = "" if views["props"] else ", no props"
        extras += ", randomized" if views["randomize"] else ""
        console.print(f"views: {each}, {size}, depth noise {views['depth_noise']}{extras}")
    else:
        console.print("views: none (generate --views K renders them)")
    actions = list(summary["actions"])
    table = Table(title="valid grasps per object and action")
    for column in ("object", "family", "grasps", *actions):
        left = column in ("object", "family")
        table.add_column(column, justify="left" if left else "right", no_wrap=True)
    for name, row in summary["objects"].items():
        cells = [_share(row["n_valid"][a], row["n_grasps"]) for a in actions]
        name += staging_label(row.get("staging"))  # where its labels were made
        table.add_row(name, row["family"], str(row["n_grasps"]), *cells)
    table.add_row("all", "", str(summary["n_grasps"]),
                  *[_share(summary["actions"][a]["n_valid"], summary["n_grasps"])
                    for a in actions], style="bold")  # fmt: skip
    console.print(table)
    if len(hands) > 1:
        per_hand = Table(title="valid grasps per gripper and action", min_width=40)
        for column in ("gripper", "grasps", *actions):
            per_hand.add_column(column, justify="left" if column == "gripper" else "right")
        for hand in hands:
            cells = [_share(hand["n_valid"][a], hand["n_grasps"]) for a in actions]
            per_hand.add_row(hand["name"], str(hand["n_grasps"]), *cells)
        console.print(per_hand)
    robust = {a: row["robust"] for a, row in summary["actions"].items() if "robust" in row}
    if robust:
        worlds = max(r["trials"] for r in robust.values())
        beside = Table(title=f"valid grasps: nominal, and robust (success rate over {worlds} "
                       "perturbed worlds at least the threshold)")  # fmt: skip
        for column in ("action", "nominal", "robust", "success rate"):
            beside.add_column(column, justify="left" if column == "action" else "right")
        for action, row in robust.items():
            nominal = summary["actions"][action]["n_valid"]
            beside.add_row(
                action, _share(nominal, summary["n_grasps"]),
                _share(row["n_valid"], summary["n_grasps"]), f"{row['success_rate']:.2f}",
            )  # fmt: skip
        console.print(beside)
    reasons = Table(title="reasons per action")
    reasons.add_column("action")
    reasons.add_column("reasons (count)")
    for action, row in summary["actions"].items():
        reasons.add_row(action, ", ".join(f"{r} {n}" for r, n in row["reasons"].items()))
    console.print(reasons)
    return 0


def _share(part: int, whole: int) -> str:
    return f"{part} ({100 * part / whole:.0f}%)" if whole else "0"


def cmd_replay(args: argparse.Namespace) -> int:
    from graspsim.dataset import open as open_dataset
    from graspsim.dataset.replay import replay

    if args.perturbation is not None and args.output:
        from graspsim.errors import InputError

        raise InputError("--perturbation replays without a video: drop -o")
    result = replay(
        open_dataset(args.dataset), args.index, args.action, video=args.output,
        perturbation=args.perturbation,
    )  # fmt: skip
    if args.json:
        print_json(result)  # index, action, stored, replayed, match first
        return 0
    verdict = lambda valid: "valid" if valid else "invalid"  # noqa: E731
    if args.perturbation is not None:
        print(
            f"grasp {result['index']} of {result['object']}, {result['action']}, perturbed world "
            f"{args.perturbation} of {result['trials']}: stored {verdict(result['stored'])}, "
            f"replayed {verdict(result['replayed'])} ({result['replayed_reason']}): "
            + ("match" if result["match"] else "MISMATCH")
        )
        return 0
    print(
        f"grasp {result['index']} of {result['object']}, {result['action']}: stored "
        f"{verdict(result['stored'])} ({result['stored_reason']}), replayed "
        f"{verdict(result['replayed'])} ({result['replayed_reason']}): "
        + ("match" if result["match"] else "MISMATCH")
    )
    if args.output:
        print(f"wrote {args.output}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    generate = add_command(
        commands, "generate",
        "label many grasps into an HDF5 dataset, in parallel here or on a Ray cluster",
        "graspsim generate --objects coke_can,mug,glass_tumbler --grasps-per-object 50 "
        "--sampler mixed --out data.h5",
    )  # fmt: skip
    what = generate.add_argument_group("what to generate (also from --config; flags win)")
    what.add_argument("--config", metavar="FILE.toml", help="job file (keys named like the flags)")
    what.add_argument("--objects", help="comma list of object names or families, or all")
    what.add_argument("--grasps-per-object", type=positive_int, metavar="N", help="default 50")
    what.add_argument(
        "--sampler", choices=["antipodal", "uniform", "mixed"],
        help="default antipodal; mixed: a share of uniform grasps (--uniform-share, 0.25)",
    )  # fmt: skip
    what.add_argument("--uniform-share", type=float, metavar="S", help="mixed: uniform share")
    what.add_argument(
        "--grasps", metavar="FILE",
        help="label these grasps instead of sampling: JSON {object: [[x,y,z,qx,qy,qz,qw], ...]} "
        "or the .npz of `graspsim grasps sample -o`",
    )  # fmt: skip
    what.add_argument("--actions", help="lift, actions as a comma list, or all (default: all)")
    what.add_argument("--seed", type=int, help="default 0")
    what.add_argument(
        "--chunk-size",
        type=positive_int,
        metavar="N",
        help="grasps per work unit (default 4; part of the job's random streams)",
    )
    what.add_argument("--fidelity", choices=["fast", "reference"], help="default fast")
    add_gripper_argument(what, several=True)
    what.add_argument(
        "--perturb", type=int, metavar="K",
        help="also label every grasp in up to K perturbed worlds (graspsim.config."
        "PerturbationConfig; an action stops once its robust verdict is decided): "
        "robust/<action>/{trials,successes,valid,outcomes,rolled} beside labels/<action>",
    )  # fmt: skip
    what.add_argument("--perturb-seed", type=int, metavar="S", help="world k from (S, k); 0")
    what.add_argument("--perturb-max", type=int, metavar="N", help="refuse --perturb above N (64)")
    what.add_argument("--perturb-full", action="store_true",
                      help="roll every action out in all K worlds (no adaptive stop)")  # fmt: skip
    add_staging_arguments(what)
    seen = generate.add_argument_group("what a robot sees: RGB-D views (docs/views.md)")
    seen.add_argument(
        "--views", type=int, metavar="K",
        help="render K views of each object where its labels are simulated (default 0: none): "
        "the TIAGo's head camera, then seeded shell cameras; stored under views/<i>",
    )  # fmt: skip
    seen.add_argument("--image-size", metavar="WxH", help="the views' size (default 640x480)")
    seen.add_argument(
        "--depth-noise", metavar="MODEL",
        help="none (default) or default: Nguyen et al. 2012's Kinect axial + lateral noise "
        "with dropout at depth edges",
    )  # fmt: skip
    seen.add_argument("--no-view-props", action="store_true",
                      help="hide the bin and the glass in the views")  # fmt: skip
    seen.add_argument("--view-randomize", action="store_true",
                      help="jitter the views' lights and colours (RGB only; seeded)")  # fmt: skip
    how = generate.add_argument_group("how to run it (never changes a label)")
    how.add_argument("--workers", type=positive_int, help="processes (default: all cores)")
    how.add_argument("--backend", choices=["local", "ray"], help="default local")
    how.add_argument("--ray-address", metavar="ADDR",
                     help="Ray cluster (e.g. auto); default: start a local Ray")  # fmt: skip
    how.add_argument("-o", "--out", metavar="data.h5", help="the dataset file")
    how.add_argument("--resume", action="store_true", help="finish an interrupted run")
    how.add_argument("--overwrite", action="store_true", help="replace an existing dataset")
    how.add_argument("--json", action="store_true", help="print a JSON summary")
    generate.set_defaults(run=cmd_generate)

    inspect = add_command(
        commands, "inspect", "summarise a dataset: counts, valid fractions, reasons",
        "graspsim inspect data.h5 --json",
    )  # fmt: skip
    inspect.add_argument("dataset", metavar="data.h5")
    inspect.add_argument("--json", action="store_true")
    inspect.set_defaults(run=cmd_inspect)

    replay = add_command(
        commands, "replay",
        "re-simulate a stored grasp from the file alone, to video, and check its label",
        "graspsim replay data.h5 --index 0 --action pour -o replay.mp4",
    )  # fmt: skip
    replay.add_argument("dataset", metavar="data.h5")
    replay.add_argument("--index", type=int, required=True, help="the grasp's row")
    replay.add_argument("--action", default="lift", help="lift or an action (default lift)")
    replay.add_argument("-o", "--output", default=None, metavar="out.mp4", help="write a video")
    replay.add_argument(
        "--perturbation", type=int, default=None, metavar="K",
        help="replay perturbed world K of the grasp (a dataset made with generate --perturb)",
    )  # fmt: skip
    replay.add_argument("--json", action="store_true")
    replay.set_defaults(run=cmd_replay)
