"""The ``graspsim`` command: argument parsing and output only; the work lives in the package.

One module per stage of the workflow registers its commands, in the order a user meets them.
Bad input of any kind ends in one line ``error: ...`` on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

import graspsim  # noqa: F401  (chooses the GL backend before mujoco is imported)
from graspsim.cli import dataset, execute, export, learn, objects, simulate, tools, views
from graspsim.cli.common import EXIT_USAGE, Parser
from graspsim.errors import InputError

DESCRIPTION = """\
graspsim generates physics-validated, action-labelled grasp datasets for the TIAGo parallel
gripper in a MuJoCo kitchen, and learns from them which grasps suit which action
(lift, clean, serve, pour, push, pull).

The commands follow the workflow: choose objects (or import your own meshes), sample grasps,
simulate one, generate a dataset, inspect and replay it, learn from it, execute a grasp, and
measure the speed of it all."""

EPILOG = """\
A first dataset, end to end:
  graspsim generate --objects coke_can,mug_classic --grasps-per-object 8 --out data.h5
  graspsim inspect data.h5
  graspsim replay data.h5 --index 0 --action pour -o replay.mp4

Run `graspsim COMMAND --help` for a command's options and an example."""

WORKFLOW = (objects, simulate, views, dataset, export, learn, execute, tools)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="graspsim",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"graspsim {graspsim.__version__}")
    commands = parser.add_subparsers(
        dest="command", required=True, parser_class=Parser, title="commands", metavar="COMMAND"
    )
    for module in WORKFLOW:
        module.register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        return run(args)
    except InputError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130


__all__ = ["build_parser", "main"]
