"""``graspsim objects``: the object library (list, show, add your own mesh, remove, build)."""

from __future__ import annotations

import argparse
from pathlib import Path

from graspsim.cli.common import (
    Parser,
    add_command,
    finite_float,
    positive_float,
    positive_int,
    print_json,
    stderr_console,
)


def cmd_list(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import list_objects

    rows = [record.to_row() for record in list_objects()]
    if args.json:
        print_json(rows)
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


def cmd_show(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.render import object_preview

    record = get_object(args.name)
    out = object_preview(record, args.output)
    if args.json:
        print_json({"object": record.name, "preview": str(out)})
    else:
        print(f"wrote {out}")
    return 0


def _single_file(args: argparse.Namespace) -> bool:
    """One file named with --name: the import of one mesh (else a batch)."""
    return args.name is not None and len(args.sources) == 1 and args.manifest is None


def cmd_add(args: argparse.Namespace) -> int:
    from graspsim.assets.mesh_import import ImportRequest, add_user_object
    from graspsim.errors import InputError

    if not _single_file(args):
        if args.name is not None:
            raise InputError("--name names one mesh: give one file without --manifest, or name "
                             "each file in the manifest's name column")  # fmt: skip
        return _add_batch(args)
    if args.family is None:
        raise InputError("--family is needed with --name (cup, mug, glass, ... or other)")
    request = ImportRequest(
        mesh_path=Path(args.sources[0]),
        name=args.name,
        family=args.family,
        scale=args.scale,
        up=args.up,
        opening=args.opening,
        wall_m=args.wall,
        density_kg_m3=args.density,
        overwrite=args.overwrite,
    )
    with stderr_console().status(f"importing {request.mesh_path.name} (repair, decomposition)"):
        record, report = add_user_object(request)
    if args.json:
        print_json({**record.to_row(), "import": report})
        return 0
    repair = report["repair"]
    change = repair["volume_change"]
    change_text = "n/a (open input)" if change is None else f"{100 * change:+.1f}%"
    print(
        f"added {record.name} ({record.family}): {1000 * record.mass_kg:.0f} g, "
        f"{record.n_hulls} hulls; repair: {repair['method']}, volume change {change_text}; "
        f"opening: {report['opening']}"
    )
    print(f"  repair: {repair['summary']}")
    if repair["n_parts"] > 1:
        for index, part in enumerate(repair["parts"], start=1):
            volume = part["volume_m3"]
            size = "" if volume is None else f", {1e6 * volume:.3g} cm^3"
            shell = "closed" if part["closed"] else "open"
            print(f"    part {index}: {part['faces']} faces, {shell}: {part['method']}{size}")
    return 0


def _add_batch(args: argparse.Namespace) -> int:
    """``objects add DIR|GLOB... [--manifest FILE.csv]``: every file, refused ones reported."""
    import sys

    from rich.progress import Progress

    from graspsim.assets.batch_import import plan_batch, run_batch

    defaults = {"family": args.family, "scale": None if args.scale == 1.0 else args.scale,
                "up": args.up, "opening": args.opening, "wall": args.wall,
                "density": args.density, "overwrite": args.overwrite}  # fmt: skip
    items, notes = plan_batch(
        args.sources, Path(args.manifest) if args.manifest else None, defaults
    )
    for note in notes:
        sys.stderr.write(f"warning: {note}\n")
    with Progress(console=stderr_console(), transient=True) as progress:
        task = progress.add_task(f"importing {len(items)} meshes", total=len(items))

        def advance(entry: dict) -> None:
            progress.update(task, advance=1, description=f"{entry['status']} {entry['name']}")

        entries = run_batch(items, workers=args.workers, on_done=advance)
    refused = [e for e in entries if e["status"] == "refused"]
    for entry in refused:
        sys.stderr.write(f"error: {entry['file']}: {entry['error']}\n")
    if args.json:
        print_json(entries)
    else:
        for entry in entries:
            if entry["status"] == "imported":
                print(f"imported {entry['name']} ({entry['family']}, "
                      f"{1000 * entry['mass_kg']:.0f} g) from {entry['file']} in "
                      f"{entry['seconds']:.1f} s")  # fmt: skip
                for warning in entry.get("warnings", []):
                    print(f"  warning: {warning}")
            elif entry["status"] == "skipped":
                print(f"skipped {entry['name']} (already in the library) from {entry['file']}")
        counts = {s: sum(e["status"] == s for e in entries) for s in ("imported", "skipped")}
        print(f"{counts['imported']} imported, {counts['skipped']} skipped, {len(refused)} refused")
    return 2 if refused else 0


def cmd_generate(args: argparse.Namespace) -> int:
    from rich.progress import Progress

    from graspsim.assets.generated import GenerateRequest, generate_user_objects, generated_specs

    request = GenerateRequest(
        family=args.family,
        count=args.count,
        jitter=args.jitter,
        seed=args.seed,
        name_prefix=args.name_prefix,
        overwrite=args.overwrite,
    )
    generated_specs(request)  # refuse bad input before the progress bar draws
    with Progress(console=stderr_console(), transient=False) as progress:
        tasks = {
            "generated": progress.add_task(f"generating {args.family}", total=request.count),
            "added": progress.add_task("decomposing (CoACD)", total=request.count),
        }

        def advance(stage: str, name: str) -> None:
            progress.update(tasks[stage], advance=1, description=f"{stage} {name}")

        records = generate_user_objects(request, on_progress=advance)
    rows = [record.to_row() for record in records]
    if args.json:
        print_json(rows)
        return 0
    for row in rows:
        print(
            f"added {row['name']} ({row['family']}): {1000 * row['mass_kg']:.0f} g, "
            f"{'x'.join(f'{1000 * v:.0f}' for v in row['extents_m'])} mm, {row['n_hulls']} hulls"
        )
    return 0


def cmd_remove(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import remove_user_object

    remove_user_object(args.name)
    print(f"removed {args.name}")
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    from rich.progress import Progress

    from graspsim.assets import families
    from graspsim.assets.builtins import build_builtin

    names = args.names or None
    total = len(names) if names else len(families.BUILTIN_OBJECTS)
    with Progress(console=stderr_console(), transient=False) as progress:
        task = progress.add_task("building objects", total=total)

        def advance(name: str) -> None:
            progress.update(task, advance=1, description=f"built {name}")

        written = build_builtin(
            names, out_dir=Path(args.out) if args.out else None, force=args.force,
            on_progress=advance,
        )  # fmt: skip
    print(f"wrote {len(written)} objects")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    objects = add_command(
        commands, "objects", "the object library: built-in kitchen objects and your own meshes",
        "graspsim objects list",
    )  # fmt: skip
    verbs = objects.add_subparsers(dest="verb", required=True, parser_class=Parser)

    listing = add_command(
        verbs, "list", "list built-in and user objects", "graspsim objects list --json"
    )
    listing.add_argument("--json", action="store_true")
    listing.set_defaults(run=cmd_list)

    show = add_command(
        verbs, "show", "render an object and its collision hulls to PNG",
        "graspsim objects show mug_classic -o mug.png",
    )  # fmt: skip
    show.add_argument("name")
    show.add_argument("-o", "--output", default="preview.png")
    show.add_argument("--json", action="store_true")
    show.set_defaults(run=cmd_show)

    add = add_command(
        verbs, "add", "import your own mesh (OBJ, STL, PLY, GLB/GLTF), or a folder of them",
        "graspsim objects add scan.glb --name my_mug --family mug --scale 0.001 --up y\n"
        "  graspsim objects add scans/ 'more/*.stl' --manifest scans.csv --workers 2 --json",
    )  # fmt: skip
    add.add_argument(
        "sources", nargs="+", metavar="MESH|DIR|GLOB",
        help="one mesh with --name, or folders (searched recursively), glob patterns and files",
    )  # fmt: skip
    add.add_argument("--name", default=None, help="the object's name (one mesh)")
    add.add_argument(
        "--family", default=None,
        help="its family (a batch: every file's default; else guessed from the name)",
    )  # fmt: skip
    add.add_argument(
        "--manifest", metavar="FILE.csv", default=None,
        help="a batch's options per file: a header row of file, name, family, scale, up, "
        "opening, wall, density (any but file may be empty; file relative to the manifest)",
    )  # fmt: skip
    add.add_argument(
        "--workers", type=positive_int, default=1, help="a batch's import processes (default 1)"
    )
    add.add_argument("--scale", type=positive_float, default=1.0)
    add.add_argument("--up", choices=["x", "y", "z"], default="z")
    add.add_argument("--opening", default="auto", help="auto | top | none | X,Y,Z,R")
    add.add_argument("--wall", type=positive_float, default=None, help="wall when hollowing (m)")
    add.add_argument("--density", type=positive_float, default=None, help="kg/m^3")
    add.add_argument("--overwrite", action="store_true")
    add.add_argument("--json", action="store_true")
    add.set_defaults(run=cmd_add)

    generate = add_command(
        verbs, "generate", "add jittered instances of a family from the parametric generator",
        "graspsim objects generate mug --count 5 --jitter 0.15 --seed 1",
    )  # fmt: skip
    generate.add_argument("family", help="cup, mug, glass, bottle, jug, can, plate, bowl, pan, pot")
    generate.add_argument("--count", type=positive_int, required=True, help="instances to add")
    generate.add_argument(
        "--jitter", type=finite_float, default=0.1,
        help="each size parameter times a factor in [1 - J, 1 + J] (0 to 0.2; default 0.1)",
    )  # fmt: skip
    generate.add_argument("--seed", type=int, default=0, help="instance i uses seed (S, i)")
    generate.add_argument(
        "--name-prefix", default="gen_", help="names are <prefix><family>_<i:03d> (default gen_)"
    )
    generate.add_argument("--overwrite", action="store_true")
    generate.add_argument("--json", action="store_true")
    generate.set_defaults(run=cmd_generate)

    remove = add_command(verbs, "remove", "delete a user object", "graspsim objects remove my_mug")
    remove.add_argument("name")
    remove.set_defaults(run=cmd_remove)

    build = add_command(
        verbs, "build", "rebuild built-in objects from their generator",
        "graspsim objects build coke_can --out /tmp/kitchen",
    )  # fmt: skip
    build.add_argument("names", nargs="*")
    build.add_argument("--out", default=None, help="folder (default: the package's kitchen/)")
    build.add_argument("--force", action="store_true", help="rebuild even if unchanged")
    build.set_defaults(run=cmd_build)
