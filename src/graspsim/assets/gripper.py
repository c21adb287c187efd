"""The TIAGo parallel gripper: the MJCF models and the figures measured from them.

Frames
------
``gripper_link`` (the flange frame, site ``mount``): the fingers hang along -z; the right finger
sits on +x and opens along +x, the left finger on -x and opens along -x. A finger position
``q`` in 0..0.045 m puts the pad inner faces at x = +-q, so the pad gap is ``2 q``.

Grasp frame (site ``grasp``, at ``(0, 0, -0.165)`` in ``gripper_link``): origin midway between
the pad centres, +z the approach direction (palm out along the fingers, = -z of
``gripper_link``), +x the closing direction (left finger to right finger, = +x of
``gripper_link``), y = z x x. It is ``gripper_link`` turned half a turn about x.

Floating gripper (:func:`floating_gripper_mjcf`): body ``mount`` (a child of the world, world
orientation) carries slide joints ``tx ty tz`` along the world axes and hinges ``rx ry rz``
through its origin; its child ``hand`` holds the gripper so that the ``grasp`` site sits at the
``mount`` origin with the orientation of ``hand``. For a grasp pose ``(p, R)`` in world,
:func:`set_floating_gripper_pose` writes ``model.body_pos[mount] = p`` and
``model.body_quat[hand] = R``; with all six joints at 0 the grasp site is then at ``(p, R)``.
Joint displacements are offsets from that pose: the grasp site sits at ``p + (tx, ty, tz)``
and is turned by ``Rx(rx) Ry(ry) Rz(rz)`` (world axes, applied right to left: rz first, about
the world z axis) about that point.

Names: models built here attach the gripper under the prefix ``gripper/`` (dm_control's
namescope), so in a compiled floating or robot model the site is ``gripper/grasp``, the finger
joints and actuators ``gripper/left_finger`` and ``gripper/right_finger``, the pads
``gripper/left_pad`` and ``gripper/right_pad``. Finger ctrl ``0.045`` opens, ``0`` closes.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from dm_control import mjcf

from graspsim import paths
from graspsim.config import PhysicsConfig
from graspsim.errors import ModelError
from graspsim.frames import normalize_pose7, quat_xyzw_to_wxyz

PREFIX = "gripper/"
GRASP_SITE = "grasp"
FINGER_JOINTS = ("left_finger", "right_finger")
FINGER_ACTUATORS = ("left_finger", "right_finger")
PADS = ("left_pad", "right_pad")
OPEN_CTRL = 0.045
CLOSED_CTRL = 0.0
# The palm collision box's centre lies 0.125 m behind the grasp frame along -approach
# (gripper.xml: box at z = -0.04 in gripper_link, the grasp site at z = -0.165).
PALM_BEHIND_GRASP_M = 0.125

MOUNT_BODY = "mount"
HAND_BODY = "hand"
MOUNT_SLIDES = ("tx", "ty", "tz")
MOUNT_HINGES = ("rx", "ry", "rz")
MOUNT_JOINTS = MOUNT_SLIDES + MOUNT_HINGES

# Mount servo gains. Translation: a ~1.2 kg hand plus object, natural frequency ~65 rad/s, so a
# 1 g tug on 0.4 kg (3.9 N) moves it < 1 mm. Rotation: ~0.01 kg m^2 about the grasp point,
# natural frequency ~140 rad/s (still 0.3 rad per step at dt 0.002). Both about critically damped.
MOUNT_KP_LINEAR = 5000.0
MOUNT_KV_LINEAR = 150.0
MOUNT_KP_ANGULAR = 200.0
MOUNT_KV_ANGULAR = 3.0
MOUNT_RANGE_M = 2.0
MOUNT_RANGE_RAD = np.pi

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def gripper_xml_path() -> str:
    """Path of the shipped ``gripper.xml``."""
    return str(paths.assets_dir() / "tiago_gripper" / "gripper.xml")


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


def gripper_mjcf(physics: PhysicsConfig | None = None) -> mjcf.RootElement:
    """The gripper alone, ``gripper_link`` fixed at the origin of its worldbody.

    Attach it with ``site.attach(gripper_mjcf())``: ``gripper_link`` then coincides with the
    site. ``physics`` (default :class:`PhysicsConfig`) sets solver options and pad contact.
    """
    physics = physics or PhysicsConfig()
    root = mjcf.from_path(gripper_xml_path())
    apply_physics(root, physics)
    apply_contact(root, physics)
    return root


def _site_pose(site: mjcf.Element) -> tuple[np.ndarray, np.ndarray]:
    """A site's ``(pos, quat wxyz)`` in its body, with defaults filled in."""
    pos = np.zeros(3) if site.pos is None else np.asarray(site.pos, dtype=float)
    quat = np.array([1.0, 0.0, 0.0, 0.0]) if site.quat is None else np.asarray(site.quat, float)
    return pos, quat / np.linalg.norm(quat)


def _inverse_pose(pos: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(p, q)^-1 = (-R(q)^T p, q*)`` for a pose with a wxyz quaternion."""
    conj = quat * np.array([1.0, -1.0, -1.0, -1.0])
    inv_pos = np.zeros(3)
    mujoco.mju_rotVecQuat(inv_pos, -pos, conj)
    return inv_pos, conj


def floating_gripper_mjcf(physics: PhysicsConfig | None = None) -> mjcf.RootElement:
    """The free-floating gripper for grasp trials (see the module docstring for its frames).

    ``mount`` carries the six joints ``tx ty tz rx ry rz``, each with a position actuator of the
    same name (ctrl = offset from the grasp pose, metres or radians); the finger actuators
    are ``gripper/left_finger`` and ``gripper/right_finger``. Every moving body has
    ``gravcomp="1"``, so the hand does not sag and only a held object's weight loads the servos.
    """
    physics = physics or PhysicsConfig()
    root = mjcf.RootElement(model="floating_gripper")
    apply_physics(root, physics)
    mount = root.worldbody.add("body", name=MOUNT_BODY, gravcomp=1)
    # A token inertia: the six joints must carry mass of their own to be well posed.
    mount.add("inertial", pos=[0, 0, 0], mass=0.01, diaginertia=[1e-6, 1e-6, 1e-6])
    for name, axis in zip(MOUNT_SLIDES, _AXES, strict=True):
        mount.add("joint", name=name, type="slide", axis=axis, limited=False)
    for name, axis in zip(MOUNT_HINGES, _AXES, strict=True):
        mount.add("joint", name=name, type="hinge", axis=axis, limited=False)
    hand = mount.add("body", name=HAND_BODY)
    gripper = gripper_mjcf(physics)
    grasp_pos, grasp_quat = _site_pose(gripper.find("site", GRASP_SITE))
    attach_pos, attach_quat = _inverse_pose(grasp_pos, grasp_quat)
    hand.add("site", name="gripper_attach", pos=attach_pos, quat=attach_quat).attach(gripper)
    for name in MOUNT_SLIDES:
        root.actuator.add(
            "position",
            name=name,
            joint=name,
            kp=MOUNT_KP_LINEAR,
            kv=MOUNT_KV_LINEAR,
            ctrlrange=[-MOUNT_RANGE_M, MOUNT_RANGE_M],
        )
    for name in MOUNT_HINGES:
        root.actuator.add(
            "position",
            name=name,
            joint=name,
            kp=MOUNT_KP_ANGULAR,
            kv=MOUNT_KV_ANGULAR,
            ctrlrange=[-MOUNT_RANGE_RAD, MOUNT_RANGE_RAD],
        )
    return root


def compile_mjcf(root: mjcf.RootElement) -> mujoco.MjModel:
    """Compile an MJCF root (with its meshes) to an ``MjModel``; :class:`ModelError` on failure."""
    try:
        return mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    except ValueError as exc:
        raise ModelError(f"model {root.model!r} does not compile: {exc}") from exc


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    """Id of a named model element; :class:`ModelError` when it is missing."""
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ModelError(f"model has no {kind.name[6:].lower()} named {name!r}")
    return index


def set_floating_gripper_pose(
    model: mujoco.MjModel, pose7_world: np.ndarray, prefix: str = ""
) -> None:
    """Put the floating gripper's grasp frame at ``pose7_world`` (x y z qx qy qz qw, world).

    ``prefix`` is the namescope the floating gripper was attached under (``""`` when it is the
    model itself).

    Writes ``body_pos[mount]`` (the position) and ``body_quat[hand]`` (the orientation, wxyz);
    one compiled model thus serves many grasps. The pose is where the grasp site is with the
    six mount joints at 0; call it before ``mj_resetData`` / ``mj_forward`` of a trial.
    No ``mj_setConst`` is needed: the compile-time constants that change with this pose belong
    to the six mount dofs only (the pad bodies' inverse weights do not change), and no
    constraint acts on those dofs (they have no limits).
    """
    pose = normalize_pose7(pose7_world)
    model.body_pos[_id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + MOUNT_BODY)] = pose[:3]
    hand = _id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + HAND_BODY)
    model.body_quat[hand] = quat_xyzw_to_wxyz(pose[3:])


def actuator_ids(model: mujoco.MjModel, names: tuple[str, ...], prefix: str = "") -> list[int]:
    """Ids of the actuators ``prefix + name`` for each of ``names``."""
    return [_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + n) for n in names]


def pad_gap(model: mujoco.MjModel, data: mujoco.MjData, prefix: str = "") -> float:
    """Gap between the pads' inner faces, in metres, from the current geom poses.

    With ``c_l, c_r`` the pad centres, ``x_r`` the right pad's x axis (the closing axis) and
    ``h_l, h_r`` the box half-thicknesses along it: ``gap = (c_r - c_l) . x_r - h_l - h_r``.
    """
    left, right = (_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + p) for p in PADS)
    for pad in (left, right):
        if model.geom_type[pad] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ModelError("the pads must be boxes")
    axis = data.geom_xmat[right].reshape(3, 3)[:, 0]
    centre_gap = float(np.dot(data.geom_xpos[right] - data.geom_xpos[left], axis))
    return centre_gap - model.geom_size[left][0] - model.geom_size[right][0]


def _settle(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> None:
    """Step the physics for ``seconds``."""
    mujoco.mj_step(model, data, nstep=int(round(seconds / model.opt.timestep)))


def _measuring_mjcf(block_width_m: float, physics: PhysicsConfig) -> mjcf.RootElement:
    """The fixed gripper with a rigid block, fixed to the world, centred between the pads."""
    root = gripper_mjcf(physics)
    pos, _ = _site_pose(root.find("site", GRASP_SITE))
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
    physics: PhysicsConfig | None = None, block_width_m: float = 0.01
) -> dict[str, Any]:
    """Measure the gripper in simulation.

    Returns ``max_opening_m`` (pad inner-face gap after driving the fingers open and settling),
    ``finger_force_n`` (mean steady actuator force of the two fingers squeezing a fixed rigid
    ``block_width_m`` block; the default 10 mm is about a mug handle, so this checks that the
    servo saturates at its effort limit on thin parts too),
    ``pad_size_m`` (full box sizes ``[x, y, z]`` of the pads in the compiled model).
    """
    physics = physics or PhysicsConfig()
    model = compile_mjcf(_measuring_mjcf(block_width_m, physics))
    data = mujoco.MjData(model)
    fingers = actuator_ids(model, FINGER_ACTUATORS)
    data.ctrl[fingers] = OPEN_CTRL
    _settle(model, data, 1.5)
    max_opening = pad_gap(model, data)
    data.ctrl[fingers] = CLOSED_CTRL
    _settle(model, data, 1.0)
    force = float(np.mean(np.abs(data.actuator_force[fingers])))
    pads = [_id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in PADS]
    sizes = 2.0 * model.geom_size[pads]
    if not np.allclose(sizes[0], sizes[1]):
        raise ModelError(f"pads differ in size: {sizes.tolist()}")
    return {
        "max_opening_m": float(max_opening),
        "finger_force_n": force,
        "pad_size_m": sizes[0].tolist(),
    }
