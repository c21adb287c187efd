"""MJCF to MuJoCo: the solver options and contact defaults of a :class:`PhysicsConfig`, the
compile step, and name lookups that fail loudly. Every model graspsim builds goes through here.
"""

from __future__ import annotations

import mujoco
from dm_control import mjcf

from graspsim.config import PhysicsConfig
from graspsim.errors import ModelError


def apply_physics(root: mjcf.RootElement, physics: PhysicsConfig) -> None:
    """Write the solver options of ``physics`` into ``root``'s ``<option>``."""
    root.option.timestep = physics.timestep
    root.option.integrator = physics.integrator
    root.option.cone = physics.cone
    root.option.impratio = physics.impratio


def apply_contact(root: mjcf.RootElement, physics: PhysicsConfig) -> None:
    """Write the contact parameters of ``physics`` into ``root``'s ``collision`` default class."""
    geom = root.default.find("default", "collision").geom
    geom.condim = physics.condim
    geom.friction = list(physics.friction)
    geom.solref = list(physics.solref)
    geom.solimp = list(physics.solimp)


def compile_mjcf(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile an MJCF root (with its meshes) to an ``MjModel``; :class:`ModelError` on failure."""
    try:
        return mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    except ValueError as exc:
        raise ModelError(f"model {root.model!r} does not compile: {exc}") from exc


def element_id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    """Id of a named model element; :class:`ModelError` when it is missing."""
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ModelError(f"model has no {kind.name[6:].lower()} named {name!r}")
    return index


def actuator_ids(model: mujoco.MjModel, names: tuple[str, ...], prefix: str = "") -> list[int]:
    """Ids of the actuators ``prefix + name`` for each of ``names``."""
    return [element_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + n) for n in names]
