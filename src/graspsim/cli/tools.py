"""``graspsim bench`` and ``graspsim gripper``: measured figures of the package itself."""

from __future__ import annotations

import argparse

from graspsim.cli.common import add_command, positive_int, print_figures


def cmd_bench(args: argparse.Namespace) -> int:
    from graspsim.bench import run_bench
    from graspsim.bench.progress import BenchProgress

    label = "bench --quick" if args.quick else "bench"
    with BenchProgress(label) as progress:
        figures = run_bench(
            args.object, trials=args.trials, seed=args.seed,
            sections=tuple(args.section) if args.section else None, quick=args.quick,
            progress=progress,
        )  # fmt: skip
    print_figures(figures, args.json)
    return 0


def cmd_gripper(args: argparse.Namespace) -> int:
    from graspsim.assets.grippers import DEFAULT_GRIPPER
    from graspsim.assets.grippers.measure import measure_gripper

    print_figures(measure_gripper(DEFAULT_GRIPPER), args.json)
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
        help="only this section (repeatable): labelling, robust, learning, planning",
    )  # fmt: skip
    bench.add_argument("--seed", type=int, default=0)
    bench.add_argument("--json", action="store_true")
    bench.set_defaults(run=cmd_bench)

    gripper = add_command(
        commands, "gripper", "the gripper's figures, measured in simulation",
        "graspsim gripper --json",
    )  # fmt: skip
    gripper.add_argument("--json", action="store_true")
    gripper.set_defaults(run=cmd_gripper)
