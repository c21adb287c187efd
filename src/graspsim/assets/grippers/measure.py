"""A gripper's figures, measured in simulation: what ``graspsim gripper`` prints.

Measuring is how a spec is checked: the stroke, the squeeze and the pads of the compiled model
must be the spec's figures (``tests/test_grippers.py``).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from dm_control import mjcf

from graspsim.assets.grippers.floating import site_pose
from graspsim.assets.grippers.spec import GripperSpec
from graspsim.assets.mjcf_compile import actuator_ids, compile_mjcf, element_id
from graspsim.config import PhysicsConfig
from graspsim.errors import ModelError


def pad_gap(
    model: mujoco.MjModel, data: mujoco.MjData, spec: GripperSpec, prefix: str = ""
) -> float:
    """Gap between the pads' inner faces, in metres, from the current geom poses.

    With ``c_l, c_r`` the pad centres, ``x_r`` the right pad's x axis (the closing axis) and
    ``h_l, h_r`` the box half-thicknesses along it: ``gap = (c_r - c_l) . x_r - h_l - h_r``.
    """
    left, right = (element_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + p) for p in spec.pads)
    for pad in (left, right):
        if model.geom_type[pad] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ModelError("the pads must be boxes")
    axis = data.geom_xmat[right].reshape(3, 3)[:, 0]
    centre_gap = float(np.dot(data.geom_xpos[right] - data.geom_xpos[left], axis))
    return centre_gap - model.geom_size[left][0] - model.geom_size[right][0]


def _settle(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> None:
    mujoco.mj_step(model, data, nstep=int(round(seconds / model.opt.timestep)))


def _measuring_mjcf(
    spec: GripperSpec, block_width_m: float, physics: PhysicsConfig
) -> mjcf.RootElement:
    """The fixed hand with a rigid block, fixed to the world, centred between the pads."""
    root = spec.mjcf(physics)
    pos, _ = site_pose(root.find("site", spec.grasp_site))
    root.worldbody.add(
        "geom",
        name="block",
        type="box",
        pos=pos,
        size=[block_width_m / 2, 0.02, 0.03],
        condim=physics.condim,
        friction=list(physics.friction),
        solref=list(physics.solref),
        solimp=list(physics.solimp),
    )
    return root


def measure_gripper(
    spec: GripperSpec, physics: PhysicsConfig | None = None, block_width_m: float = 0.01
) -> dict[str, Any]:
    """Measure the hand in simulation.

    Returns ``name``, ``max_opening_m`` (pad inner-face gap after driving the fingers open and
    settling), ``finger_force_n`` (mean steady actuator force of the two fingers squeezing a
    fixed rigid ``block_width_m`` block; the default 10 mm is about a mug handle, so this checks
    that the servo saturates at its effort limit on thin parts too) and ``pad_size_m`` (full box
    sizes ``[x, y, z]`` of the pads in the compiled model).
    """
    physics = physics or PhysicsConfig()
    model = compile_mjcf(_measuring_mjcf(spec, block_width_m, physics))
    data = mujoco.MjData(model)
    fingers = actuator_ids(model, spec.finger_actuators)
    data.ctrl[fingers] = spec.open_ctrl
    _settle(model, data, 1.5)
    max_opening = pad_gap(model, data, spec)
    data.ctrl[fingers] = spec.closed_ctrl
    _settle(model, data, 1.0)
    force = float(np.mean(np.abs(data.actuator_force[fingers])))
    pads = [element_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    sizes = 2.0 * model.geom_size[pads]
    if not np.allclose(sizes[0], sizes[1]):
        raise ModelError(f"pads differ in size: {sizes.tolist()}")
    return {
        "name": spec.name,
        "max_opening_m": float(max_opening),
        "finger_force_n": force,
        "pad_size_m": sizes[0].tolist(),
    }
