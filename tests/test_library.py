"""The built-in kitchen: every object is sound, matches its generator, and rests upright."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
import trimesh

from graspsim.assets import decomposition, families
from graspsim.assets.objects import CONTAINER_FAMILIES, get_object, list_objects
from graspsim.cli import main
from graspsim.config import DEFAULT
from graspsim.errors import UnknownObjectError
from graspsim.scene import TABLE_TOP_Z, object_scene

BUILTINS = [spec.name for spec in families.BUILTIN_OBJECTS]


def test_library_has_twenty_objects_in_eight_families():
    records = [r for r in list_objects() if r.source == "builtin"]
    assert len(records) >= 20
    assert len({r.family for r in records}) >= 8
    assert {r.name for r in records} == set(BUILTINS)


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_is_watertight_and_mass_is_density_times_volume(name):
    record = get_object(name)
    mesh = trimesh.load(record.mesh_path, force="mesh")
    assert mesh.is_watertight and mesh.is_winding_consistent and record.watertight
    assert record.mass_kg == pytest.approx(record.density_kg_m3 * mesh.volume, rel=1e-4)
    assert record.volume_m3 == pytest.approx(mesh.volume, rel=1e-4)
    # Object frame: bottom-centre of the bounding box at the origin.
    assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-6)
    assert (mesh.bounds[0][:2] + mesh.bounds[1][:2]) == pytest.approx([0.0, 0.0], abs=1e-6)
    assert len(record.hulls) == record.n_hulls >= 1
    assert (record.family in CONTAINER_FAMILIES) == (record.opening is not None)


@pytest.mark.parametrize("name", BUILTINS)
def test_shipped_hulls_match_the_generator(name):
    """The shipped decomposition is keyed by the mesh the generator makes today."""
    spec = next(s for s in families.BUILTIN_OBJECTS if s.name == name)
    mesh = families.generate(spec).mesh
    key = decomposition.mesh_key(mesh, DEFAULT.decomposition)
    assert (get_object(name).folder / "hulls.key").read_text().strip() == key


def test_coke_can_is_a_330ml_can():
    record = get_object("coke_can")
    assert record.extents_m == pytest.approx([0.066, 0.066, 0.122], abs=1e-3)
    assert record.family == "can" and record.opening is not None
    assert record.opening.center_m[2] == pytest.approx(0.122, abs=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("name", BUILTINS)
def test_dropped_object_comes_to_rest_upright_on_the_table(name):
    record = get_object(name)
    scene = object_scene(record)
    model, data = scene.model, mujoco.MjData(scene.model)
    data.qpos[2] += 0.02  # dropped from 2 cm
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, nstep=int(1.3 / model.opt.timestep))
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, scene.object_body)
    before = data.qpos[:7].copy()
    mujoco.mj_step(model, data, nstep=int(0.2 / model.opt.timestep))
    up = data.xmat[body].reshape(3, 3)[:, 2]
    tilt_deg = np.degrees(np.arccos(np.clip(up[2], -1, 1)))
    # At rest: it moved < 1 mm and turned < 0.5 deg over the last 0.2 s. (Not the instantaneous
    # velocity: a flat hull on the table chatters by microns, its velocity flipping every step.)
    moved_m = np.linalg.norm(data.qpos[:3] - before[:3])
    turned_deg = np.degrees(2 * np.arccos(min(1.0, abs(float(np.dot(data.qpos[3:7], before[3:]))))))
    assert tilt_deg < 3.0, f"{name} tilted {tilt_deg:.1f} deg"
    assert moved_m < 0.001 and turned_deg < 0.5, (
        f"{name} still moving: {moved_m:.4f} m, {turned_deg:.2f} deg"
    )
    assert data.xpos[body][2] == pytest.approx(TABLE_TOP_Z, abs=0.003)


def test_list_json_has_the_documented_fields(capsys):
    assert main(["objects", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    required = {"name", "family", "source", "mass_kg", "extents_m", "watertight", "n_hulls"}
    for row in rows:
        assert required | {"opening"} <= set(row)
        assert len(row["extents_m"]) == 3
        if row["opening"] is not None:
            assert set(row["opening"]) == {
                "center_m", "normal", "inner_radius_m", "outer_radius_m"
            }  # fmt: skip


def test_show_renders_a_preview(tmp_path, capsys):
    out = tmp_path / "preview.png"
    assert main(["objects", "show", "mug_classic", "-o", str(out)]) == 0
    import imageio.v2 as imageio

    image = imageio.imread(out)
    assert image.shape[0] >= 300 and image.shape[1] >= 600
    assert image[..., :3].std() > 10  # not a blank canvas


def test_unknown_object_is_refused(capfd):
    assert main(["objects", "show", "coke_cann", "-o", "x.png"]) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and "coke_can" in err and len(err.splitlines()) == 1
    with pytest.raises(UnknownObjectError):
        get_object("no_such_thing")
