"""One generator per family: ``make_<family>(params, rng)`` checks and jitters the parameters
(see :mod:`~graspsim.assets.families.spec`) and builds the solid from the profile geometry
(:mod:`~graspsim.assets.families.profiles`); :func:`generate` turns an :class:`ObjectSpec` into
its :class:`GeneratedObject`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from functools import partial

import numpy as np
import trimesh

from graspsim.assets.families.profiles import (
    UP,
    attach,
    finish,
    mid_wall_solid,
    revolve,
    shell_profile,
    side_handle,
    spout_solid,
    taper_path,
    torus,
)
from graspsim.assets.families.spec import GeneratedObject, ObjectSpec, build_checked
from graspsim.assets.opening import Opening
from graspsim.errors import InputError


def make_cup(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A handleless ceramic cup: a truncated cone, thin wall, flat floor, open top.

    Parameters (metres, defaults): ``bottom_radius`` 0.026 and ``top_radius`` 0.036 (outer
    radii at the floor and at the rim), ``height`` 0.085, ``wall`` 0.003, ``base`` 0.005 (floor
    thickness), ``jitter`` 0. Opening: the rim at ``z = height``, inner radius = where the inner
    wall meets the rim plane (about ``top_radius - wall``), outer radius = ``top_radius``.
    """
    return build_checked("cup", params, rng, partial(_build_tapered, "cup"))


def _build_tapered(family: str, p: dict[str, float]) -> GeneratedObject:
    """Cup and glass: a truncated-cone vessel, nothing attached."""
    outer = taper_path(p["bottom_radius"], p["top_radius"], p["height"])
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, p["height"]), UP, inner_top, p["top_radius"])
    return finish(family, revolve(profile), opening, p)


def make_mug(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A ceramic mug: a slightly tapered cylinder with a round loop handle on the +x side.

    Parameters (metres, defaults): ``bottom_radius`` 0.040, ``top_radius`` 0.041, ``height``
    0.095, ``wall`` 0.004, ``base`` 0.006, ``handle_radius`` 0.028 (centre-line radius of the
    ring), ``handle_tube`` 0.006 (radius of its cross-section), ``handle_z`` 0.050 (height of the
    ring centre, which sits on the outer wall so half the ring sticks out), ``jitter`` 0. The
    ring must lie between the floor and the rim. Opening as for :func:`make_cup`.
    """
    return build_checked("mug", params, rng, _build_mug)


def _build_mug(p: dict[str, float]) -> GeneratedObject:
    height = p["height"]
    outer = taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    ring = side_handle("mug", p)
    mesh = attach(revolve(profile), [ring], mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), UP, inner_top, p["top_radius"])
    return finish("mug", mesh, opening, p)


def make_glass(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A drinking glass: tall, slightly tapered, 2.5 mm wall, thick floor, open top.

    Parameters (metres, defaults): ``bottom_radius`` 0.030, ``top_radius`` 0.034, ``height``
    0.100, ``wall`` 0.0025, ``base`` 0.008, ``jitter`` 0. Opening as for :func:`make_cup`.
    """
    return build_checked("glass", params, rng, partial(_build_tapered, "glass"))


def make_bottle(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A hollow glass bottle: cylindrical body, S-curved shoulder, narrow neck, open mouth.

    Parameters (metres, defaults): ``body_radius`` 0.0375, ``body_height`` 0.190 (top of the
    cylindrical part), ``shoulder_height`` 0.060 (the shoulder narrows along a half cosine from
    ``body_radius`` to ``neck_radius``), ``neck_radius`` 0.0145 (outer), ``height`` 0.300
    (the mouth), ``wall`` 0.0025, ``base`` 0.004, ``jitter`` 0. Opening: the mouth at
    ``z = height``, inner radius ``neck_radius - wall``, outer radius ``neck_radius``.
    """
    return build_checked("bottle", params, rng, _build_bottle)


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
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, height), UP, inner_top, neck_r)
    return finish("bottle", revolve(profile), opening, p)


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
    return build_checked("jug", params, rng, _build_jug)


def _build_jug(p: dict[str, float]) -> GeneratedObject:
    height = p["height"]
    outer = taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    ring = side_handle("jug", p)
    spout = spout_solid(p, inner_top)
    mesh = attach(revolve(profile), [ring, spout], mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), UP, inner_top, p["top_radius"])
    return finish("jug", mesh, opening, p)


def make_can(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A drinks can: a closed hollow cylinder with a round mouth in the lid, near its rim.

    Parameters (metres, defaults): ``radius`` 0.033, ``height`` 0.122 (a 330 ml can),
    ``wall`` 0.0025 (side wall, floor and lid), ``mouth_radius`` 0.009, ``mouth_offset`` 0.020
    (from the can's axis along +x: a real can's mouth sits by the rim, its edge 1.5 mm from the
    inner wall, so that contents reach it when the can is tipped), ``jitter`` 0.
    Opening: centre = the mouth centre on the lid, inner radius = ``mouth_radius``, outer radius
    = ``radius - mouth_offset`` (the largest circle about the mouth that stays on the lid).
    """
    return build_checked("can", params, rng, _build_can)


def _build_can(p: dict[str, float]) -> GeneratedObject:
    radius, height, wall, mouth = p["radius"], p["height"], p["wall"], p["mouth_radius"]
    offset = p["mouth_offset"]
    if not offset + mouth <= radius - wall - 0.001 or height < 4 * wall:
        raise InputError("can mouth must fit inside the lid, and the can must be taller")
    shell = revolve(np.array([(0.0, 0.0), (radius, 0.0), (radius, height), (0.0, height)]))
    cavity = revolve(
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
    opening = Opening((offset, 0.0, height), UP, mouth, radius - offset)
    return finish("can", body, opening, p)


def make_plate(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A plate: a shallow dish of constant thickness on a flat foot; no opening.

    Parameters (metres, defaults): ``radius`` 0.135, ``foot_radius`` 0.080 (flat bottom, and
    flat floor of the well above it), ``height`` 0.013, ``thickness`` 0.005, ``jitter`` 0.
    Outside the foot the underside and the top rise in parallel to the rim edge at ``radius``;
    the well is ``height - thickness`` deep, kept below 10 mm so that a plate never reads as a
    cavity. Opening: None.
    """
    return build_checked("plate", params, rng, _build_plate)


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
    return finish("plate", revolve(profile), None, p)


def make_bowl(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A ceramic bowl: a quarter-ellipse wall from a flat foot up to a vertical rim.

    Parameters (metres, defaults): ``top_radius`` 0.075 (outer rim), ``foot_radius`` 0.035
    (flat base), ``height`` 0.065, ``wall`` 0.004, ``base`` 0.005, ``jitter`` 0. The outer
    profile is ``r = foot + (top - foot) sin t``, ``z = height (1 - cos t)``, t in [0, pi/2]
    (12 segments). Opening as for :func:`make_cup`.
    """
    return build_checked("bowl", params, rng, _build_bowl)


def _build_bowl(p: dict[str, float]) -> GeneratedObject:
    top, foot, height = p["top_radius"], p["foot_radius"], p["height"]
    if not foot < top:
        raise InputError("bowl needs foot_radius < top_radius")
    t = np.linspace(0.0, 0.5 * np.pi, 13)
    arc = np.column_stack([foot + (top - foot) * np.sin(t), height * (1.0 - np.cos(t))])
    outer = np.vstack([[(0.0, 0.0)], arc])
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    opening = Opening((0.0, 0.0, height), UP, inner_top, top)
    return finish("bowl", revolve(profile), opening, p)


def make_pan(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A frying pan: a shallow flared open dish with a long straight rod handle along +x.

    Parameters (metres, defaults): ``top_radius`` 0.120 and ``bottom_radius`` 0.105 (outer),
    ``height`` 0.045, ``wall`` 0.003, ``base`` 0.003, ``handle_length`` 0.200 (from the rim's
    outer edge to the rod's end), ``handle_radius`` 0.011, ``handle_drop`` 0.006 (rod top below
    the rim where it leaves the pan), ``handle_rise_deg`` 15 (the handle rises from the rim, as
    real ones do; its tip stands ~8 cm above the table), ``jitter`` 0. Opening (a pan holds
    contents): the rim, as for :func:`make_cup`.
    """
    return build_checked("pan", params, rng, _build_pan)


def _build_pan(p: dict[str, float]) -> GeneratedObject:
    height, rod_r = p["height"], p["handle_radius"]
    outer = taper_path(p["bottom_radius"], p["top_radius"], height)
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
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
    mesh = attach(revolve(profile), [handle], mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), UP, inner_top, p["top_radius"])
    return finish("pan", mesh, opening, p)


def make_pot(params: Mapping[str, float], rng: np.random.Generator) -> GeneratedObject:
    """A cooking pot: a deep open cylinder with two small loop handles on +x and -x.

    Parameters (metres, defaults): ``radius`` 0.090 (outer), ``height`` 0.120, ``wall``
    0.0025, ``base`` 0.003, ``handle_radius`` 0.020 (centre-line radius of each horizontal
    ring, centred on the outer wall), ``handle_tube`` 0.005, ``handle_drop`` 0.015 (ring centre
    below the rim), ``jitter`` 0. Opening as for :func:`make_cup`.
    """
    return build_checked("pot", params, rng, _build_pot)


def _build_pot(p: dict[str, float]) -> GeneratedObject:
    radius, height = p["radius"], p["height"]
    if p["handle_drop"] < p["handle_tube"] or p["handle_drop"] + p["handle_tube"] > height:
        raise InputError("pot handles must sit below the rim")
    outer = taper_path(radius, radius, height)
    profile, inner_top = shell_profile(outer, p["wall"], p["base"])
    z_ring = height - p["handle_drop"]
    rings = [
        torus(p["handle_radius"], p["handle_tube"], (side * radius, 0.0, z_ring), vertical=False)
        for side in (1.0, -1.0)
    ]
    mesh = attach(revolve(profile), rings, mid_wall_solid(outer, p["wall"], p["base"]))
    opening = Opening((0.0, 0.0, height), UP, inner_top, radius)
    return finish("pot", mesh, opening, p)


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
