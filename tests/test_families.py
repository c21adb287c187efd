"""The parametric object families and the built-in objects."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull

from graspsim.assets import families
from graspsim.assets.families import BUILTIN_OBJECTS, FAMILIES, ObjectSpec, generate
from graspsim.errors import InputError

CONTAINERS = ("cup", "mug", "glass", "bottle", "jug", "can", "bowl", "pot", "pan")
NAMES = [spec.name for spec in BUILTIN_OBJECTS]


@pytest.fixture(scope="module")
def built() -> dict[str, families.GeneratedObject]:
    return {spec.name: generate(spec) for spec in BUILTIN_OBJECTS}


def _surface_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Brute-force distance from each point to the mesh surface (no spatial index needed)."""
    triangles = np.repeat(mesh.triangles[None], len(points), axis=0).reshape(-1, 3, 3)
    queries = np.repeat(points, len(mesh.triangles), axis=0)
    closest = trimesh.triangles.closest_point(triangles, queries)
    return np.linalg.norm(closest - queries, axis=1).reshape(len(points), -1).min(axis=1)


def test_catalogue_covers_the_families() -> None:
    assert len(BUILTIN_OBJECTS) >= 20
    assert len(set(NAMES)) == len(NAMES)
    assert "coke_can" in NAMES
    counts = {family: 0 for family in FAMILIES}
    for spec in BUILTIN_OBJECTS:
        counts[spec.family] += 1
    assert len(FAMILIES) >= 8
    assert all(count >= 2 for count in counts.values()), counts
    assert counts["mug"] >= 3


@pytest.mark.parametrize("name", NAMES)
def test_builtin_is_a_valid_solid_in_the_object_frame(built, name: str) -> None:
    mesh = built[name].mesh
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.is_volume and mesh.volume > 0
    assert mesh.body_count == 1
    assert len(mesh.faces) <= 6000
    lower, upper = mesh.bounds
    assert abs(lower[2]) < 1e-6
    assert np.allclose(0.5 * (lower[:2] + upper[:2]), 0.0, atol=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_builtin_rests_on_its_base(built, name: str) -> None:
    mesh = built[name].mesh
    base = mesh.vertices[mesh.vertices[:, 2] < 1e-6][:, :2]
    hull = ConvexHull(base)
    com = mesh.center_mass[:2]
    # Inside the base hull: on the inner side of every edge, by at least 5 mm.
    margin = -(hull.equations[:, :2] @ com + hull.equations[:, 2]).max()
    assert margin > 0.005, f"centre of mass {com} is only {margin:.4f} m inside the base"


@pytest.mark.parametrize("name", [s.name for s in BUILTIN_OBJECTS if s.family in CONTAINERS])
def test_container_opening_lies_on_its_rim(built, name: str) -> None:
    obj = built[name]
    opening = obj.opening
    assert opening is not None
    assert opening.normal == (0.0, 0.0, 1.0)
    assert 0 < opening.inner_radius_m < opening.outer_radius_m
    center = np.asarray(opening.center_m)
    assert center[2] <= obj.mesh.bounds[1][2] + 1e-6  # booleans round vertices to float32
    angles = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    mid = 0.5 * (opening.inner_radius_m + opening.outer_radius_m)
    ring = center + mid * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(12)])
    assert _surface_distance(obj.mesh, ring).max() < 0.002
    # The mouth is open: no surface near its centre, on the rim plane, 5 mm below or above it.
    probes = center + np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -0.005], [0.0, 0.0, 0.005]])
    assert _surface_distance(obj.mesh, probes).min() > 0.004


@pytest.mark.parametrize("name", [s.name for s in BUILTIN_OBJECTS if s.family in CONTAINERS])
def test_walls_are_at_least_2_5_mm(built, name: str) -> None:
    obj = built[name]
    center = np.asarray(obj.opening.center_m)
    if obj.family == "can":
        center[:2] = 0.0  # a can's mouth sits off its axis, by the rim: cut about the axis
    z = 0.5 * center[2]
    section = obj.mesh.section(plane_origin=[center[0], center[1], z], plane_normal=[0, 0, 1])
    offsets = section.vertices[:, :2] - center[:2]
    # Look along +-y only: handles and spouts stick out along x.
    along_y = np.abs(offsets[:, 0]) < 0.3 * np.abs(offsets[:, 1])
    radii = np.sort(np.hypot(offsets[along_y, 0], offsets[along_y, 1]))
    gaps = np.diff(radii)
    split = int(np.argmax(gaps))
    # Section points on the outer 64-gon's chords sit inside its circle by r (1 - cos(pi/64)).
    sag = radii.max() * (1.0 - np.cos(np.pi / 64)) + 1e-6
    assert gaps[split] >= families.MIN_WALL_M - sag
    assert radii[split] > 0.5 * obj.opening.inner_radius_m  # the gap is the wall, not the axis


def test_plate_has_no_opening(built) -> None:
    assert built["plate_dinner"].opening is None
    assert built["plate_side"].opening is None


def test_coke_can_is_a_330_ml_can(built) -> None:
    can = built["coke_can"]
    assert np.allclose(can.mesh.extents, [0.066, 0.066, 0.122], atol=1e-3)
    assert can.opening.center_m == pytest.approx((0.020, 0.0, 0.122), abs=1e-6)
    assert can.opening.outer_radius_m == pytest.approx(0.013, abs=1e-6)
    assert can.opening.inner_radius_m == pytest.approx(0.009, abs=1e-6)
    assert 0.013 < can.mesh.volume * can.density_kg_m3 < 0.017


def test_densities_and_masses_are_plausible(built) -> None:
    for spec in BUILTIN_OBJECTS:
        obj = built[spec.name]
        assert obj.family == spec.family
        assert obj.density_kg_m3 == families.FAMILY_DENSITY[spec.family] > 0
        assert obj.material == families.FAMILY_MATERIAL[spec.family]
        mass = obj.mesh.volume * obj.density_kg_m3
        assert 0.005 < mass < 2.5, (spec.name, mass)
    pans = [built[s.name] for s in BUILTIN_OBJECTS if s.family == "pan"]
    assert all(pan.mesh.volume * pan.density_kg_m3 < 1.5 for pan in pans)


def test_pan_has_a_long_rising_handle_along_plus_x(built) -> None:
    pan = built["pan_frying"]
    rim = pan.opening
    rise = np.radians(families.family_defaults("pan")["handle_rise_deg"])
    reach = pan.mesh.bounds[1][0] - (rim.center_m[0] + rim.outer_radius_m)
    assert reach == pytest.approx(0.2 * np.cos(rise), abs=0.006)
    handle = pan.mesh.vertices[
        pan.mesh.vertices[:, 0] > rim.center_m[0] + rim.outer_radius_m + 0.01
    ]
    # The rod leaves the pan just under the rim and its tip stands L sin(rise) higher.
    rod_top_at_rim = rim.center_m[2] - families.family_defaults("pan")["handle_drop"]
    assert handle[:, 2].max() - rod_top_at_rim == pytest.approx(0.2 * np.sin(rise), abs=0.006)
    assert handle[:, 2].min() > 0.01


def test_jug_has_a_handle_and_a_spout_on_opposite_sides(built) -> None:
    jug = built["jug_water"]
    rim = jug.opening
    x = jug.mesh.vertices[:, 0] - rim.center_m[0]
    z = jug.mesh.vertices[:, 2]
    assert x.max() > rim.outer_radius_m + 0.04  # handle on +x
    spout = (x < -rim.outer_radius_m - 0.01) & (z > rim.center_m[2])
    assert spout.any()


def test_mug_handle_is_part_of_one_solid(built) -> None:
    mug = built["mug_classic"].mesh
    assert mug.body_count == 1
    assert mug.extents[0] > mug.extents[1] + 0.02


def test_generate_is_deterministic() -> None:
    spec = ObjectSpec("mug_jittered", "mug", {"jitter": 0.1}, seed=7)
    first, second = generate(spec), generate(spec)
    assert np.array_equal(first.mesh.vertices, second.mesh.vertices)
    assert np.array_equal(first.mesh.faces, second.mesh.faces)
    assert first.opening == second.opening


def test_seed_changes_a_jittered_object_only() -> None:
    base = {"jitter": 0.1}
    one = generate(ObjectSpec("a", "bottle", base, seed=1)).mesh
    two = generate(ObjectSpec("b", "bottle", base, seed=2)).mesh
    assert not np.allclose(one.extents, two.extents)
    exact = [generate(ObjectSpec("c", "bottle", {}, seed=seed)).mesh for seed in (1, 2)]
    assert np.array_equal(exact[0].vertices, exact[1].vertices)


def test_jittered_objects_stay_valid() -> None:
    for family in FAMILIES:
        obj = generate(ObjectSpec(family, family, {"jitter": families.MAX_JITTER}, seed=3))
        assert obj.mesh.is_volume
        assert families.rests_upright(obj.mesh)


def test_params_override_defaults_and_are_reported() -> None:
    obj = generate(ObjectSpec("tall_cup", "cup", {"height": 0.12}))
    assert obj.mesh.extents[2] == pytest.approx(0.12)
    assert obj.params["height"] == 0.12
    assert obj.params["top_radius"] == families.family_defaults("cup")["top_radius"]


def test_spec_copies_its_params_and_hashes() -> None:
    params = {"height": 0.1}
    spec = ObjectSpec("x", "cup", params)
    params["height"] = 0.5
    assert spec.params == {"height": 0.1}
    assert hash(spec) == hash(ObjectSpec("x", "cup", {"height": 0.2}))


@pytest.mark.parametrize(
    ("family", "params"),
    [
        ("teapot", {}),
        ("cup", {"radius": 0.03}),
        ("cup", {"height": "tall"}),
        ("cup", {"height": float("nan")}),
        ("cup", {"height": -0.1}),
        ("cup", {"wall": 0.001}),
        ("cup", {"jitter": 0.5}),
        ("cup", {"wall": 0.03}),
        ("mug", {"handle_z": 0.09}),
        ("bottle", {"neck_radius": 0.05}),
        ("plate", {"height": 0.03}),
    ],
)
def test_bad_specs_raise_input_error(family: str, params: dict) -> None:
    with pytest.raises(InputError):
        generate(ObjectSpec("bad", family, params))
