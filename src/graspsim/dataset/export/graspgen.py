"""GraspGen's grasp dataset (NVlabs/GraspGen, docs/GRASP_DATASET_FORMAT.md): one JSON per object
and hand, in a folder per hand, with the split files GraspGen's loader reads.

    grasp_data/<gripper>/<object>.json   {"object": {"file", "scale"},
                                          "grasps": {"transforms", "object_in_gripper"}, ...}
    splits/<gripper>/train.txt, valid.txt   every object's mesh file (one a line, in both)
    meshes/<object>.obj                  the object root: ``object.file`` is relative to it

``grasps.transforms`` are the hand's base link in the object frame (+z approach, +x closing, the
origin at the hand's flange): ``T_export = T_object_grasp @ T_offset`` with the contact centre
at ``gripper.contact_offset`` (``(0, 0, gripper.depth)``) in that frame (``docs/export.md``).
Extra keys: ``grasps.labels`` (action -> bools, graspsim's labels, ``lift`` first),
``grasps.graspsim_rows``, ``object.mass``, ``object.name``, ``gripper`` and ``graspsim``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from graspsim.dataset import reader
from graspsim.dataset.export.frames import export_transforms
from graspsim.dataset.export.hands import Hand
from graspsim.dataset.export.source import Group

GRASP_FOLDER = "grasp_data"
SPLIT_FOLDER = "splits"
SPLITS = ("train", "valid")


def write_group(
    root: Path, dataset: reader.Dataset, group: Group, hand: Hand, stem: str, mesh: str
) -> dict[str, Any]:
    """Write ``grasp_data/<gripper>/<stem>.json`` under ``root``; return its manifest entry."""
    relative = f"{GRASP_FOLDER}/{hand.graspgen_name}/{stem}.json"
    target = root / relative
    target.parent.mkdir(parents=True, exist_ok=True)
    stored = dataset.objects[group.object_index]
    contact = hand.graspgen_contact
    document = {
        "object": {
            "file": mesh,
            "scale": 1.0,
            "mass": float(stored.mass_kg),
            "name": stored.name,
        },
        "grasps": {
            "transforms": export_transforms(group.poses, contact).tolist(),
            "object_in_gripper": group.labels["lift"].astype(bool).tolist(),
            "labels": {a: v.astype(bool).tolist() for a, v in group.labels.items()},
            "graspsim_rows": group.rows.astype(int).tolist(),
        },
        "gripper": {
            "name": hand.graspgen_name,
            "graspsim_name": hand.name,
            "width": hand.max_opening_m,
            "depth": float(contact[2]),
            "contact_offset": contact.tolist(),
            "frame": "the hand's base link at its flange: +z approach, +x closing; the pads' "
            "centre at contact_offset",
        },
        "graspsim": {"source_sha256": dataset.sha256, "actions": list(group.labels)},
    }
    target.write_text(json.dumps(document) + "\n")
    return {
        "object": stored.name,
        "gripper": hand.name,
        "file": relative,
        "mesh": mesh,
        "n_grasps": int(len(group.rows)),
        "contact_offset_m": contact.tolist(),
    }


def write_splits(root: Path, entries: list[dict[str, Any]]) -> None:
    """``splits/<gripper>/train.txt`` and ``valid.txt``: each hand's objects (their mesh files),
    in both, as GraspGen asks of objects used for training and testing alike; split them your
    way."""
    by_hand: dict[str, list[str]] = {}
    for entry in entries:
        folder = Path(entry["file"]).parent.name
        by_hand.setdefault(folder, []).append(entry["mesh"])
    for folder, meshes in by_hand.items():
        target = root / SPLIT_FOLDER / folder
        target.mkdir(parents=True, exist_ok=True)
        for split in SPLITS:
            (target / f"{split}.txt").write_text("".join(f"{m}\n" for m in meshes))
