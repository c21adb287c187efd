"""ACRONYM's grasp file (NVlabs/acronym): one HDF5 per object and hand.

    grasps/transforms                        (N, 4, 4) float64  the Franka hand's base frame
    grasps/qualities/flex/object_in_gripper  (N,) int64         graspsim's lift label, 1/0
    grasps/qualities/graspsim/<action>       (N,) int64         each action's label, 1/0
    object/file                              bytes              meshes/<object>.obj
    object/scale, mass, density, volume      float64            1.0, kg, kg/m^3, m^3
    object/com, object/inertia               (3,), (3, 3)       object frame, kg m^2
    gripper/type                             bytes              panda (Franka's), else graspsim's
    gripper/configuration                    (1,) float64       each finger's travel: half the gap
    graspsim/rows                            (N,) int64         the grasps' rows in the dataset

``T_export = T_object_grasp @ T_offset`` with the contact centre at ``(0, 0, 0.1034)`` m in the
exported frame, whatever the hand (``docs/export.md``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import numpy as np

from graspsim.dataset import reader
from graspsim.dataset.export.frames import export_transforms
from graspsim.dataset.export.hands import Hand
from graspsim.dataset.export.source import Group

GRASP_FOLDER = "grasps"


def _string(group: h5py.Group, name: str, text: str) -> None:
    """A variable-length string, read back as bytes (ACRONYM's tools ``.decode`` it)."""
    group.create_dataset(name, data=text, dtype=h5py.string_dtype("utf-8"))


def write_group(
    root: Path, dataset: reader.Dataset, group: Group, hand: Hand, stem: str, mesh: str
) -> dict[str, Any]:
    """Write ``grasps/<stem>.h5`` under ``root``; return its manifest entry."""
    relative = f"{GRASP_FOLDER}/{stem}.h5"
    target = root / relative
    target.parent.mkdir(parents=True, exist_ok=True)
    stored = dataset.objects[group.object_index]
    record = stored.record
    transforms = export_transforms(group.poses, hand.acronym_contact)
    with h5py.File(target, "w") as f:
        f.attrs["graspsim_source_sha256"] = dataset.sha256
        f.attrs["graspsim_frame"] = (
            "the Franka hand's base frame (ACRONYM's): +z approach, +x closing, the pads' "
            "centre at (0, 0, 0.1034) m"
        )
        grasps = f.create_group("grasps")
        grasps.create_dataset("transforms", data=transforms)
        flex = grasps.create_group("qualities/flex")
        flex.create_dataset("object_in_gripper", data=group.labels["lift"].astype(np.int64))
        ours = grasps.create_group("qualities/graspsim")
        for action, labels in group.labels.items():
            ours.create_dataset(action, data=labels.astype(np.int64))
        obj = f.create_group("object")
        _string(obj, "file", mesh)
        obj.create_dataset("scale", data=1.0)
        obj.create_dataset("mass", data=float(stored.mass_kg))
        for name, key in (("density", "density_kg_m3"), ("volume", "volume_m3")):
            if key in record:
                obj.create_dataset(name, data=float(record[key]))
        if "com_m" in record:
            obj.create_dataset("com", data=np.asarray(record["com_m"], dtype=np.float64))
        if "inertia_kg_m2" in record:
            inertia = np.asarray(record["inertia_kg_m2"], dtype=np.float64).reshape(3, 3)
            obj.create_dataset("inertia", data=inertia)
        obj.create_dataset("friction", data=float(dataset.sim_config.physics.friction[0]))
        _string(obj, "graspsim_name", stored.name)
        gripper = f.create_group("gripper")
        _string(gripper, "type", hand.acronym_name)
        gripper.create_dataset("configuration", data=np.array([hand.max_opening_m / 2]))
        _string(gripper, "graspsim_name", hand.name)
        gripper.create_dataset("contact_offset", data=hand.acronym_contact)
        f.create_dataset("graspsim/rows", data=group.rows.astype(np.int64))
    return {
        "object": stored.name,
        "gripper": hand.name,
        "file": relative,
        "mesh": mesh,
        "n_grasps": int(len(group.rows)),
        "contact_offset_m": hand.acronym_contact.tolist(),
    }
