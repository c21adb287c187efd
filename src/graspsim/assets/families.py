"""Parametric kitchen objects: one generator per family, and the built-in named objects.

An object instance is an :class:`ObjectSpec`: a family, its parameters (metres) and a seed.
:func:`generate` turns a spec into a :class:`GeneratedObject`: a single watertight,
winding-consistent triangle mesh in the object frame (origin at the centre of the bottom face of
the AABB, +z up, resting on its flat base), the container opening recorded exactly from the
parameters, and the family's material and density.

Geometry. Bodies are solids of revolution (``trimesh.creation.revolve`` of a closed half-section
in the (r, z) plane, 64 sections) whose section already holds the wall: the outer profile and an
inner profile offset from it perpendicular to each segment (by ``base`` under the floor, by
``wall`` inside vertical walls, blended by slope in between). So a container is a true
thin-walled solid with a cavity open at the top and a flat rim at ``z = height``. Handles (tori,
rods) and spouts (a convex beak with a groove) are cut back to the middle of the wall and
boolean-unioned into the body with manifold3d, so the result is one solid and no face of an
attachment coincides with a wall surface. Walls are at least 2.5 mm.

Jitter. Every family takes ``jitter`` (default 0, at most 0.2): each size parameter except the
wall and floor thicknesses is multiplied by its own factor drawn uniformly from
``[1 - jitter, 1 + jitter]`` with ``numpy.random.default_rng(seed)``, in sorted parameter
order, so the same spec always gives the same mesh and the built-ins (jitter 0) are exact.
Factors that give an impossible shape (a handle above the rim, a plate well 10 mm deep) are
drawn again from the same stream, up to 20 times, which keeps :func:`generate` deterministic.

Materials (masses are ``mesh.volume * density``; the built-ins' are listed above
:data:`BUILTIN_OBJECTS`):

* cup, mug, plate, bowl: ceramic, 2300 kg/m^3;
* glass, bottle: soda-lime glass, 2500 kg/m^3;
* jug: polypropylene, 950 kg/m^3;
* can: aluminium at an *effective* 200 kg/m^3: a real can wall is ~0.1 mm thick, the mesh wall
  2.5 mm, so the density is scaled down until the empty ``coke_can`` weighs ~15 g;
* pan: aluminium, 2700 kg/m^3 (in steel the 3 mm walls and rod handle would weigh ~2 kg);
* pot: aluminium, 2700 kg/m^3 (in steel the 2.5 mm walls would weigh 1.3 to 1.9 kg, more than
  a 2 x 16 N parallel gripper holds by friction);
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import trimesh
from scipy.spatial import Delaunay, QhullError

from graspsim.assets.opening import Opening
from graspsim.errors import InputError

MIN_WALL_M = 0.0025
MAX_JITTER = 0.2
_JITTER_ATTEMPTS = 20
_SECTIONS = 64
_UP = (0.0, 0.0, 1.0)
# Parameters that set a wall or floor thickness: never jittered, never below MIN_WALL_M.
_THICKNESS_KEYS = frozenset({"wall", "base", "thickness"})

FAMILY_MATERIAL: dict[str, str] = {
    "cup": "ceramic",
    "mug": "ceramic",
    "glass": "glass",
    "bottle": "glass",
    "jug": "plastic",
    "can": "aluminium",
    "plate": "ceramic",
    "bowl": "ceramic",
    "pan": "aluminium",
    "pot": "aluminium",
}
FAMILY_DENSITY: dict[str, float] = {
    "cup": 2300.0,
    "mug": 2300.0,
    "glass": 2500.0,
    "bottle": 2500.0,
    "jug": 950.0,
    "can": 200.0,
    "plate": 2300.0,
    "bowl": 2300.0,
    "pan": 2700.0,
    "pot": 2700.0,
}

_DEFAULTS: dict[str, dict[str, float]] = {
    "cup": {
        "bottom_radius": 0.026,
        "top_radius": 0.036,
        "height": 0.085,
        "wall": 0.003,
        "base": 0.005,
    },
    "mug": {
        "bottom_radius": 0.040,
        "top_radius": 0.041,
        "height": 0.095,
        "wall": 0.004,
        "base": 0.006,
        "handle_radius": 0.028,
        "handle_tube": 0.006,
        "handle_z": 0.050,
    },
    "glass": {
        "bottom_radius": 0.030,
        "top_radius": 0.034,
        "height": 0.100,
        "wall": 0.0025,
        "base": 0.008,
    },
    "bottle": {
        "body_radius": 0.0375,
        "body_height": 0.190,
        "shoulder_height": 0.060,
        "neck_radius": 0.0145,
        "height": 0.300,
        "wall": 0.0025,
        "base": 0.004,
    },
    "jug": {
        "bottom_radius": 0.062,
        "top_radius": 0.056,
        "height": 0.210,
        "wall": 0.003,
        "base": 0.004,
        "handle_radius": 0.050,
        "handle_tube": 0.008,
        "handle_z": 0.125,
        "spout_length": 0.018,
        "spout_width": 0.032,
        "spout_rise": 0.006,
    },
    "can": {
        "radius": 0.033,
        "height": 0.122,
        "wall": 0.0025,
        "mouth_radius": 0.009,
        "mouth_offset": 0.020,
    },
    "plate": {"radius": 0.135, "foot_radius": 0.080, "height": 0.013, "thickness": 0.005},
    "bowl": {
        "top_radius": 0.075,
        "foot_radius": 0.035,
        "height": 0.065,
        "wall": 0.004,
        "base": 0.005,
    },
    "pan": {
        "top_radius": 0.120,
        "bottom_radius": 0.105,
        "height": 0.045,
        "wall": 0.003,
        "base": 0.003,
        "handle_length": 0.200,
        "handle_radius": 0.011,
        "handle_drop": 0.006,
        "handle_rise_deg": 15.0,
    },
    "pot": {
        "radius": 0.090,
        "height": 0.120,
        "wall": 0.0025,
        "base": 0.003,
        "handle_radius": 0.020,
        "handle_tube": 0.005,
        "handle_drop": 0.015,
    },
}


@dataclass(frozen=True)
class ObjectSpec:
    """One object instance: ``family`` generator, its ``params`` (metres) and ``seed``.

    ``params`` only overrides the family's defaults (see the ``make_<family>`` docstrings). It is
    copied on construction and left out of the hash, so specs hash by name, family and seed.
    """

    name: str
    family: str
    params: dict[str, float] = field(default_factory=dict, hash=False)
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", dict(self.params))


@dataclass
class GeneratedObject:
    """A generated mesh in the object frame, its opening (None: no container) and material.

    ``params`` are the values actually used: the defaults, overridden, after jitter.
    """

    mesh: trimesh.Trimesh
    family: str
    opening: Opening | None
    density_kg_m3: float
    material: str
    params: dict[str, float] = field(default_factory=dict)


def make_cup(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A handleless ceramic cup: a truncated cone, thin wall, flat floor, open top.

    Parameters (metres, defaults): ``bottom_radius`` 0.026 and ``top_radius`` 0.036 (outer
    radii at the floor and at the rim), ``height`` 0.085, ``wall`` 0.003, ``base`` 0.005 (floor
    thickness), ``jitter`` 0. Opening: the rim at ``z = height``, inner radius = where the inner
    wall meets the rim plane (about ``top_radius - wall``), outer radius = ``top_radius``.
    """
    return _make("cup", params, rng, partial(_build_tapered, "cup"))


def _build_tapered(family: str, p: dict[str, float]) -> GeneratedObject:
    """Cup and glass: a truncated-cone vessel, nothing attached."""
    outer = _taper_path(p["bottom_radius"], p["top_radius"], p["height"])
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, p["height"]), _UP, inner_top, p["top_radius"])
    return _finish(family, _revolve(profile), opening, p)


def make_mug(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A ceramic mug: a slightly tapered cylinder with a round loop handle on the +x side.

    Parameters (metres, defaults): ``bottom_radius`` 0.040, ``top_radius`` 0.041, ``height``
    0.095, ``wall`` 0.004, ``base`` 0.006, ``handle_radius`` 0.028 (centre-line radius of the
    ring), ``handle_tube`` 0.006 (radius of its cross-section), ``handle_z`` 0.050 (height of the
    ring centre, which sits on the outer wall so half the ring sticks out), ``jitter`` 0. The
    ring must lie between the floor and the rim. Opening as for :func:`make_cup`.
    """
    return _make("mug", params, rng, _build_mug)


def _build_mug(p: dict[str, float]) -> GeneratedObject:
    height = p["height"]
    outer = _taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    ring = _side_handle("mug", p)
    mesh = _attach(_revolve(profile), [ring], _mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), _UP, inner_top, p["top_radius"])
    return _finish("mug", mesh, opening, p)


def make_glass(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A drinking glass: tall, slightly tapered, 2.5 mm wall, thick floor, open top.

    Parameters (metres, defaults): ``bottom_radius`` 0.030, ``top_radius`` 0.034, ``height``
    0.100, ``wall`` 0.0025, ``base`` 0.008, ``jitter`` 0. Opening as for :func:`make_cup`.
    """
    return _make("glass", params, rng, partial(_build_tapered, "glass"))


def make_bottle(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A hollow glass bottle: cylindrical body, S-curved shoulder, narrow neck, open mouth.

    Parameters (metres, defaults): ``body_radius`` 0.0375, ``body_height`` 0.190 (top of the
    cylindrical part), ``shoulder_height`` 0.060 (the shoulder narrows along a half cosine from
    ``body_radius`` to ``neck_radius``), ``neck_radius`` 0.0145 (outer), ``height`` 0.300
    (the mouth), ``wall`` 0.0025, ``base`` 0.004, ``jitter`` 0. Opening: the mouth at
    ``z = height``, inner radius ``neck_radius - wall``, outer radius ``neck_radius``.
    """
    return _make("bottle", params, rng, _build_bottle)


def _build_bottle(p: dict[str, float]) -> GeneratedObject:
    body_r, neck_r, height = p["body_radius"], p["neck_radius"], p["height"]
    shoulder_top = p["body_height"] + p["shoulder_height"]
    if not neck_r < body_r or not shoulder_top < height:
        raise InputError("bottle needs neck_radius < body_radius and a neck above the shoulder")
    if neck_r - p["wall"] < 0.004:
        raise InputError("bottle neck is too narrow for its wall (mouth radius < 4 mm)")
    s = np.linspace(0.0, 1.0, 9)
    shoulder = np.column_stack(
        [
            neck_r + (body_r - neck_r) * 0.5 * (1.0 + np.cos(np.pi * s)),
            p["body_height"] + p["shoulder_height"] * s,
        ]
    )
    outer = np.vstack([[(0.0, 0.0), (body_r, 0.0)], shoulder, [(neck_r, height)]])
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, height), _UP, inner_top, neck_r)
    return _finish("bottle", _revolve(profile), opening, p)


def make_jug(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A plastic jug: tapered body, a loop handle on +x and a pouring spout on -x.

    Parameters (metres, defaults): ``bottom_radius`` 0.062, ``top_radius`` 0.056, ``height``
    0.210, ``wall`` 0.003, ``base`` 0.004, ``handle_radius`` 0.050, ``handle_tube`` 0.008,
    ``handle_z`` 0.125 (handle ring as for :func:`make_mug`), ``spout_length`` 0.018 (how far
    the spout tip sticks out past the rim), ``spout_width`` 0.032 (at the rim; the tip is 3/4 of
    it), ``spout_rise`` 0.006 (how much the groove floor climbs from the rim to the tip),
    ``jitter`` 0. The spout is a convex beak on the rim with a round groove whose floor starts
    1 mm above the rim, so the rim itself stays a flat ring at ``z = height``; the AABB top is
    the spout's, ``spout_rise + 6 mm`` above the rim. Opening as for :func:`make_cup`.
    """
    return _make("jug", params, rng, _build_jug)


def _build_jug(p: dict[str, float]) -> GeneratedObject:
    height = p["height"]
    outer = _taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    ring = _side_handle("jug", p)
    spout = _spout(p, inner_top)
    mesh = _attach(_revolve(profile), [ring, spout], _mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), _UP, inner_top, p["top_radius"])
    return _finish("jug", mesh, opening, p)


def make_can(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A drinks can: a closed hollow cylinder with a round mouth in the lid, near its rim.

    Parameters (metres, defaults): ``radius`` 0.033, ``height`` 0.122 (a 330 ml can),
    ``wall`` 0.0025 (side wall, floor and lid), ``mouth_radius`` 0.009, ``mouth_offset`` 0.020
    (from the can's axis along +x: a real can's mouth sits by the rim, its edge 1.5 mm from the
    inner wall, so that contents reach it when the can is tipped), ``jitter`` 0.
    Opening: centre = the mouth centre on the lid, inner radius = ``mouth_radius``, outer radius
    = ``radius - mouth_offset`` (the largest circle about the mouth that stays on the lid).
    """
    return _make("can", params, rng, _build_can)


def _build_can(p: dict[str, float]) -> GeneratedObject:
    radius, height, wall, mouth = p["radius"], p["height"], p["wall"], p["mouth_radius"]
    offset = p["mouth_offset"]
    if not offset + mouth <= radius - wall - 0.001 or height < 4 * wall:
        raise InputError("can mouth must fit inside the lid, and the can must be taller")
    shell = _revolve(np.array([(0.0, 0.0), (radius, 0.0), (radius, height), (0.0, height)]))
    cavity = _revolve(
        np.array(
            [
                (0.0, wall),
                (radius - wall, wall),
                (radius - wall, height - wall),
                (0.0, height - wall),
            ]
        )  # fmt: skip
    )
    hole = trimesh.creation.cylinder(radius=mouth, height=4 * wall, sections=32)
    hole.apply_translation([offset, 0.0, height - wall / 2])
    body = trimesh.boolean.difference([shell, cavity, hole], engine="manifold")
    # Outer rim radius: the largest circle about the mouth that stays on the lid.
    opening = Opening((offset, 0.0, height), _UP, mouth, radius - offset)
    return _finish("can", body, opening, p)


def make_plate(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A plate: a shallow dish of constant thickness on a flat foot; no opening.

    Parameters (metres, defaults): ``radius`` 0.135, ``foot_radius`` 0.080 (flat bottom, and
    flat floor of the well above it), ``height`` 0.013, ``thickness`` 0.005, ``jitter`` 0.
    Outside the foot the underside and the top rise in parallel to the rim edge at ``radius``;
    the well is ``height - thickness`` deep, kept below 10 mm so that a plate never reads as a
    cavity. Opening: None.
    """
    return _make("plate", params, rng, _build_plate)


def _build_plate(p: dict[str, float]) -> GeneratedObject:
    radius, foot, height, thickness = p["radius"], p["foot_radius"], p["height"], p["thickness"]
    if not foot < radius or not thickness < height:
        raise InputError("plate needs foot_radius < radius and thickness < height")
    if height - thickness >= 0.01:
        raise InputError("plate well must be shallower than 10 mm (height - thickness)")
    profile = np.array(
        [
            (0.0, 0.0),
            (foot, 0.0),
            (radius, height - thickness),
            (radius, height),
            (foot, thickness),
            (0.0, thickness),
        ]
    )
    return _finish("plate", _revolve(profile), None, p)


def make_bowl(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A ceramic bowl: a quarter-ellipse wall from a flat foot up to a vertical rim.

    Parameters (metres, defaults): ``top_radius`` 0.075 (outer rim), ``foot_radius`` 0.035
    (flat base), ``height`` 0.065, ``wall`` 0.004, ``base`` 0.005, ``jitter`` 0. The outer
    profile is ``r = foot + (top - foot) sin t``, ``z = height (1 - cos t)``, t in [0, pi/2]
    (12 segments). Opening as for :func:`make_cup`.
    """
    return _make("bowl", params, rng, _build_bowl)


def _build_bowl(p: dict[str, float]) -> GeneratedObject:
    top, foot, height = p["top_radius"], p["foot_radius"], p["height"]
    if not foot < top:
        raise InputError("bowl needs foot_radius < top_radius")
    t = np.linspace(0.0, 0.5 * np.pi, 13)
    arc = np.column_stack([foot + (top - foot) * np.sin(t), height * (1.0 - np.cos(t))])
    outer = np.vstack([[(0.0, 0.0)], arc])
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, height), _UP, inner_top, top)
    return _finish("bowl", _revolve(profile), opening, p)


def make_pan(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A frying pan: a shallow flared open dish with a long straight rod handle along +x.

    Parameters (metres, defaults): ``top_radius`` 0.120 and ``bottom_radius`` 0.105 (outer),
    ``height`` 0.045, ``wall`` 0.003, ``base`` 0.003, ``handle_length`` 0.200 (from the rim's
    outer edge to the rod's end), ``handle_radius`` 0.011, ``handle_drop`` 0.006 (rod top below
    the rim where it leaves the pan), ``handle_rise_deg`` 15 (the handle rises from the rim, as
    real ones do; its tip stands ~8 cm above the table), ``jitter`` 0. Opening (a pan holds
    contents): the rim, as for :func:`make_cup`.
    """
    return _make("pan", params, rng, _build_pan)


def _build_pan(p: dict[str, float]) -> GeneratedObject:
    height, rod_r = p["height"], p["handle_radius"]
    outer = _taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    z_rod = height - p["handle_drop"] - rod_r
    if z_rod - rod_r < p["base"]:
        raise InputError("pan handle does not fit below the rim")
    # Horizontal out to the rim, then rising like a real pan's handle, with a ball at the bend.
    rise = math.radians(p["handle_rise_deg"])
    bend = (p["top_radius"], 0.0, z_rod)
    tip = (
        bend[0] + p["handle_length"] * math.cos(rise),
        0.0,
        z_rod + p["handle_length"] * math.sin(rise),
    )
    root = trimesh.creation.cylinder(rod_r, segment=[(0.0, 0.0, z_rod), bend], sections=24)
    arm = trimesh.creation.cylinder(rod_r, segment=[bend, tip], sections=24)
    knee = trimesh.creation.icosphere(subdivisions=2, radius=rod_r)
    knee.apply_translation(bend)
    handle = trimesh.boolean.union([root, arm, knee], engine="manifold")
    mesh = _attach(_revolve(profile), [handle], _mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), _UP, inner_top, p["top_radius"])
    return _finish("pan", mesh, opening, p)


def make_pot(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A cooking pot: a deep open cylinder with two small loop handles on +x and -x.

    Parameters (metres, defaults): ``radius`` 0.090 (outer), ``height`` 0.120, ``wall``
    0.0025, ``base`` 0.003, ``handle_radius`` 0.020 (centre-line radius of each horizontal
    ring, centred on the outer wall), ``handle_tube`` 0.005, ``handle_drop`` 0.015 (ring centre
    below the rim), ``jitter`` 0. Opening as for :func:`make_cup`.
    """
    return _make("pot", params, rng, _build_pot)


def _build_pot(p: dict[str, float]) -> GeneratedObject:
    radius, height = p["radius"], p["height"]
    if p["handle_drop"] < p["handle_tube"] or p["handle_drop"] + p["handle_tube"] > height:
        raise InputError("pot handles must sit below the rim")
    outer = _taper_path(radius, radius, height)
    profile, inner_top = _shell_profile(outer, p["wall"], p["base"])
    z_ring = height - p["handle_drop"]
    rings = [
        _ring(p["handle_radius"], p["handle_tube"], (side * radius, 0.0, z_ring), vertical=False)
        for side in (1.0, -1.0)
    ]
    mesh = _attach(_revolve(profile), rings, _mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), _UP, inner_top, radius)
    return _finish("pot", mesh, opening, p)


FAMILIES: dict[str, Callable[[Mapping[str, float], np.random.Generator], GeneratedObject]] = {
    "cup": make_cup,
    "mug": make_mug,
    "glass": make_glass,
    "bottle": make_bottle,
    "jug": make_jug,
    "can": make_can,
    "plate": make_plate,
    "bowl": make_bowl,
    "pan": make_pan,
    "pot": make_pot,
}


def generate(spec: ObjectSpec) -> GeneratedObject:
    """Build the object of ``spec``; the same spec always gives the same mesh.

    Raises :class:`InputError` for an unknown family, an unknown or invalid parameter, or
    parameters that give an impossible shape.
    """
    maker = FAMILIES.get(spec.family)
    if maker is None:
        raise InputError(f"unknown object family {spec.family!r}; known: {', '.join(FAMILIES)}")
    return maker(spec.params, np.random.default_rng(spec.seed))


def family_defaults(family: str) -> dict[str, float]:
    """The default parameters of ``family`` (a copy), without ``jitter``."""
    if family not in _DEFAULTS:
        raise InputError(f"unknown object family {family!r}; known: {', '.join(FAMILIES)}")
    return dict(_DEFAULTS[family])


def rests_upright(mesh: trimesh.Trimesh, tolerance_m: float = 1e-6) -> bool:
    """Does the centre of mass (uniform density) lie over the base the mesh stands on?

    The base is the convex hull of the vertices within ``tolerance_m`` of the AABB bottom.
    """
    z_min = mesh.bounds[0][2]
    contact = mesh.vertices[mesh.vertices[:, 2] <= z_min + tolerance_m][:, :2]
    if len(contact) < 3:
        return False
    try:
        hull = Delaunay(contact)
    except QhullError:  # all contact points on a line
        return False
    return bool(hull.find_simplex(mesh.center_mass[:2]) >= 0)


# The built-in named objects (jitter 0). Masses at the family density, from mesh.volume:
#   cup_small 105 g, cup_large 185 g; mug_classic 289 g, mug_tall 312 g, mug_wide 335 g;
#   glass_tumbler 169 g, glass_highball 225 g; bottle_wine 400 g, bottle_beer 247 g;
#   jug_water 295 g, jug_milk 189 g; coke_can 14.9 g, can_slim 12.3 g;
#   plate_dinner 657 g, plate_side 325 g; bowl_cereal 339 g, bowl_small 194 g, bowl_salad 714 g;
#   pan_frying 742 g (24 cm), pan_small 340 g (18 cm, 2.5 mm walls, a 16 mm handle rising 25
#   deg: light enough to lift by its handle, see the README); pot_small 0.44 kg, pot_stock
#   0.67 kg (aluminium).
BUILTIN_OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("cup_small", "cup", {"bottom_radius": 0.024, "top_radius": 0.033, "height": 0.075}),
    ObjectSpec("cup_large", "cup", {"bottom_radius": 0.030, "top_radius": 0.042, "height": 0.105}),
    ObjectSpec("mug_classic", "mug", {}),
    ObjectSpec(
        "mug_tall",
        "mug",
        {
            "bottom_radius": 0.036,
            "top_radius": 0.038,
            "height": 0.120,
            "handle_radius": 0.032,
            "handle_z": 0.062,
        },
    ),
    ObjectSpec(
        "mug_wide",
        "mug",
        {
            "bottom_radius": 0.048,
            "top_radius": 0.050,
            "height": 0.085,
            "handle_radius": 0.026,
            "handle_z": 0.044,
        },
    ),
    ObjectSpec("glass_tumbler", "glass", {}),
    ObjectSpec(
        "glass_highball",
        "glass",
        {"bottom_radius": 0.029, "top_radius": 0.031, "height": 0.150, "base": 0.010},
    ),
    ObjectSpec("bottle_wine", "bottle", {}),
    ObjectSpec(
        "bottle_beer",
        "bottle",
        {
            "body_radius": 0.031,
            "body_height": 0.130,
            "shoulder_height": 0.055,
            "neck_radius": 0.013,
            "height": 0.230,
        },
    ),
    ObjectSpec("jug_water", "jug", {}),
    ObjectSpec(
        "jug_milk",
        "jug",
        {
            "bottom_radius": 0.050,
            "top_radius": 0.046,
            "height": 0.160,
            "handle_radius": 0.038,
            "handle_z": 0.095,
            "spout_width": 0.028,
        },
    ),
    ObjectSpec("coke_can", "can", {}),
    ObjectSpec(
        "can_slim",
        "can",
        {"radius": 0.0265, "height": 0.134, "mouth_radius": 0.0085, "mouth_offset": 0.014},
    ),
    ObjectSpec("plate_dinner", "plate", {}),
    ObjectSpec(
        "plate_side",
        "plate",
        {"radius": 0.100, "foot_radius": 0.060, "height": 0.012, "thickness": 0.0045},
    ),
    ObjectSpec("bowl_cereal", "bowl", {}),
    ObjectSpec("bowl_small", "bowl", {"top_radius": 0.058, "foot_radius": 0.027, "height": 0.048}),
    ObjectSpec("bowl_salad", "bowl", {"top_radius": 0.110, "foot_radius": 0.050, "height": 0.090}),
    ObjectSpec("pan_frying", "pan", {}),
    ObjectSpec(
        "pan_small",
        "pan",
        {
            "top_radius": 0.090,
            "bottom_radius": 0.078,
            "height": 0.035,
            "wall": 0.0025,
            "base": 0.0025,
            "handle_length": 0.160,
            "handle_radius": 0.008,
            "handle_rise_deg": 25.0,
        },
    ),
    ObjectSpec("pot_small", "pot", {"radius": 0.075, "height": 0.090}),
    ObjectSpec("pot_stock", "pot", {}),
)


def _make(
    family: str,
    params: Mapping[str, float],
    rng: np.random.Generator,
    build: Callable[[dict[str, float]], GeneratedObject],
) -> GeneratedObject:
    """Check ``params``, jitter them and build; redraw jitter that gives an impossible shape."""
    values = _checked(family, params)
    jitter = values.pop("jitter")
    error: InputError | None = None
    for _ in range(_JITTER_ATTEMPTS if jitter > 0 else 1):
        try:
            return build(_jittered(values, jitter, rng))
        except InputError as exc:
            error = exc
    raise error


def _checked(family: str, params: Mapping[str, float]) -> dict[str, float]:
    """Defaults overridden by ``params``; names, types and ranges checked."""
    defaults = _DEFAULTS[family]
    unknown = sorted(str(key) for key in params if key not in defaults and key != "jitter")
    if unknown:
        known = ", ".join([*defaults, "jitter"])
        raise InputError(f"unknown parameter(s) {unknown} for family {family!r}; known: {known}")
    merged = {"jitter": 0.0, **defaults, **params}
    values = {key: _number(family, key, value) for key, value in merged.items()}
    if not 0.0 <= values["jitter"] <= MAX_JITTER:
        raise InputError(f"{family}.jitter must be in [0, {MAX_JITTER}], got {values['jitter']}")
    for key, value in values.items():
        if key != "jitter" and value <= 0:
            raise InputError(f"{family}.{key} must be > 0, got {value}")
        if key in _THICKNESS_KEYS and value < MIN_WALL_M:
            raise InputError(f"{family}.{key} must be >= {MIN_WALL_M} m, got {value}")
    return values


def _jittered(
    values: dict[str, float], jitter: float, rng: np.random.Generator
) -> dict[str, float]:
    """Each size parameter times its own factor in ``[1 - jitter, 1 + jitter]``."""
    result = dict(values)
    for key in sorted(values):
        # Draw for thicknesses too, so each key takes the same place in the stream whatever it is.
        factor = 1.0 + jitter * rng.uniform(-1.0, 1.0)
        if key not in _THICKNESS_KEYS:
            result[key] *= factor
    return result


def _number(family: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{family}.{key} must be a number, got {value!r}")
    if not math.isfinite(float(value)):
        raise InputError(f"{family}.{key} must be finite, got {value!r}")
    return float(value)


def _taper_path(bottom_radius: float, top_radius: float, height: float) -> np.ndarray:
    """Outer half-section path of a truncated cone: axis foot, bottom corner, rim corner."""
    return np.array([(0.0, 0.0), (bottom_radius, 0.0), (top_radius, height)])


def _shell_profile(outer: np.ndarray, wall: float, base: float) -> tuple[np.ndarray, float]:
    """Closed half-section of a thin-walled vessel, and its inner rim radius.

    ``outer`` runs from ``(0, 0)`` along the bottom and up the outside to the rim corner
    ``(r_top, height)``. The inner path is offset ``base`` above the floor and ``wall`` inside
    the vertical walls (see :func:`_offset_path`) and ends on the rim plane, which makes the rim
    a flat ring.
    """
    inner = _offset_path(outer, wall, base)
    if np.any(inner[1:, 0] <= 1e-3) or np.any(np.diff(inner[:, 1]) < -1e-12):
        raise InputError("the wall or floor is too thick for the vessel's size")
    if inner[-1, 0] >= outer[-1, 0] - 0.5 * wall:
        raise InputError("the rim is thinner than the wall")
    return np.vstack([outer, inner[::-1]]), float(inner[-1, 0])


def _mid_wall_solid(outer: np.ndarray, wall: float, base: float) -> trimesh.Trimesh:
    """Solid bounded by the middle of the wall and floor, extended 10 cm above the rim.

    Attachments are cut back to it, so they end inside the wall and no face of theirs
    coincides with a wall surface (coplanar faces make booleans fragile).
    """
    inner = _offset_path(outer, 0.5 * wall, 0.5 * base)
    top = outer[-1, 1] + 0.1
    profile = np.vstack([inner, [(inner[-1, 0], top), (0.0, top)]])
    return _revolve(profile)


def _offset_path(outer: np.ndarray, wall: float, base: float) -> np.ndarray:
    """Path offset inwards by ``base`` on level segments, ``wall`` on vertical ones.

    A segment at slope angle a (from the horizontal) is offset by ``base + (wall - base) sin a``,
    so every segment is at least ``min(wall, base)`` thick.
    Each vertex is where consecutive offset segments meet (a mitre). The path starts on the
    axis and ends on the rim plane ``z = outer[-1, 1]``.
    """
    starts, ends = outer[:-1], outer[1:]
    directions = ends - starts
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    # Left normals point into the wall because the section is walked anticlockwise.
    normals = np.column_stack([-directions[:, 1], directions[:, 0]])
    # Blend from the floor thickness on level segments to the wall on vertical ones: a jump
    # between two nearly parallel segments would throw their mitre far off.
    distances = base + (wall - base) * np.abs(directions[:, 1])
    anchors = starts + normals * distances[:, None]
    points = [_intersect(anchors[0], directions[0], np.zeros(2), np.array([0.0, 1.0]))]
    for i in range(len(anchors) - 1):
        points.append(_intersect(anchors[i], directions[i], anchors[i + 1], directions[i + 1]))
    rim = np.array([0.0, outer[-1, 1]])
    points.append(_intersect(anchors[-1], directions[-1], rim, np.array([1.0, 0.0])))
    return np.array(points)


def _intersect(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Intersection of the lines ``p + t u`` and ``q + s v``; ``q`` when they are parallel."""
    cross = u[0] * v[1] - u[1] * v[0]
    if abs(cross) < 1e-12:
        return q.copy()
    t = ((q[0] - p[0]) * v[1] - (q[1] - p[1]) * v[0]) / cross
    return p + t * u


def _revolve(profile: np.ndarray) -> trimesh.Trimesh:
    """Solid of revolution about +z of a closed (r, z) polygon, outward-facing."""
    profile = np.asarray(profile, dtype=float)
    if not np.allclose(profile[0], profile[-1]):
        profile = np.vstack([profile, profile[:1]])
    r, z = profile[:, 0], profile[:, 1]
    if np.sum(r[:-1] * z[1:] - r[1:] * z[:-1]) < 0:
        # revolve() faces outwards only for anticlockwise sections.
        profile = profile[::-1]
    return trimesh.creation.revolve(profile, sections=_SECTIONS)


def _ring(
    radius: float, tube: float, center: tuple[float, float, float], *, vertical: bool
) -> trimesh.Trimesh:
    """A torus of centre-line ``radius`` and tube ``tube``; vertical: in the x-z plane."""
    transform = trimesh.transformations.translation_matrix(center)
    if vertical:
        transform = transform @ trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    return trimesh.creation.torus(radius, tube, 32, 12, transform=transform)


def _side_handle(family: str, p: Mapping[str, float]) -> trimesh.Trimesh:
    """Vertical loop handle on +x: a ring in the x-z plane centred on the tapered outer wall."""
    height, z_ring = p["height"], p["handle_z"]
    reach = p["handle_radius"] + p["handle_tube"]
    if z_ring - reach < 0 or z_ring + reach > height:
        raise InputError(f"{family} handle ring must lie between the floor and the rim")
    x_ring = p["bottom_radius"] + (p["top_radius"] - p["bottom_radius"]) * z_ring / height
    return _ring(p["handle_radius"], p["handle_tube"], (x_ring, 0.0, z_ring), vertical=True)


def _spout(p: Mapping[str, float], inner_top: float) -> trimesh.Trimesh:
    """Pouring beak on the rim at -x: a convex wedge minus a round groove along its axis.

    Along ``u = -x`` the groove floor climbs from 1 mm above the rim at the inner rim edge by
    ``spout_rise`` to the tip at ``top_radius + spout_length``; the side walls stand 5 mm above
    the floor; the underside runs from 20 mm below the rim at the outer wall to 5 mm below the
    floor at the tip. Parts inside the wall are cut off later (see :func:`_attach`).
    """
    rim_z, top_r = p["height"], p["top_radius"]
    tip = top_r + p["spout_length"]
    width = p["spout_width"]

    def floor(u: float) -> float:
        return rim_z + 1e-3 + p["spout_rise"] * (u - inner_top) / (tip - inner_top)

    def underside(u: float) -> float:
        return rim_z - 0.02 + (floor(tip) - 5e-3 - rim_z + 0.02) * (u - top_r) / (tip - top_r)

    def half_width(u: float) -> float:
        return 0.5 * width * (1.0 - 0.25 * (u - top_r) / (tip - top_r))

    corners = [
        (-u, side * half_width(u), z)
        for u in (0.5 * inner_top, tip)
        for side in (1.0, -1.0)
        for z in (underside(u), floor(u) + 5e-3)
    ]
    beak = trimesh.convex.convex_hull(np.array(corners))
    groove_r = 0.3 * width
    start, stop = 0.3 * inner_top, tip + 0.01
    groove = trimesh.creation.cylinder(
        groove_r,
        segment=[(-start, 0.0, floor(start) + groove_r), (-stop, 0.0, floor(stop) + groove_r)],
        sections=24,
    )
    return trimesh.boolean.difference([beak, groove], engine="manifold")


def _attach(
    body: trimesh.Trimesh, parts: list[trimesh.Trimesh], mid_wall: trimesh.Trimesh
) -> trimesh.Trimesh:
    """Union of ``body`` and ``parts``, each part first cut back to the middle of the wall."""
    trimmed = [trimesh.boolean.difference([part, mid_wall], engine="manifold") for part in parts]
    return trimesh.boolean.union([body, *trimmed], engine="manifold")


def _finish(
    family: str, mesh: trimesh.Trimesh, opening: Opening | None, params: dict[str, float]
) -> GeneratedObject:
    """Check the solid, move it into the object frame (and the opening with it), package it."""
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume):
        raise InputError(f"these {family} parameters do not give a valid solid")
    lower, upper = mesh.bounds
    offset = np.array([-0.5 * (lower[0] + upper[0]), -0.5 * (lower[1] + upper[1]), -lower[2]])
    mesh.apply_translation(offset)
    if not rests_upright(mesh):
        raise InputError(f"this {family} would tip over: its centre of mass is off its base")
    return GeneratedObject(
        mesh=mesh,
        family=family,
        opening=None if opening is None else opening.translated(offset),
        density_kg_m3=FAMILY_DENSITY[family],
        material=FAMILY_MATERIAL[family],
        params=params,
    )
