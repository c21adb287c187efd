"""``graspsim bench`` and ``graspsim gripper``: measured figures of the package itself."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from graspsim.cli.common import (
    add_command,
    gripper_names,
    positive_int,
    print_figures,
    print_json,
    stderr_console,
)

if TYPE_CHECKING:
    from graspsim.assets.grippers import GripperSpec


def cmd_bench(args: argparse.Namespace) -> int:
    from graspsim.bench import run_bench
    from graspsim.bench.progress import BenchProgress

    hands = gripper_names(args.gripper, several=True)
    label = "bench --quick" if args.quick else "bench"
    with BenchProgress(label) as progress:
        figures = run_bench(
            args.object, trials=args.trials, seed=args.seed,
            sections=tuple(args.section) if args.section else None, quick=args.quick,
            progress=progress, grippers=hands,
        )  # fmt: skip
    print_figures(figures, args.json)
    return 0


def _gripper_listing(spec: GripperSpec, default: bool, source: str) -> dict:
    """A hand's spec figures (what sampling, simulation and features read)."""
    return {
        "name": spec.name,
        "default": default,
        "source": source,
        "max_opening_m": spec.max_opening_m,
        "finger_force_n": spec.finger_force_n,
        "pad_size_m": list(spec.pad_size_m),
        "palm_behind_grasp_m": spec.palm_behind_grasp_m,
    }


def cmd_gripper(args: argparse.Namespace) -> int:
    from graspsim.assets.grippers import DEFAULT_GRIPPER, GRIPPERS, all_grippers, get_gripper
    from graspsim.assets.grippers.measure import measure_gripper

    if args.list:
        hands = [
            _gripper_listing(s, s is DEFAULT_GRIPPER, "builtin" if n in GRIPPERS else "user")
            for n, s in all_grippers().items()
        ]
        if args.json:
            print_json(hands)
            return 0
        for hand in hands:
            size = " x ".join(f"{1000 * v:g}" for v in hand["pad_size_m"])
            user = " (user)" if hand["source"] == "user" else ""
            note = " (default)" if hand["default"] else user
            print(
                f"{hand['name']}{note}: "
                f"opens {1000 * hand['max_opening_m']:.1f} mm, "
                f"{hand['finger_force_n']:.3g} N a pad, pads {size} mm"
            )
        return 0
    spec = DEFAULT_GRIPPER if args.gripper is None else get_gripper(args.gripper)
    print_figures(_rounded(measure_gripper(spec)), args.json)
    return 0


def _rounded(figures: dict) -> dict:
    """Measured figures to what the measurement resolves (0.01 mm, 0.01 N): the last digits
    of a settled simulation are the solver's, not the hand's."""

    def keep(value):
        if isinstance(value, float):
            return round(value, 5 if abs(value) < 1 else 2)
        if isinstance(value, list):
            return [keep(v) for v in value]
        return value

    return {key: keep(value) for key, value in figures.items()}


def cmd_gripper_add(args: argparse.Namespace) -> int:
    from graspsim.assets.grippers.user import add_user_gripper

    with stderr_console().status(f"measuring {args.spec.name} in simulation"):
        spec, figures, warnings = add_user_gripper(args.spec, args.name, args.overwrite)
    for note in warnings:
        sys.stderr.write(f"warning: {note}\n")
    if args.json:
        print_json({**figures, "name": spec.name, "folder": str(spec.mjcf_path.parents[1])})
        return 0
    size = " x ".join(f"{1000 * v:g}" for v in spec.pad_size_m)
    print(
        f"added {spec.name}: opens {1000 * spec.max_opening_m:.1f} mm, "
        f"{spec.finger_force_n:.3g} N a pad, pads {size} mm, fingers "
        f"{1000 * figures['finger_length_m']:.1f} mm (measured; {spec.mjcf_path.parents[1]})"
    )
    return 0


def cmd_gripper_remove(args: argparse.Namespace) -> int:
    from graspsim.assets.grippers.user import remove_user_gripper

    remove_user_gripper(args.name)
    print(f"removed {args.name}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    bench = add_command(
        commands, "bench", "throughput figures, each against a baseline measured in the same run",
        "graspsim bench --quick --json   (progress on stderr, figures on stdout)",
    )  # fmt: skip
    bench.add_argument(
        "--object", default=None,
        help="object or comma list (default: coke_can,mug_classic,glass_tumbler)",
    )  # fmt: skip
    bench.add_argument(
        "--trials", type=positive_int, default=None,
        help="lift trials per object (default 12, 4 with --quick); caps the robust section's "
        "grasps per object (4, 1 with --quick) and the planning section's 24 grasps",
    )  # fmt: skip
    bench.add_argument(
        "--quick", action="store_true",
        help="the short run: 4 lift trials and 2 fully labelled grasps on coke_can instead of "
        "12 and 4 on each default object; the same figures, marked bench_mode: quick",
    )  # fmt: skip
    bench.add_argument(
        "--section", action="append", default=None,
        help="only this section (repeatable): labelling, robust, learning, planning, views; "
        "grippers (lift trials/s per hand on the same grasps) runs only when asked",
    )  # fmt: skip
    bench.add_argument(
        "--gripper", action="append", default=None, metavar="NAMES",
        help="the hands of the grippers section, a comma list (TIAGo's is always the "
        "baseline; default: every built-in hand); alone, runs that section only",
    )  # fmt: skip
    bench.add_argument("--seed", type=int, default=0)
    bench.add_argument("--json", action="store_true")
    bench.set_defaults(run=cmd_bench)

    gripper = add_command(
        commands, "gripper", "a gripper's figures, measured in simulation; add the user's own",
        "graspsim gripper --gripper robotiq_2f85 --json   |   graspsim gripper --list   |   "
        "graspsim gripper add my_hand.toml",
    )  # fmt: skip
    which = gripper.add_mutually_exclusive_group()
    which.add_argument(
        "--gripper", default=None, metavar="NAME",
        help="the hand to measure (default: tiago), built-in or added; see --list",
    )  # fmt: skip
    which.add_argument(
        "--list", action="store_true",
        help="name the built-in and the user's hands, with their spec figures (no simulation)",
    )  # fmt: skip
    gripper.add_argument("--json", action="store_true")
    gripper.set_defaults(run=cmd_gripper)
    actions = gripper.add_subparsers(dest="gripper_command", title="commands", metavar="COMMAND")
    add = add_command(
        actions, "add", "check a parallel gripper's MJCF against graspsim's frame rules, "
        "measure it in simulation and store it under $GRASPSIM_HOME/grippers (docs/grippers.md)",
        "graspsim gripper add tests/data/grippers/rethink/gripper.toml --json",
    )  # fmt: skip
    add.add_argument("spec", type=Path, metavar="SPEC.toml", help="the spec (docs/grippers.md)")
    add.add_argument("--name", default=None, help="the hand's name (default: the spec's name)")
    add.add_argument("--overwrite", action="store_true", help="replace a user hand of that name")
    add.add_argument("--json", action="store_true")
    add.set_defaults(run=cmd_gripper_add)
    remove = add_command(
        actions, "remove", "delete a user hand", "graspsim gripper remove rethink"
    )  # fmt: skip
    remove.add_argument("name")
    remove.set_defaults(run=cmd_gripper_remove)
