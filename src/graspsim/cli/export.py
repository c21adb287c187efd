"""``graspsim export``: a dataset in the layouts other grasp learners read (ACRONYM, GraspGen)."""

from __future__ import annotations

import argparse
import sys

from graspsim.cli.common import add_command


def cmd_export(args: argparse.Namespace) -> int:
    from graspsim.dataset.export import export

    def progress(done: int, total: int, label: str) -> None:
        sys.stderr.write(f"export: {done}/{total} grasp files · {label}\n")

    manifest = export(
        args.dataset, args.format, args.out, overwrite=args.overwrite,
        progress=progress if not args.quiet else None,
    )  # fmt: skip
    files = manifest["files"]
    n_grasps = sum(entry["n_grasps"] for entry in files)
    objects = len({entry["object"] for entry in files})
    plural = "" if len(files) == 1 else "s"
    print(
        f"wrote {args.out}: {args.format}, {len(files)} grasp file{plural}, {n_grasps} grasps "
        f"of {objects} object{'' if objects == 1 else 's'}"
    )
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    export = add_command(
        commands, "export",
        "write a dataset in ACRONYM's HDF5 or GraspGen's JSON layout, meshes beside it",
        "graspsim export data.h5 --format acronym --out acronym/",
    )  # fmt: skip
    export.add_argument("dataset", help="a graspsim dataset (.h5)")
    export.add_argument(
        "--format", required=True, metavar="FORMAT",
        help="acronym or graspgen (docs/export.md: the layouts and the gripper frames)",
    )  # fmt: skip
    export.add_argument("--out", required=True, help="the folder to write (new or empty)")
    export.add_argument(
        "--overwrite", action="store_true", help="replace an --out that has files in it"
    )
    export.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    export.set_defaults(run=cmd_export)
