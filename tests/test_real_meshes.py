"""Real meshes from other simulators' asset packs: imported, decomposed, dropped, lifted.

The nine files in tests/data/meshes/ come unmodified from the robosuite, pybullet and metaworld
wheels on PyPI (see NOTICE): multi-part and open (a bottle whose cap is a shell over the neck
with a disc between them, a cup with a hole in its floor over a separate disc, a mug whose
handle is an open tube, a collision mug whose handle is nine open pieces), and closed after
welding (a can, a carton, a cereal box and a loaf in OBJ files split along UV seams, a mug).

Each is imported once (`add_user_object`), decomposed, dropped 2 cm onto the table, where it
must come to rest upright, and lifted by a canonical side grasp built from its mesh. CoACD
runs with fewer MCTS iterations and a coarser threshold here (``FAST_DECOMPOSITION``): the
default parameters take 5 to 60 s a mesh, 160 s for the nine; the repair, the opening, the
hollowing and the physics are the ones every import gets.

Every side grasp approaches along +x, from the table's open -x side: the gripper starts 10 cm
back along the approach with its palm 12.5 cm behind the pads, which from -y would put the palm
inside the bin's wall (y = -0.25 to -0.24 m) and from +y into the target glass. The two
pybullet mugs, whose handles point along +y, are imported turned a quarter turn about z
(``TURNED``), handle along +x, away from the gripper.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from graspsim import paths
from graspsim.assets import mesh_import, mesh_repair, meshes
from graspsim.assets.mesh_import import ImportRequest, add_user_object
from graspsim.cli import main
from graspsim.config import DEFAULT
from graspsim.errors import MeshError
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene import TABLE_TOP_Z, object_scene
from graspsim.sim.label import label_grasp

DATA = Path(__file__).parent / "data" / "meshes"
FAST_DECOMPOSITION = replace(
    DEFAULT,
    decomposition=replace(
        DEFAULT.decomposition, threshold=0.08, max_convex_hull=24, resolution=500,
        mcts_nodes=10, mcts_iterations=40, mcts_max_depth=2,
    ),
)  # fmt: skip
X = (1.0, 0.0, 0.0)
# The deepest any gripper geom may sink into anything during a lift: the pads sink ~0.5 mm into
# what they squeeze; a palm that starts inside the bin's wall sinks 20 to 60 mm.
MAX_PENETRATION_M = 0.003

# file: (family, extra import options, repair method, per-part methods, approach, grasp height)
REAL = {
    "robosuite_can.stl": ("can", {}, "none", ["kept"], X, 0.04),
    "robosuite_bottle.stl": (
        "bottle", {}, "union", ["pymeshfix", "pymeshfix", "dropped"], X, 0.06,
    ),
    "robosuite_milk.stl": ("jug", {"opening": "none"}, "none", ["kept"], X, 0.06),
    "robosuite_cereal.obj": ("other", {}, "none", ["kept"], X, 0.07),
    "robosuite_bread.obj": ("other", {}, "none", ["kept"], X, 0.045),
    "pybullet_mug.obj": ("mug", {}, "union", ["kept", "pymeshfix"], X, 0.05),
    "pybullet_mug_col.obj": (
        "mug", {}, "winding_number", ["kept"] + ["winding_number"] * 9, X, 0.05,
    ),
    "metaworld_cup.stl": ("cup", {}, "union", ["pymeshfix", "kept"], X, 0.045),
    "metaworld_mug.stl": ("mug", {}, "none", ["kept"], X, 0.045),
}  # fmt: skip
TURNED = {"pybullet_mug.obj", "pybullet_mug_col.obj"}  # handle along +y in the file


def turned(path: Path, folder: Path) -> Path:
    """A copy of the OBJ file at ``path`` turned a quarter turn about z, (x, y) -> (y, -x).

    Done on the text (coordinates swapped, one sign flipped), so no coordinate is rounded and
    everything else in the file stays as it was.
    """
    lines = []
    for line in path.read_text().splitlines(keepends=True):
        head, *fields = line.split(" ")
        if head in ("v", "vn"):
            x, y, *rest = fields
            line = " ".join([head, y, x[1:] if x.startswith("-") else "-" + x, *rest])
        lines.append(line)
    copy = folder / path.name
    copy.write_text("".join(lines))
    return copy


def side_grasp(mesh: trimesh.Trimesh, approach, height_m: float) -> tuple[np.ndarray, float]:
    """A horizontal grasp across the object's outline at ``height_m``, and its width there.

    The fingers close along z x approach on the outline (the largest loop of the horizontal
    section); the grasp point is midway between its two sides, and along the approach at the
    middle of where those sides are, but at most 45 mm in from the near side, so the palm
    (55 mm behind the pad centres) stays clear of a deep object.
    """
    approach = np.asarray(approach, dtype=float)
    closing = np.cross([0.0, 0.0, 1.0], approach)
    loops = mesh.section(plane_origin=[0, 0, height_m], plane_normal=[0, 0, 1]).discrete
    outline = max(loops, key=lambda loop: np.prod(np.ptp(loop[:, :2], axis=0)))
    across, along = outline @ closing, outline @ approach
    sides = along[(across >= across.max() - 0.002) | (across <= across.min() + 0.002)]
    depth = min((sides.min() + sides.max()) / 2, along.min() + 0.045)
    position = closing * (across.max() + across.min()) / 2 + approach * depth
    position[2] = height_m
    quaternion = Rotation.from_matrix(frame_from_axes(closing, approach)).as_quat()
    return np.concatenate([position, quaternion]), float(np.ptp(across))


def _rest_on_the_table(record) -> tuple[float, float, float]:
    """Drop from 2 cm; return the tilt (deg), the motion over the last 0.2 s (m), the height."""
    scene = object_scene(record)
    model, data = scene.model, mujoco.MjData(scene.model)
    data.qpos[2] += 0.02
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, nstep=int(1.3 / model.opt.timestep))
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, scene.object_body)
    before = data.qpos[:3].copy()
    mujoco.mj_step(model, data, nstep=int(0.2 / model.opt.timestep))
    up = data.xmat[body].reshape(3, 3)[:, 2]
    tilt_deg = float(np.degrees(np.arccos(np.clip(up[2], -1, 1))))
    return tilt_deg, float(np.linalg.norm(data.qpos[:3] - before)), float(data.xpos[body][2])


@pytest.mark.parametrize("filename", list(REAL))
def test_repair_closes_each_real_mesh(filename):
    family, _, method, part_methods, _, _ = REAL[filename]
    solid, report = mesh_repair.make_watertight(meshes.load_mesh(DATA / filename))
    assert solid.is_watertight and solid.is_winding_consistent and solid.volume > 0
    assert report.method == method, report.summary()
    assert [part.method for part in report.parts] == part_methods
    assert report.n_parts == len(part_methods)
    # Nothing was invented or lost: the bounds stay, the volume changes by under 2 %.
    raw = meshes.load_mesh(DATA / filename)
    assert solid.extents == pytest.approx(raw.extents, abs=1e-3)
    assert abs(report.volume_change) < 0.02
    json.dumps(report.to_dict())


@pytest.mark.slow
@pytest.mark.parametrize("filename", list(REAL))
def test_real_mesh_imports_rests_upright_and_lifts(filename, tmp_path):
    family, extra, method, _, approach, height = REAL[filename]
    path = turned(DATA / filename, tmp_path) if filename in TURNED else DATA / filename
    request = ImportRequest(path, filename.split(".")[0], family, **extra)
    record, report = add_user_object(request, FAST_DECOMPOSITION)
    assert report["repair"]["method"] == method
    assert record.watertight and record.source == "user"
    assert record.n_hulls == len(record.hulls) >= 1
    lower, upper = record.mesh.bounds
    for hull in record.hulls:
        assert np.all(hull >= lower - 2e-3) and np.all(hull <= upper + 2e-3)
    assert (record.opening is None) == (extra.get("opening") == "none" or family == "other")

    tilt_deg, moved_m, height_m = _rest_on_the_table(record)
    assert tilt_deg < 3.0, f"{filename} tilted {tilt_deg:.1f} deg"
    assert moved_m < 0.001, f"{filename} still moving: {moved_m:.4f} m"
    assert height_m == pytest.approx(TABLE_TOP_Z, abs=0.003)

    pose, width = side_grasp(record.mesh, approach, height)
    assert width < 0.085  # the antipodal width limit, under the 90 mm opening
    lift = label_grasp(record, pose, "lift")["results"]["lift"]
    assert lift["valid"], f"{filename}: {lift['reason']} {lift['metrics']}"
    # The approach started clear of the props: nothing but the squeeze sank into anything.
    assert lift["metrics"]["max_penetration_m"] < MAX_PENETRATION_M, lift["metrics"]


def test_the_cli_reports_each_part_of_a_real_mesh(capfd):
    argv = ["objects", "add", str(DATA / "robosuite_bottle.stl"), "--name", "bottle",
            "--family", "other"]  # fmt: skip
    assert main(argv) == 0
    out, err = capfd.readouterr()
    assert out.splitlines()[1:] == [
        "  repair: 3 parts: 2 closed by pymeshfix, 1 flat, dropped; united (manifold3d)",
        "    part 1: 88 faces, open: pymeshfix, 260 cm^3",
        "    part 2: 40 faces, open: pymeshfix, 3.8 cm^3",
        "    part 3: 4 faces, open: dropped",
    ]
    assert "repair: union, volume change +0.0%" in out.splitlines()[0]
    assert main([*argv, "--overwrite", "--json"]) == 0
    repair = json.loads(capfd.readouterr().out)["import"]["repair"]
    assert repair["method"] == "union" and repair["n_parts"] == 3
    assert repair["welded_vertices"] > 0  # an STL stores every triangle's corners apart
    assert [part["method"] for part in repair["parts"]] == ["pymeshfix", "pymeshfix", "dropped"]
    assert repair["volume_after_m3"] == pytest.approx(
        sum(part["volume_m3"] or 0 for part in repair["parts"]), rel=0.01
    )


def test_a_lid_that_does_not_meet_its_can_is_closed_by_the_winding_number():
    """The can as if exported with its lid 5 um off the rim: too far to weld, so body and lid
    are two open parts, and pymeshfix cannot close the lid alone (its rim lies above its
    dished centre). The two are remeshed together from their winding number."""
    raw = trimesh.load(DATA / "robosuite_can.stl", force="mesh", process=False)
    nearly = trimesh.Trimesh(raw.vertices, raw.faces, process=False)
    nearly.merge_vertices(digits_vertex=8)
    body, lid = sorted(mesh_repair._parts(nearly), key=lambda part: part.bounds[0][2])
    lid.apply_translation([0.0, 0.0, 5e-6])
    # 1 mm cells, as any object over 128 mm gets (the default gives this 80 mm can 0.6 mm).
    solid, report = mesh_repair.make_watertight(trimesh.util.concatenate([body, lid]), 64)
    assert report.method == "winding_number" and report.n_parts == 2
    assert {part.method for part in report.parts} == {"winding_number"}
    assert solid.is_watertight and report.remesh_cell_m == pytest.approx(0.001)
    closed, _ = mesh_repair.make_watertight(raw)  # the file as shipped welds shut
    # The lid's bead (the top 2.6 mm) survives, to the grid's half a cell a side, and the
    # volume is the closed can's.
    assert solid.extents == pytest.approx(closed.extents, abs=1.2e-3)
    assert solid.volume == pytest.approx(closed.volume, rel=0.02)


def _refusal(capfd, argv: list[str]) -> str:
    assert main(argv) == 2
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


def test_a_solid_carton_is_refused_with_the_options_that_work(capfd):
    """The issue's milk carton: its gable top has no face to cut a mouth through."""
    path = DATA / "robosuite_milk.stl"
    line = _refusal(capfd, ["objects", "add", str(path), "--name", "milk", "--family", "jug"])
    assert "cannot be placed" in line and "--opening none" in line
    suggested = line.split("--opening ")[-1].split(" ")[0]
    x, y, z, r = (float(v) for v in suggested.split(","))
    assert z == pytest.approx(0.16, abs=1e-3) and 0.003 < r < 0.02
    # The suggested opening does get past the hollowing (decomposition is not the point here).
    solid, _ = mesh_repair.make_watertight(meshes.load_mesh(path))
    placed, _ = meshes.to_object_frame(solid)
    request = ImportRequest(path, "milk", "jug", opening=suggested)
    hollowed, opening, how = mesh_import._place_opening(placed, request, 0.003)
    assert how == "hollowed" and opening.inner_radius_m == pytest.approx(r)
    assert hollowed.is_watertight and hollowed.volume < 0.5 * placed.volume
    assert not (paths.user_objects_dir() / "milk").exists()


def test_a_wall_too_thick_is_refused_naming_one_that_fits(capfd):
    path = DATA / "robosuite_can.stl"
    argv = ["objects", "add", str(path), "--name", "can", "--family", "can", "--wall", "0.03"]
    line = _refusal(capfd, argv)
    assert "30 mm wall does not fit" in line and "--opening none" in line
    wall = float(line.split("--wall ")[1].split(" ")[0])
    assert 0.001 <= wall < 0.03
    solid, _ = mesh_repair.make_watertight(meshes.load_mesh(path))
    placed, _ = meshes.to_object_frame(solid)
    request = ImportRequest(path, "can", "can", wall_m=wall)
    _, _, how = mesh_import._place_opening(placed, request, wall)
    assert how == "hollowed"


@pytest.mark.parametrize(
    ("filename", "family", "hint"),
    [
        ("robosuite_milk.stl", "jug", "(its top centre is at 0,0,0.16)"),
        ("metaworld_mug.stl", "mug", "(or --opening auto: it has a cavity open at the top)"),
    ],
)
def test_an_opening_off_the_object_names_what_would_work(capfd, filename, family, hint):
    argv = ["objects", "add", str(DATA / filename), "--name", "x", "--family", family,
            "--opening", "0.02,0,0.03,0.01"]  # fmt: skip
    line = _refusal(capfd, argv)
    assert "pass --opening X,Y,Z,R with such a centre" in line and line.endswith(hint)


def test_a_real_mesh_in_millimetres_is_refused_naming_scale(capfd):
    argv = ["objects", "add", str(DATA / "robosuite_cereal.obj"), "--name", "cereal",
            "--family", "other", "--scale", "1000"]  # fmt: skip
    assert "--scale" in _refusal(capfd, argv)


def test_a_flat_sheet_is_refused(tmp_path, capfd):
    # The bottle's own cap disc, alone: four coplanar triangles.
    bottle = trimesh.load(DATA / "robosuite_bottle.stl", force="mesh")
    disc = mesh_repair._parts(mesh_repair._welded(bottle)[0])[-1]
    path = tmp_path / "disc.stl"
    disc.export(path)
    line = _refusal(capfd, ["objects", "add", str(path), "--name", "disc", "--family", "other"])
    assert "flat sheet" in line and "zero volume" in line


@pytest.mark.parametrize("suffix", [".ply", ".obj"])
def test_a_point_cloud_is_refused(tmp_path, capfd, suffix):
    points = meshes.load_mesh(DATA / "robosuite_bread.obj").vertices
    path = tmp_path / f"scan{suffix}"
    trimesh.PointCloud(points).export(path)
    line = _refusal(capfd, ["objects", "add", str(path), "--name", "scan", "--family", "other"])
    assert "point cloud" in line and f"{len(points)} points" in line


def test_loose_pieces_that_enclose_nothing_are_refused():
    # The collision mug's loose triangles alone: bits of the caps between its handle pieces.
    raw = trimesh.load(DATA / "pybullet_mug_col.obj", force="mesh", process=False)
    pieces = mesh_repair._parts(trimesh.Trimesh(raw.vertices, raw.faces))
    loose = [piece for piece in pieces if len(piece.faces) == 1]
    assert len(loose) > 10
    with pytest.raises(MeshError, match="cannot be made watertight .* enclose no volume"):
        mesh_repair.make_watertight(trimesh.util.concatenate(loose))
