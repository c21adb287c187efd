"""Exports of a graspsim dataset to the layouts the field's grasp learners read.

``export(path, "acronym" | "graspgen", out)`` writes, into a new folder ``out``:

- ``acronym``: ``grasps/<object>.h5`` in ACRONYM's HDF5 layout (:mod:`.acronym`), one per object,
  or ``grasps/<object>@<hand>.h5`` per object and hand in a file of several hands;
- ``graspgen``: ``grasp_data/<hand>/<object>.json`` in GraspGen's JSON layout (:mod:`.graspgen`)
  and its ``splits/<hand>/``;

with each object's mesh as ``meshes/<object>.obj`` and a ``manifest.json`` (the source file and
its sha256, the frame convention, one entry per grasp file). The frames: :mod:`.frames`, and
``docs/export.md``. The folder appears complete or not at all (:mod:`.staging`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import graspsim
from graspsim.dataset.export import acronym, graspgen
from graspsim.dataset.export.frames import ACRONYM_CONTACT_OFFSET_M, export_transforms
from graspsim.dataset.export.hands import Hand
from graspsim.dataset.export.meshes import write_mesh
from graspsim.dataset.export.source import groups, open_source, safe_name
from graspsim.dataset.export.staging import check_out, staged_folder
from graspsim.errors import InputError

FORMATS = ("acronym", "graspgen")
WRITERS = {"acronym": acronym.write_group, "graspgen": graspgen.write_group}
FRAMES = {
    "acronym": "T_export = T_object_grasp @ T_offset: the Franka hand's base frame (+z approach, "
    "+x closing), the pads' centre at (0, 0, 0.1034) m for every hand",
    "graspgen": "T_export = T_object_grasp @ T_offset: the hand's own base link at its flange "
    "(+z approach, +x closing), the pads' centre at the entry's contact_offset_m",
}
MANIFEST = "manifest.json"

Progress = Callable[[int, int, str], None]


def _stems(names: list[str]) -> list[str]:
    """A distinct file stem per object."""
    stems: list[str] = []
    for i, name in enumerate(names):
        stem = safe_name(name)
        stems.append(stem if stem not in stems else f"{stem}-{i}")
    return stems


def export(
    path: str | Path,
    fmt: str,
    out: str | Path,
    *,
    overwrite: bool = False,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Export the dataset at ``path`` as ``fmt`` into the folder ``out``; return the manifest.

    Refused (:class:`InputError`, nothing written): an unknown format, an ``out`` that is a file
    or a folder with something in it (unless ``overwrite``), a file that is not a graspsim
    dataset, is damaged, or lacks an object's mesh. ``progress(done, total, label)`` is called
    after each grasp file."""
    if fmt not in FORMATS:
        raise InputError(f"unknown export format {fmt!r} (choose from {', '.join(FORMATS)})")
    out = Path(out)
    check_out(out, overwrite)
    dataset = open_source(Path(path))
    hands = [Hand(dataset, h) for h in range(len(dataset.grippers))]
    stems = _stems(dataset.object_names)
    several = len(hands) > 1
    work = list(groups(dataset))
    if fmt == "graspgen":
        for hand in hands:
            hand.graspgen_contact  # noqa: B018  (compile each hand before writing anything)
    manifest: dict[str, Any] = {
        "format": fmt,
        "source": str(Path(path)),
        "source_sha256": dataset.sha256,
        "graspsim_version": graspsim.__version__,
        "actions": list(dataset.actions),
        "frame": FRAMES[fmt],
        "acronym_contact_offset_m": ACRONYM_CONTACT_OFFSET_M,
        "files": [],
    }
    write = WRITERS[fmt]
    with staged_folder(out, overwrite) as root:
        meshes = {i: write_mesh(root, stored, stems[i]) for i, stored in enumerate(dataset.objects)}
        for done, group in enumerate(work, start=1):
            hand = hands[group.gripper_index]
            stem = stems[group.object_index]
            if fmt == "acronym" and several:
                stem = f"{stem}@{safe_name(hand.name)}"
            entry = write(root, dataset, group, hand, stem, meshes[group.object_index])
            manifest["files"].append(entry)
            if progress is not None:
                progress(done, len(work), f"{entry['object']} ({entry['gripper']})")
        if fmt == "graspgen":
            graspgen.write_splits(root, manifest["files"])
        (root / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest


__all__ = ["ACRONYM_CONTACT_OFFSET_M", "FORMATS", "MANIFEST", "export", "export_transforms"]
