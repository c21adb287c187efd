"""`graspsim export`: ACRONYM's HDF5 and GraspGen's JSON, read back as their own tools would.

The readers here are written from the formats' public descriptions (NVlabs/acronym's
``acronym_tools.load_grasps`` and ``load_mesh``; NVlabs/GraspGen's docs/GRASP_DATASET_FORMAT.md)
with plain h5py, json, numpy, scipy, trimesh and mujoco; the source dataset is read with plain h5py
(docs/dataset.md), never with graspsim's reader. The frames are those of docs/export.md: an
exported transform times ``[0, 0, d, 1]`` is the pads' centre, with ``d`` 0.1034 m for ACRONYM and
the hand's flange-to-pads distance for GraspGen.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.cli import main

pytestmark = pytest.mark.slow

ACRONYM_OFFSET_M = 0.1034  # the Franka hand's base to its pads' centre (docs/export.md)
JOB = ["--objects", "coke_can", "--grasps-per-object", "4", "--actions", "lift,pour"]


def _generate(folder: Path, session_home: Path, *extra: str) -> Path:
    out = folder / "data.h5"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        assert main(["generate", *JOB, *extra, "--workers", "1", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def one_hand(tmp_path_factory, session_home) -> Path:
    return _generate(tmp_path_factory.mktemp("one_hand"), session_home)


@pytest.fixture(scope="module")
def two_hands(tmp_path_factory, session_home) -> Path:
    """TIAGo's hand and the Franka hand; one uniform grasp in four, so that lift fails too."""
    return _generate(
        tmp_path_factory.mktemp("two_hands"), session_home,
        "--gripper", "tiago,panda", "--sampler", "mixed",
    )  # fmt: skip


def _export(data: Path, fmt: str, out: Path) -> Path:
    assert main(["export", str(data), "--format", fmt, "--out", str(out)]) == 0
    return out


# ---------------------------------------------------------------- plain readers


def _source(path: Path) -> dict:
    """The graspsim dataset, read with h5py from docs/dataset.md."""
    with h5py.File(path, "r") as f:
        n, m = f["grasps/pose"].shape[0], len(f["objects/name"])
        source = {
            "poses": f["grasps/pose"][:],
            "object": f["grasps/object_index"][:],
            "hand": f["grasps/gripper_index"][:] if "grasps/gripper_index" in f else np.zeros(n),
            "hands": f["grippers/name"].asstr()[:].tolist() if "grippers" in f else ["tiago"],
            "actions": [str(a) for a in f.attrs["actions"]],
            "names": f["objects/name"].asstr()[:].tolist(),
            "mass": f["objects/mass_kg"][:],
            "vertices": [f[f"objects/geometry/{i}/vertices"][:] for i in range(m)],
            "faces": [f[f"objects/geometry/{i}/faces"][:] for i in range(m)],
        }  # fmt: skip
        source["labels"] = {a: f[f"labels/{a}"][:].astype(bool) for a in source["actions"]}
        source["opening"] = f["grippers/max_opening_m"][:] if "grippers" in f else np.array([0.09])
        source["specs"] = (
            [json.loads(s) for s in f["grippers/spec"].asstr()[:]] if "grippers" in f else []
        )
        source["models"] = {}
        if "grippers" in f:
            for h in range(len(source["hands"])):
                files = {}
                f[f"grippers/model/{h}"].visititems(
                    lambda name, item, files=files: files.__setitem__(name, item[:].tobytes())
                    if isinstance(item, h5py.Dataset) else None
                )  # fmt: skip
                source["models"][h] = files
    return source


def _matrices(poses: np.ndarray) -> np.ndarray:
    transforms = np.tile(np.eye(4), (len(poses), 1, 1))
    transforms[:, :3, :3] = Rotation.from_quat(poses[:, 3:]).as_matrix()
    transforms[:, :3, 3] = poses[:, :3]
    return transforms


def _shift(z: float | np.ndarray) -> np.ndarray:
    shift = np.eye(4)
    shift[:3, 3] = [0.0, 0.0, z] if np.ndim(z) == 0 else z
    return shift


def _read_acronym(path: Path, mesh_root: Path) -> dict:
    """As acronym_tools' load_grasps and load_mesh read a grasp file."""
    with h5py.File(path, "r") as f:
        grasps = {
            "transforms": np.array(f["grasps/transforms"]),
            "success": np.array(f["grasps/qualities/flex/object_in_gripper"]),
            "actions": {k: np.array(v) for k, v in f["grasps/qualities/graspsim"].items()},
            "mesh_file": f["object/file"][()].decode("utf-8"),
            "scale": f["object/scale"][()],
            "mass": f["object/mass"][()],
            "gripper": f["gripper/type"][()].decode("utf-8"),
            "configuration": np.array(f["gripper/configuration"]),
        }
    mesh = trimesh.load(os.path.join(mesh_root, grasps["mesh_file"]), process=False)
    grasps["mesh"] = mesh.apply_scale(grasps["scale"])
    return grasps


def _read_graspgen(path: Path) -> dict:
    """As docs/GRASP_DATASET_FORMAT.md of GraspGen loads a grasp file."""
    with open(path) as handle:
        grasps_dict = json.load(handle)
    return {
        "object_file": grasps_dict["object"]["file"],
        "object_scale": grasps_dict["object"]["scale"],
        "grasps": np.array(grasps_dict["grasps"]["transforms"]),
        "grasp_mask": np.array(grasps_dict["grasps"]["object_in_gripper"]),
        "labels": {a: np.array(v) for a, v in grasps_dict["grasps"]["labels"].items()},
        "gripper": grasps_dict["gripper"],
        "mass": grasps_dict["object"]["mass"],
    }


def _flange_to_pads(source: dict, hand: int, tmp: Path) -> np.ndarray:
    """The pads' centre seen from the hand's flange, with the grasp frame's axes: the stored
    model compiled with mujoco."""
    import mujoco

    spec = source["specs"][hand]
    folder = tmp / f"hand{hand}"
    for name, data in source["models"][hand].items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    model = mujoco.MjModel.from_xml_path(str(folder / spec["mjcf_file"]))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    site = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, spec[n])
            for n in ("grasp_site", "mount_site")}  # fmt: skip
    rotation = data.site_xmat[site["grasp_site"]].reshape(3, 3)
    return rotation.T @ (data.site_xpos[site["grasp_site"]] - data.site_xpos[site["mount_site"]])


def _rows(source: dict, obj: int, hand: int) -> np.ndarray:
    return np.flatnonzero((source["object"] == obj) & (source["hand"] == hand))


def _near_object(points: np.ndarray, vertices: np.ndarray, margin: float) -> np.ndarray:
    low, high = vertices.min(axis=0) - margin, vertices.max(axis=0) + margin
    return np.all((points >= low) & (points <= high), axis=1)


def _check_mesh(mesh: trimesh.Trimesh, source: dict, obj: int) -> None:
    assert np.allclose(mesh.vertices, source["vertices"][obj], atol=1e-9, rtol=0)
    assert np.array_equal(mesh.faces, source["faces"][obj])


# ---------------------------------------------------------------- ACRONYM


def test_acronym_one_file_per_object_and_hand(two_hands, tmp_path):
    out = _export(two_hands, "acronym", tmp_path / "acronym")
    source = _source(two_hands)
    assert source["hands"] == ["tiago", "panda"]
    assert sorted(p.name for p in (out / "grasps").iterdir()) == [
        "coke_can@panda.h5", "coke_can@tiago.h5",
    ]  # fmt: skip
    assert source["labels"]["lift"].any() and not source["labels"]["lift"].all()
    for hand, name in enumerate(source["hands"]):
        grasps = _read_acronym(out / "grasps" / f"coke_can@{name}.h5", out)
        rows = _rows(source, 0, hand)
        assert len(rows) == 4 and grasps["transforms"].shape == (4, 4, 4)
        assert grasps["transforms"].dtype == np.float64
        # Back by the documented offset: T_graspsim = T_acronym @ Tz(+0.1034).
        back = grasps["transforms"] @ _shift(ACRONYM_OFFSET_M)
        assert np.allclose(back, _matrices(source["poses"][rows]), atol=1e-6, rtol=0)
        # The base sits 0.1034 m behind the pads, along the approach (+z).
        behind = source["poses"][rows, :3] - grasps["transforms"][:, :3, 3]
        approach = grasps["transforms"][:, :3, 2]
        assert np.allclose(behind, ACRONYM_OFFSET_M * approach, atol=1e-9)
        # The contact centre lies between the pads, on the object's region.
        centre = (grasps["transforms"] @ np.array([0, 0, ACRONYM_OFFSET_M, 1.0]))[:, :3]
        assert _near_object(centre, source["vertices"][0], source["opening"][hand]).all()
        assert np.array_equal(grasps["success"], source["labels"]["lift"][rows].astype(int))
        assert sorted(grasps["actions"]) == sorted(source["actions"])
        for action, labels in grasps["actions"].items():
            assert np.array_equal(labels, source["labels"][action][rows].astype(int)), action
        assert grasps["mesh_file"] == "meshes/coke_can.obj" and grasps["scale"] == 1.0
        assert grasps["mass"] == pytest.approx(source["mass"][0])
        assert grasps["gripper"] == {"tiago": "tiago", "panda": "panda"}[name]
        assert grasps["configuration"] == pytest.approx([source["opening"][hand] / 2])
        _check_mesh(grasps["mesh"], source, 0)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["format"] == "acronym" and len(manifest["files"]) == 2


def test_acronym_one_hand_names_files_by_object(one_hand, tmp_path):
    out = _export(one_hand, "acronym", tmp_path / "acronym")
    source = _source(one_hand)
    assert [p.name for p in (out / "grasps").iterdir()] == ["coke_can.h5"]
    grasps = _read_acronym(out / "grasps" / "coke_can.h5", out)
    rows = _rows(source, 0, 0)
    back = grasps["transforms"] @ _shift(ACRONYM_OFFSET_M)
    assert np.allclose(back, _matrices(source["poses"][rows]), atol=1e-6, rtol=0)
    assert np.array_equal(grasps["success"], source["labels"]["lift"][rows].astype(int))
    assert np.array_equal(grasps["actions"]["pour"], source["labels"]["pour"][rows].astype(int))
    assert grasps["mesh"].is_watertight
    _check_mesh(grasps["mesh"], source, 0)


# ---------------------------------------------------------------- GraspGen


def test_graspgen_round_trip(two_hands, tmp_path):
    out = _export(two_hands, "graspgen", tmp_path / "graspgen")
    source = _source(two_hands)
    folders = {"tiago": "tiago", "panda": "franka_panda"}  # GraspGen's names for its hands
    assert sorted(p.name for p in (out / "grasp_data").iterdir()) == sorted(folders.values())
    for hand, name in enumerate(source["hands"]):
        grasps = _read_graspgen(out / "grasp_data" / folders[name] / "coke_can.json")
        rows = _rows(source, 0, hand)
        pads = _flange_to_pads(source, hand, tmp_path)
        assert pads[2] > 0.05 and np.allclose(pads[:2], 0, atol=1e-9)
        gripper = grasps["gripper"]
        assert gripper["name"] == folders[name] and gripper["depth"] == pytest.approx(pads[2])
        assert gripper["width"] == pytest.approx(source["opening"][hand])
        assert np.allclose(gripper["contact_offset"], pads, atol=1e-9)
        # Back by the hand's own offset: T_graspsim = T_graspgen @ T(+contact_offset).
        back = grasps["grasps"] @ _shift(pads)
        assert np.allclose(back, _matrices(source["poses"][rows]), atol=1e-6, rtol=0)
        centre = (grasps["grasps"] @ np.append(pads, 1.0))[:, :3]
        assert _near_object(centre, source["vertices"][0], source["opening"][hand]).all()
        mask = grasps["grasp_mask"]
        assert mask.dtype == bool and np.array_equal(mask, source["labels"]["lift"][rows])
        positive = grasps["grasps"][mask]  # the format description's own use of the mask
        assert len(positive) == source["labels"]["lift"][rows].sum()
        assert sorted(grasps["labels"]) == sorted(source["actions"])
        for action, labels in grasps["labels"].items():
            assert np.array_equal(labels, source["labels"][action][rows]), action
        assert grasps["object_file"] == "meshes/coke_can.obj" and grasps["object_scale"] == 1.0
        assert grasps["mass"] == pytest.approx(source["mass"][0])
        mesh = trimesh.load(out / grasps["object_file"], process=False)
        _check_mesh(mesh, source, 0)
        for split in ("train", "valid"):
            listed = (out / "splits" / folders[name] / f"{split}.txt").read_text().split()
            assert listed == ["meshes/coke_can.obj"]


# ---------------------------------------------------------------- refusals


def _refused(capfd, argv: list[str], match: str) -> None:
    capfd.readouterr()
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and match in err, err


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_bad_input_is_refused_and_writes_nothing(one_hand, tmp_path, capfd):
    out = tmp_path / "out"
    argv = ["export", "--format", "acronym", "--out", str(out)]
    _refused(capfd, [*argv[:2], "parquet", *argv[3:], str(one_hand)], "unknown export format")
    text = tmp_path / "notes.h5"
    text.write_text("not a dataset\n")
    _refused(capfd, [*argv, str(text)], "not an HDF5 file")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["grasps/transforms"] = np.zeros((1, 4, 4))
    _refused(capfd, [*argv, str(foreign)], "not a graspsim dataset")
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(one_hand.read_bytes()[: one_hand.stat().st_size // 2])
    _refused(capfd, [*argv, str(truncated)], str(truncated))
    meshless = tmp_path / "meshless.h5"
    shutil.copy(one_hand, meshless)
    with h5py.File(meshless, "a") as f:
        del f["objects/geometry/0/vertices"]
    _refused(capfd, [*argv, str(meshless)], "has no stored mesh")
    _refused(capfd, [*argv, str(tmp_path / "absent.h5")], "no such dataset file")
    assert not out.exists() and _leftovers(tmp_path) == []


def test_a_full_out_is_refused_unless_overwrite(one_hand, tmp_path, capfd):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine\n")
    argv = ["export", str(one_hand), "--format", "graspgen", "--out", str(out)]
    _refused(capfd, argv, "exists and is not empty")
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert main([*argv, "--overwrite"]) == 0
    assert not (out / "keep.txt").exists() and (out / "grasp_data/tiago/coke_can.json").is_file()
    a_file = tmp_path / "a_file"
    a_file.write_text("x\n")
    _refused(capfd, [*argv[:-1], str(a_file), "--overwrite"], "is not a folder")
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main([*argv[:-1], str(empty)]) == 0  # an empty folder is filled
    assert (empty / "manifest.json").is_file() and _leftovers(tmp_path) == []


def test_a_failure_midway_leaves_no_export(one_hand, tmp_path, monkeypatch, capfd):
    from graspsim.dataset import export as export_package
    from graspsim.errors import InputError

    def broken(*args, **kwargs):
        raise InputError("disk full")

    monkeypatch.setitem(export_package.WRITERS, "acronym", broken)
    out = tmp_path / "out"
    _refused(capfd, ["export", str(one_hand), "--format", "acronym", "--out", str(out)], "full")
    assert not out.exists() and _leftovers(tmp_path) == []


def test_progress_on_stderr_summary_on_stdout(two_hands, tmp_path, capfd):
    capfd.readouterr()
    _export(two_hands, "acronym", tmp_path / "out")
    captured = capfd.readouterr()
    assert captured.err.splitlines() == [
        "export: 1/2 grasp files · coke_can (tiago)",
        "export: 2/2 grasp files · coke_can (panda)",
    ]
    assert captured.out.strip() == (
        f"wrote {tmp_path / 'out'}: acronym, 2 grasp files, 8 grasps of 1 object"
    )
