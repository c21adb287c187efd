"""The kitchen scene, composed with ``dm_control.mjcf``.

The arena is what is always there: floor, table, a bin, a target glass for pouring, lights and
fixed cameras. Props (a library object on a free joint) and the hand (the floating gripper or
the TIAGo arm) are separate MJCF models attached into it, so each stays what it *is* and the
scene says only where things are.

World frame: +z up, origin on the floor under the table centre. The object's resting spot is the
table centre, so an object-frame pose maps to world by a translation of ``OBJECT_SPOT``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from graspsim.assets import objects
from graspsim.config import DEFAULT, Config, PhysicsConfig
from graspsim.errors import ModelError, UnknownObjectError

TABLE_TOP_Z = 0.75
TABLE_HALF_SIZE = (0.6, 0.45, 0.02)
OBJECT_SPOT = np.array([0.0, 0.0, TABLE_TOP_Z])
BIN_CENTER = np.array([0.0, -0.33, TABLE_TOP_Z])
BIN_HALF_SIZE = (0.1, 0.08, 0.06)  # inner half-extents x, y and wall height / 2
TARGET_GLASS_CENTER = np.array([0.0, 0.3, TABLE_TOP_Z])
TARGET_GLASS_OBJECT = "glass_tumbler"

COLLISION_GROUP = 3  # hulls and primitive colliders: hidden in normal renders
VISUAL_GROUP = 2


def _contact_defaults(root: mjcf.RootElement, physics: PhysicsConfig) -> None:
    root.default.geom.set_attributes(
        condim=physics.condim,
        friction=list(physics.friction),
        solref=list(physics.solref),
        solimp=list(physics.solimp),
    )


def object_model(
    record: objects.ObjectRecord,
    config: Config = DEFAULT,
    *,
    inertial: tuple[float, np.ndarray, np.ndarray] | None = None,
    max_hull_vertices: int | None = None,
) -> mjcf.RootElement:
    """The object as an MJCF model: visual mesh, CoACD hull colliders, inertia from the true mesh.

    The body frame is the object frame. Mass and inertia are given explicitly (MuJoCo would
    otherwise take them from the hulls, which overfill thin walls); ``inertial`` = ``(mass, com,
    inertia about com)`` replaces the record's (a rigid load of contents). ``max_hull_vertices``
    lets MuJoCo keep at most that many vertices of each hull (its ``maxhullvert``).
    """
    root = mjcf.RootElement(model=record.name)
    _contact_defaults(root, config.physics)
    body = root.worldbody.add("body", name="object")
    mass, com, inertia = inertial or (record.mass_kg, record.com_m, record.inertia_kg_m2)
    inertia = np.asarray(inertia)
    body.add(
        "inertial",
        pos=list(np.asarray(com, dtype=float)),
        mass=float(mass),
        fullinertia=[
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        ],
    )
    root.asset.add("mesh", name="visual", file=str(record.mesh_path))
    body.add(
        "geom", name="visual", type="mesh", mesh="visual", contype=0, conaffinity=0,
        group=VISUAL_GROUP, rgba=_family_color(record.family), mass=0,
    )  # fmt: skip
    for i, hull in enumerate(record.hulls):
        mesh = root.asset.add("mesh", name=f"hull_{i:03d}", vertex=hull.reshape(-1).tolist())
        if max_hull_vertices is not None:
            mesh.maxhullvert = max_hull_vertices
        body.add(
            "geom", name=f"hull_{i:03d}", type="mesh", mesh=f"hull_{i:03d}",
            group=COLLISION_GROUP, rgba=[0.8, 0.3, 0.3, 0.5], mass=0,
        )  # fmt: skip
    return root


_FAMILY_COLORS = {
    "can": [0.75, 0.05, 0.08, 1], "mug": [0.92, 0.9, 0.85, 1], "cup": [0.95, 0.95, 0.92, 1],
    "glass": [0.7, 0.85, 0.95, 0.6], "bottle": [0.2, 0.55, 0.3, 0.8],
    "jug": [0.85, 0.85, 0.95, 0.8],
    "plate": [0.97, 0.97, 0.97, 1], "bowl": [0.9, 0.75, 0.55, 1], "pan": [0.2, 0.2, 0.22, 1],
    "pot": [0.6, 0.6, 0.65, 1],
}  # fmt: skip


def _family_color(family: str) -> list[float]:
    return _FAMILY_COLORS.get(family, [0.6, 0.6, 0.7, 1])


def kitchen_arena(config: Config = DEFAULT, *, with_props: bool = True) -> mjcf.RootElement:
    """Floor, table, bin, target glass, lights and cameras, with the physics of ``config``."""
    physics = config.physics
    root = mjcf.RootElement(model="kitchen")
    root.option.set_attributes(
        timestep=physics.timestep, integrator=physics.integrator, cone=physics.cone,
        impratio=physics.impratio,
    )  # fmt: skip
    root.visual.headlight.set_attributes(ambient=[0.35, 0.35, 0.35], diffuse=[0.5, 0.5, 0.5])
    root.visual.__getattr__("global").set_attributes(offwidth=1280, offheight=960)
    # Render-only: on a CPU renderer (llvmpipe) shadow maps were 80 % of a frame; one 2048 map
    # (the fill's, which casts the shadows the eye reads) looks the same at a third of the time.
    root.visual.quality.set_attributes(shadowsize=2048)
    _contact_defaults(root, physics)
    root.asset.add(
        "texture", name="grid", type="2d", builtin="checker", rgb1=[0.82, 0.82, 0.8],
        rgb2=[0.72, 0.72, 0.7], width=256, height=256,
    )  # fmt: skip
    root.asset.add(
        "texture", name="sky", type="skybox", builtin="gradient", rgb1=[0.93, 0.94, 0.97],
        rgb2=[0.62, 0.68, 0.78], width=64, height=64,
    )  # fmt: skip
    root.asset.add("material", name="grid", texture="grid", texrepeat=[8, 8])
    world = root.worldbody
    world.add(
        "light", name="key", pos=[0.6, -0.6, 2.2], dir=[-0.3, 0.3, -1], diffuse=[0.7] * 3,
        castshadow=False,
    )  # fmt: skip
    world.add("light", name="fill", pos=[-0.8, 0.5, 2.0], dir=[0.4, -0.2, -1], diffuse=[0.3] * 3)
    world.add("geom", name="floor", type="plane", size=[3, 3, 0.1], material="grid")
    # The table's own friction decides its contacts (priority): ceramic or glass on varnished
    # wood slides at mu ~0.4, where the rubber pads need 0.8 on everything they hold.
    world.add(
        "geom", name="table", type="box", size=list(TABLE_HALF_SIZE),
        pos=[0, 0, TABLE_TOP_Z - TABLE_HALF_SIZE[2]], rgba=[0.55, 0.4, 0.28, 1],
        friction=list(physics.table_friction), priority=1,
    )  # fmt: skip
    for i, (dx, dy) in enumerate([(0.3, 0.3), (0.3, -0.3), (-0.3, 0.3), (-0.3, -0.3)]):
        height = TABLE_TOP_Z - 2 * TABLE_HALF_SIZE[2]
        world.add(
            "geom", name=f"table_leg_{i}", type="box", size=[0.025, 0.025, height / 2],
            pos=[2 * dx * 0.9, 1.4 * dy, height / 2], rgba=[0.45, 0.32, 0.22, 1],
        )  # fmt: skip
    if with_props:
        _add_bin(world)
        _add_target_glass(root, config)
    world.add(
        "camera", name="overview", pos=[1.25, -1.1, 1.45], xyaxes=[0.66, 0.75, 0, -0.33, 0.3, 0.9]
    )
    world.add(
        "camera", name="closeup", mode="targetbody", target="object_spot", pos=[0.55, -0.5, 1.05]
    )
    world.add("body", name="object_spot", pos=list(OBJECT_SPOT + [0, 0, 0.06]))
    return root


def _add_bin(world: mjcf.Element) -> None:
    """An open box: a floor and four walls, fixed to the table."""
    hx, hy, hz = BIN_HALF_SIZE
    wall = 0.005
    bin_body = world.add("body", name="bin", pos=list(BIN_CENTER))
    color = [0.2, 0.35, 0.6, 1]
    bin_body.add(
        "geom", name="bin_floor", type="box", size=[hx, hy, wall], pos=[0, 0, wall], rgba=color
    )
    for name, size, pos in [
        ("bin_wall_px", [wall, hy + wall, hz], [hx + wall, 0, hz]),
        ("bin_wall_nx", [wall, hy + wall, hz], [-hx - wall, 0, hz]),
        ("bin_wall_py", [hx, wall, hz], [0, hy + wall, hz]),
        ("bin_wall_ny", [hx, wall, hz], [0, -hy - wall, hz]),
    ]:
        bin_body.add("geom", name=name, type="box", size=size, pos=pos, rgba=color)
    bin_body.add("site", name="bin_center", pos=[0, 0, hz], size=[0.01], rgba=[0, 0, 0, 0])


def _add_target_glass(root: mjcf.RootElement, config: Config) -> None:
    """The glass that pours land in: the library's tumbler, fixed to the table (no joint)."""
    try:
        record = objects.get_object(TARGET_GLASS_OBJECT)
    except UnknownObjectError:
        return  # a library without the tumbler still gives a usable arena
    glass = object_model(record, config)
    glass.model = "target_glass"
    frame = root.worldbody.attach(glass)
    frame.pos = list(TARGET_GLASS_CENTER)
    root.worldbody.add(
        "site", name="target_glass_center", pos=list(TARGET_GLASS_CENTER), size=[0.005]
    )


@dataclass
class Scene:
    """A compiled scene: the model, and names of what was attached."""

    model: mujoco.MjModel
    object_name: str | None
    object_body: str | None


def add_object(
    arena: mjcf.RootElement, record: objects.ObjectRecord, config: Config = DEFAULT, **model_options
) -> str:
    """Attach ``record`` on a free joint where ``config.staging`` stands it (the table's centre
    or its edge, :mod:`graspsim.scene.staging`); return its body name. The close-up camera's
    target moves with it.

    ``model_options`` go to :func:`object_model`.
    """
    from graspsim.scene.staging import spawn_position_world  # staging reads this module's table

    position = spawn_position_world(record, config.staging)
    prop = object_model(record, config, **model_options)
    frame = arena.worldbody.attach(prop)
    frame.pos = list(position)
    frame.add("freejoint", name="object_joint")
    spot = arena.worldbody.find("body", "object_spot")
    if spot is not None:
        spot.pos = list(position + [0, 0, 0.06])
    return f"{record.name}/object"


def compile_model(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile an MJCF tree into a plain ``mujoco.MjModel`` (assets passed in memory)."""
    try:
        return mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    except ValueError as exc:
        raise ModelError(f"scene failed to compile: {exc}") from None


def object_scene(record: objects.ObjectRecord, config: Config = DEFAULT) -> Scene:
    """The kitchen with ``record`` on the table and no hand (used for drop and settle checks)."""
    arena = kitchen_arena(config)
    body = add_object(arena, record, config)
    return Scene(compile_model(arena), record.name, body)
