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


def pad_centres_in_grasp_frame(
    model: mujoco.MjModel, data: mujoco.MjData, spec: GripperSpec, prefix: str = ""
) -> np.ndarray:
    """The (left, right) pad centres in the grasp frame (2 x 3, metres): a slide hand's stay at
    ``z = 0``; a linkage's move along an arc as it closes."""
    site = element_id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + spec.grasp_site)
    pads = [element_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + p) for p in spec.pads]
    rotation = data.site_xmat[site].reshape(3, 3)
    return (data.geom_xpos[pads] - data.site_xpos[site]) @ rotation


def _reach(model: mujoco.MjModel, data: mujoco.MjData, geom: int, axis: np.ndarray) -> float:
    """How far ``geom``'s bounding box reaches along the world ``axis``."""
    rotation = data.geom_xmat[geom].reshape(3, 3)
    centre = data.geom_xpos[geom] + rotation @ model.geom_aabb[geom][:3]
    return float(centre @ axis + np.abs(rotation.T @ axis) @ model.geom_aabb[geom][3:])


def _in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0 and body != root:
        body = int(model.body_parentid[body])
    return body == root


def finger_length(
    model: mujoco.MjModel, data: mujoco.MjData, spec: GripperSpec, prefix: str = ""
) -> float:
    """How far the pad tips reach beyond the palm, along the approach, in the current pose.

    The palm is every collider of the hand fixed to its flange (the body of ``mount_site``,
    or a body welded to it); the length
    runs from the palm's front (its furthest reach along the approach) to the pads' tips."""
    site = element_id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + spec.grasp_site)
    mount = element_id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + spec.mount_site)
    approach = data.site_xmat[site].reshape(3, 3)[:, 2]
    flange = model.site_bodyid[mount]
    palm = [
        g
        for g in range(model.ngeom)
        if _in_subtree(model, int(model.geom_bodyid[g]), int(flange))
        and model.body_weldid[model.geom_bodyid[g]] == model.body_weldid[flange]
        and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]
    if not palm:
        raise ModelError("no collider is fixed to the flange: the hand has no palm")
    pads = [element_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + p) for p in spec.pads]
    tips = max(_reach(model, data, g, approach) for g in pads)
    return tips - max(_reach(model, data, g, approach) for g in palm)


def pad_forces(
    model: mujoco.MjModel, data: mujoco.MjData, spec: GripperSpec, other: int
) -> np.ndarray:
    """The (left, right) pads' squeeze on geom ``other``: the contact forces between each pad
    and it, summed and taken along the closing axis (the right pad's x), newtons."""
    pads = [element_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    axis = data.geom_xmat[pads[1]].reshape(3, 3)[:, 0]
    forces = np.zeros(2)
    wrench = np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        pair = {int(contact.geom1), int(contact.geom2)}
        for side, pad in enumerate(pads):
            if pair == {pad, other}:
                mujoco.mj_contactForce(model, data, i, wrench)
                world = contact.frame.reshape(3, 3).T @ wrench[:3]
                forces[side] += abs(float(world @ axis))
    return forces


def _settle(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> None:
    mujoco.mj_step(model, data, nstep=int(round(seconds / model.opt.timestep)))


def _measuring_mjcf(
    spec: GripperSpec, block_width_m: float, physics: PhysicsConfig
) -> mjcf.RootElement:
    """The fixed hand with a rigid block, fixed to the world, centred between the pads.

    The block is 40 mm deep and at most 60 mm long along the approach, and no longer than half
    the pads: a linkage's pads move along the approach as they close, and a longer block would
    meet the links above them (the 2F-85's inner knuckles) and take part of the squeeze."""
    root = spec.mjcf(physics)
    pos, _ = site_pose(root.find("site", spec.grasp_site))
    root.worldbody.add(
        "geom",
        name="block",
        type="box",
        pos=pos,
        size=[block_width_m / 2, 0.02, min(0.03, spec.pad_size_m[2] / 4)],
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
    settling), ``finger_force_n`` (the mean of the two pads' squeeze, from the contact forces
    averaged over 0.5 s after 0.5 s of closing, on a fixed rigid ``block_width_m`` block; the
    default 10 mm is about a mug handle, so this checks that the servo saturates at its effort
    limit on thin parts too),
    ``pad_size_m`` (full box sizes ``[x, y, z]`` of the pads in the compiled model),
    ``finger_length_m`` (:func:`finger_length`, hand open) and ``pad_travel_m`` (how far the
    pad centres move along the approach between open and closed on the block: 0 for slides,
    the arc's rise for a linkage).
    """
    physics = physics or PhysicsConfig()
    model = compile_mjcf(_measuring_mjcf(spec, block_width_m, physics))
    data = mujoco.MjData(model)
    fingers = actuator_ids(model, spec.finger_actuators)
    for name in spec.finger_joints:
        joint = element_id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        data.qpos[model.jnt_qposadr[joint]] = spec.open_ctrl
    data.ctrl[fingers] = spec.open_ctrl
    _settle(model, data, 1.5)
    max_opening = pad_gap(model, data, spec)
    length = finger_length(model, data, spec)
    open_z = pad_centres_in_grasp_frame(model, data, spec)[:, 2].mean()
    data.ctrl[fingers] = spec.closed_ctrl
    _settle(model, data, 0.5)
    # The squeeze averaged over 0.5 s: a stiff contact may chatter about its steady force.
    block = element_id(model, mujoco.mjtObj.mjOBJ_GEOM, "block")
    steps = int(round(0.5 / model.opt.timestep))
    squeeze = np.zeros(2)
    for _ in range(steps):
        mujoco.mj_step(model, data)
        squeeze += pad_forces(model, data, spec, block) / steps
    force = float(np.mean(squeeze))
    closed_z = pad_centres_in_grasp_frame(model, data, spec)[:, 2].mean()
    pads = [element_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    sizes = 2.0 * model.geom_size[pads]
    if not np.allclose(sizes[0], sizes[1]):
        raise ModelError(f"pads differ in size: {sizes.tolist()}")
    return {
        "name": spec.name,
        "max_opening_m": float(max_opening),
        "finger_force_n": force,
        "pad_size_m": sizes[0].tolist(),
        "finger_length_m": float(length),
        "pad_travel_m": float(closed_z - open_z),
    }
