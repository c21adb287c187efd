"""The ``graspsim`` command: argument parsing and output only; the work lives in the package.

Bad input of any kind ends in one line ``error: ...`` on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import graspsim  # noqa: F401  (chooses the GL backend before mujoco is imported)
from graspsim.errors import InputError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is a single ``error: ...`` line (and exit 2)."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"error: {self.prog}: {message}\n")
        raise SystemExit(EXIT_USAGE)


def _print_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


def _print_figures(figures: dict, as_json: bool) -> None:
    """A flat dict of measured figures: JSON, or one ``key: value`` line each."""
    if as_json:
        _print_json(figures)
        return
    for key, value in figures.items():
        print(f"{key}: {value}")


def _stderr_console():
    from rich.console import Console

    return Console(stderr=True)


# --------------------------------------------------------------------------- objects


def cmd_objects_list(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import list_objects

    rows = [record.to_row() for record in list_objects()]
    if args.json:
        _print_json(rows)
        return 0
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"graspsim objects ({len(rows)})")
    for column in ("name", "family", "source", "mass g", "extents mm", "hulls", "opening"):
        table.add_column(column)
    for row in rows:
        opening = row["opening"]
        table.add_row(
            row["name"], row["family"], row["source"], f"{1000 * row['mass_kg']:.0f}",
            "x".join(f"{1000 * v:.0f}" for v in row["extents_m"]), str(row["n_hulls"]),
            "-" if opening is None else f"r {1000 * opening['inner_radius_m']:.0f} mm",
        )  # fmt: skip
    Console().print(table)
    return 0


def cmd_objects_show(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.render import object_preview

    record = get_object(args.name)
    out = object_preview(record, args.output)
    if args.json:
        _print_json({"object": record.name, "preview": str(out)})
    else:
        print(f"wrote {out}")
    return 0


def cmd_objects_add(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import ImportRequest, add_user_object

    request = ImportRequest(
        mesh_path=Path(args.mesh),
        name=args.name,
        family=args.family,
        scale=args.scale,
        up=args.up,
        opening=args.opening,
        wall_m=args.wall,
        density_kg_m3=args.density,
        overwrite=args.overwrite,
    )
    with _stderr_console().status(f"importing {request.mesh_path.name} (repair, decomposition)"):
        record, report = add_user_object(request)
    if args.json:
        _print_json({**record.to_row(), "import": report})
        return 0
    repair = report["repair"]
    change = repair["volume_change"]
    change_text = "n/a (open input)" if change is None else f"{100 * change:+.1f}%"
    print(
        f"added {record.name} ({record.family}): {1000 * record.mass_kg:.0f} g, "
        f"{record.n_hulls} hulls; repair: {repair['method']}, volume change {change_text}; "
        f"opening: {report['opening']}"
    )
    return 0


def cmd_objects_remove(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import remove_user_object

    remove_user_object(args.name)
    print(f"removed {args.name}")
    return 0


def cmd_objects_build(args: argparse.Namespace) -> int:
    from rich.progress import Progress

    from graspsim.assets import families
    from graspsim.assets.objects import build_builtin

    names = args.names or None
    total = len(names) if names else len(families.BUILTIN_OBJECTS)
    with Progress(console=_stderr_console(), transient=False) as progress:
        task = progress.add_task("building objects", total=total)

        def advance(name: str) -> None:
            progress.update(task, advance=1, description=f"built {name}")

        written = build_builtin(
            names, out_dir=Path(args.out) if args.out else None, force=args.force,
            on_progress=advance,
        )  # fmt: skip
    print(f"wrote {len(written)} objects")
    return 0


# --------------------------------------------------------------------------- gripper


def cmd_gripper(args: argparse.Namespace) -> int:
    from graspsim.assets.gripper import measure_gripper

    _print_figures(measure_gripper(), args.json)
    return 0


# --------------------------------------------------------------------------- grasps and trials


def cmd_grasps_sample(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.sampling import sample_grasps

    record = get_object(args.object)
    with _stderr_console().status(f"sampling {args.n} {args.sampler} grasps of {record.name}"):
        grasps = sample_grasps(record, args.n, seed=args.seed, sampler=args.sampler)
    if len(grasps) < args.n:
        sys.stderr.write(
            f"warning: only {len(grasps)} of {args.n} collision-free grasps of {record.name}\n"
        )
    if args.output:
        grasps.save_npz(args.output)
    if args.json or not args.output:
        _print_json(grasps.to_json())
    else:
        print(f"wrote {len(grasps)} grasps to {args.output}")
    return 0


def cmd_trial(args: argparse.Namespace) -> int:
    from graspsim.sim.label import label_grasp

    result = label_grasp(args.object, args.pose, args.action, video=args.video)
    if args.json:
        _print_json(result)
        return 0
    for action, outcome in result["results"].items():
        state = "valid" if outcome["valid"] else "invalid"
        print(f"{action}: {state} ({outcome['reason']})")
    if args.video:
        print(f"wrote {args.video}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from graspsim.bench import run_bench

    with _stderr_console().status("benchmarking (one scene, all figures in one run)"):
        figures = run_bench(args.object, trials=args.trials, seed=args.seed)
    _print_figures(figures, args.json)
    return 0


# --------------------------------------------------------------------------- parser


def _checked(parse: Callable[[str], float], accept: Callable[[float], bool], rule: str):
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


_positive_float = _checked(float, lambda v: 0 < v < math.inf, "a positive number")
_positive_int = _checked(int, lambda v: v >= 1, "at least 1")
_finite_float = _checked(float, math.isfinite, "finite")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="graspsim", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"graspsim {graspsim.__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    objects = commands.add_parser("objects", help="the object library")
    verbs = objects.add_subparsers(dest="verb", required=True, parser_class=_Parser)

    listing = verbs.add_parser("list", help="list built-in and user objects")
    listing.add_argument("--json", action="store_true")
    listing.set_defaults(run=cmd_objects_list)

    show = verbs.add_parser("show", help="render an object and its hulls to PNG")
    show.add_argument("name")
    show.add_argument("-o", "--output", default="preview.png")
    show.add_argument("--json", action="store_true")
    show.set_defaults(run=cmd_objects_show)

    add = verbs.add_parser("add", help="import your own mesh (OBJ, STL, PLY, GLB/GLTF)")
    add.add_argument("mesh")
    add.add_argument("--name", required=True)
    add.add_argument("--family", required=True)
    add.add_argument("--scale", type=_positive_float, default=1.0)
    add.add_argument("--up", choices=["x", "y", "z"], default="z")
    add.add_argument("--opening", default="auto", help="auto | top | none | X,Y,Z,R")
    add.add_argument("--wall", type=_positive_float, default=None, help="wall when hollowing (m)")
    add.add_argument("--density", type=_positive_float, default=None, help="kg/m^3")
    add.add_argument("--overwrite", action="store_true")
    add.add_argument("--json", action="store_true")
    add.set_defaults(run=cmd_objects_add)

    remove = verbs.add_parser("remove", help="delete a user object")
    remove.add_argument("name")
    remove.set_defaults(run=cmd_objects_remove)

    build = verbs.add_parser("build", help="rebuild built-in objects from their generator")
    build.add_argument("names", nargs="*")
    build.add_argument("--out", default=None, help="folder (default: the package's kitchen/)")
    build.add_argument("--force", action="store_true", help="rebuild even if unchanged")
    build.set_defaults(run=cmd_objects_build)

    grasps = commands.add_parser("grasps", help="grasp candidates")
    grasp_verbs = grasps.add_subparsers(dest="verb", required=True, parser_class=_Parser)
    sample = grasp_verbs.add_parser("sample", help="sample collision-free grasps of an object")
    sample.add_argument("object")
    sample.add_argument("-n", type=_positive_int, default=20)
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--sampler", choices=["antipodal", "uniform"], default="antipodal")
    sample.add_argument("-o", "--output", default=None, help="write grasps.npz")
    sample.add_argument("--json", action="store_true")
    sample.set_defaults(run=cmd_grasps_sample)

    trial = commands.add_parser("trial", help="simulate one grasp and judge it")
    trial.add_argument("object")
    trial.add_argument(
        "--pose", nargs=7, type=_finite_float, required=True,
        metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"), help="grasp in the object frame",
    )  # fmt: skip
    trial.add_argument(
        "--action", default="lift",
        help="lift, clean, serve, pour, push, pull, a comma list, or all (the five)",
    )  # fmt: skip
    trial.add_argument("--video", default=None, help="write the rollout to this mp4")
    trial.add_argument("--json", action="store_true")
    trial.set_defaults(run=cmd_trial)

    bench = commands.add_parser("bench", help="trial throughput against raw mj_step")
    bench.add_argument("--object", default="coke_can")
    bench.add_argument("--trials", type=_positive_int, default=40)
    bench.add_argument("--seed", type=int, default=0)
    bench.add_argument("--json", action="store_true")
    bench.set_defaults(run=cmd_bench)

    gripper = commands.add_parser("gripper", help="the gripper's figures, measured in simulation")
    gripper.add_argument("--json", action="store_true")
    gripper.set_defaults(run=cmd_gripper)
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
