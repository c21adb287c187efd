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


# A rebuild of a built-in is compared with what ships by its shape, never by its bytes: geometry
# libraries triangulate the same boolean union differently (manifold3d 4.0 merges coplanar
# faces that 3.5 leaves split), which changes the content key and the STL but not the object.
# The shipped assets are the source of truth; each tolerance is far above the float noise of a
# rebuild (the STL stores float32: ~1e-8 m) and far below a change that matters. Measured over
# the 22 built-ins with manifold3d 3.5.5 and 4.0.0 (docs/install.md): volumes at most 9e-8
# apart (relative), bounds 1.2e-8 m, surfaces 1.2e-8 m (Hausdorff), hull counts 4 (31 vs 27).

# Mass is density x volume (checked to 1e-4 above); a 3 mm wall 0.1 mm thicker is already +3 %.
VOLUME_REL_TOL = 1e-4
# 10 um on every side of the box: the extents, and the object frame (bottom centre at origin).
BOUNDS_TOL_M = 1e-5
# 0.1 mm: a fifth of the 0.5 mm the pads sink into what they squeeze.
HAUSDORFF_TOL_M = 1e-4
# CoACD's count moves with the tessellation of the same surface (a jug: 31 or 27 hulls); another
# shape or other decomposition parameters move it further.
HULL_COUNT_REL_TOL = 0.25
SURFACE_SAMPLES = 20_000  # plus every vertex: the extreme points and sharp edges


def _one_sided_distance(a: trimesh.Trimesh, b: trimesh.Trimesh) -> float:
    """The largest distance from ``a``'s surface (its vertices and samples) to ``b``'s."""
    import igl

    samples, _ = trimesh.sample.sample_surface(a, SURFACE_SAMPLES, seed=0)
    points = np.concatenate([np.asarray(a.vertices, dtype=float), samples])
    squared, _, _ = igl.point_mesh_squared_distance(
        points, np.asarray(b.vertices, dtype=float), np.asarray(b.faces, dtype=np.int64)
    )
    return float(np.sqrt(squared.max()))


def hausdorff_m(a: trimesh.Trimesh, b: trimesh.Trimesh) -> float:
    """Symmetric Hausdorff distance between two surfaces, from dense samples of each."""
    return max(_one_sided_distance(a, b), _one_sided_distance(b, a))


@pytest.mark.slow  # CoACD runs (10-20 s an object) where the geometry library is not the lock's
@pytest.mark.parametrize("name", BUILTINS)
def test_shipped_hulls_match_the_generator(name):
    """What the generator makes today is the shipped object: same volume, bounds and surface,
    and a decomposition of as many hulls.

    The decomposition is the one a rebuild (``build_builtin``) would use: the shipped hulls when
    the content key matches (the lock's geometry library), else CoACD's of the rebuilt mesh.
    """
    spec = next(s for s in families.BUILTIN_OBJECTS if s.name == name)
    record = get_object(name)
    shipped = trimesh.load(record.mesh_path, force="mesh")
    rebuilt = families.generate(spec).mesh
    assert rebuilt.is_watertight and rebuilt.is_winding_consistent
    volume = abs(rebuilt.volume - shipped.volume) / shipped.volume
    assert volume <= VOLUME_REL_TOL, f"volumes {volume:.1e} apart (relative)"
    bounds = float(np.abs(rebuilt.bounds - shipped.bounds).max())
    assert bounds <= BOUNDS_TOL_M, f"bounding boxes {1000 * bounds:.3f} mm apart"
    surface = hausdorff_m(rebuilt, shipped)
    assert surface <= HAUSDORFF_TOL_M, f"surfaces {1000 * surface:.3f} mm apart (Hausdorff)"
    hulls, _ = decomposition.cached_decomposition(
        rebuilt, DEFAULT.decomposition, shipped=record.hulls_path
    )
    assert abs(len(hulls) - record.n_hulls) <= HULL_COUNT_REL_TOL * record.n_hulls, (
        f"{len(hulls)} hulls, {record.n_hulls} shipped"
    )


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
