"""What every command module shares: the parser class, output helpers, checked argument types."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import Any, NoReturn

EXIT_USAGE = 2


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is a single ``error: ...`` line (and exit 2)."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"error: {self.prog}: {message}\n")
        raise SystemExit(EXIT_USAGE)


def add_command(
    commands: argparse._SubParsersAction, name: str, help: str, example: str, **kwargs: Any
) -> argparse.ArgumentParser:
    """A sub-command whose ``--help`` ends with a worked example."""
    return commands.add_parser(
        name,
        help=help,
        description=help[0].upper() + help[1:] + ".",
        epilog=f"example:\n  {example}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        **kwargs,
    )


def print_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


def print_figures(figures: dict, as_json: bool) -> None:
    """A flat dict of measured figures: JSON, or one ``key: value`` line each."""
    if as_json:
        print_json(figures)
        return
    for key, value in figures.items():
        print(f"{key}: {value}")


def stderr_console():
    from rich.console import Console

    return Console(stderr=True)


def checked(parse: Callable[[str], float], accept: Callable[[float], bool], rule: str):
    """An argparse ``type``: ``parse`` the text, then refuse values ``accept`` rejects."""

    def convert(text: str):
        try:
            value = parse(text)
        except ValueError:
            kind = "an integer" if parse is int else "a number"
            raise argparse.ArgumentTypeError(f"not {kind}: {text!r}") from None
        if not accept(value):
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text}")
        return value

    return convert


positive_float = checked(float, lambda v: 0 < v < math.inf, "a positive number")
positive_int = checked(int, lambda v: v >= 1, "at least 1")
finite_float = checked(float, math.isfinite, "finite")


def add_staging_arguments(parser: argparse._ActionsContainer) -> None:
    """``--staging auto|centre|edge`` and ``--overhang M`` (graspsim.config.StagingConfig)."""
    parser.add_argument(
        "--staging", choices=["auto", "centre", "edge"], default=None,
        help="where the object stands: auto (default; the table's edge for an object whose "
        "centre allows no collision-free grasp, a plate), centre, or edge",
    )  # fmt: skip
    parser.add_argument(
        "--overhang", type=positive_float, default=None, metavar="M",
        help="at the edge: how far the object reaches beyond it, metres (default 0.06)",
    )  # fmt: skip


def staging_config(args: argparse.Namespace, config: Any = None) -> Any:
    """``config`` (default: graspsim's) with the staging of ``--staging`` and ``--overhang``
    (``auto`` unless given: resolve it per object with graspsim.sampling.staging)."""
    from dataclasses import replace

    from graspsim.config import DEFAULT

    config = config or DEFAULT
    changes: dict[str, Any] = {"spot": args.staging or "auto"}
    if args.overhang is not None:
        changes["overhang_m"] = args.overhang
    return replace(config, staging=replace(config.staging, **changes))


GRIPPER_HELP = (
    "the hand: tiago (default), panda, robotiq_2f85, or one added with graspsim gripper add "
    "(graspsim gripper --list)"
)


def add_gripper_argument(parser: argparse._ActionsContainer, *, several: bool = False) -> None:
    """``--gripper NAME`` (``several``: a comma list of names, one file for them all)."""
    parser.add_argument(
        "--gripper", action="append", default=None, metavar="NAMES" if several else "NAME",
        help=GRIPPER_HELP + (
            "; a comma list (tiago,panda) labels every object for each hand, in one file"
            if several else ""
        ),
    )  # fmt: skip


def gripper_names(given: list[str] | None, *, several: bool = False) -> tuple[str, ...] | None:
    """The hands ``--gripper`` names (None: not given), each known, none twice, none empty;
    :class:`~graspsim.errors.InputError` otherwise."""
    from graspsim.assets.grippers import checked_gripper_names
    from graspsim.errors import InputError

    if given is None:
        return None
    if len(given) > 1:
        hint = ": give one comma list, --gripper tiago,panda" if several else ""
        raise InputError(f"--gripper given {len(given)} times{hint}")
    names = [part.strip() for part in given[0].split(",")]
    if not given[0].strip() or any(not name for name in names):
        raise InputError(f"--gripper {given[0]!r}: an empty gripper name")
    if len(names) > 1 and not several:
        raise InputError(f"--gripper {given[0]!r}: this command takes one hand")
    return checked_gripper_names(names, "--gripper")


def gripper_spec(given: list[str] | None):
    """The one hand of ``--gripper`` as a :class:`~graspsim.assets.grippers.GripperSpec`
    (the default hand when not given)."""
    from graspsim.assets.grippers import DEFAULT_GRIPPER, get_gripper

    names = gripper_names(given)
    return DEFAULT_GRIPPER if names is None else get_gripper(names[0])
