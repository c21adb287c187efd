"""The free-floating hand of grasp trials: any :class:`GripperSpec` on a six-joint mount.

Body ``mount`` (a child of the world, world orientation) carries slide joints ``tx ty tz``
along the world axes and hinges ``rx ry rz`` through its origin; its child ``hand`` holds the
gripper so that the grasp site sits at the ``mount`` origin with the orientation of ``hand``.
For a grasp pose ``(p, R)`` in world, :func:`set_floating_gripper_pose` writes
``model.body_pos[mount] = p`` and ``model.body_quat[hand] = R``; with all six joints at 0 the
grasp site is then at ``(p, R)``. Joint displacements are offsets from that pose: the grasp
site sits at ``p + (tx, ty, tz)`` and is turned by ``Rx(rx) Ry(ry) Rz(rz)`` (world axes,
applied right to left: rz first, about the world z axis) about that point.

The hand is attached under :data:`~graspsim.assets.grippers.spec.PREFIX`, so the site is
``gripper/<grasp_site>`` and the fingers ``gripper/<finger>``.
"""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import mjcf

from graspsim.assets.grippers.spec import GripperSpec
from graspsim.assets.mjcf_compile import apply_physics, element_id
from graspsim.config import PhysicsConfig
from graspsim.frames import normalize_pose7, quat_xyzw_to_wxyz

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


def site_pose(site: mjcf.Element) -> tuple[np.ndarray, np.ndarray]:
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


def floating_gripper_mjcf(
    spec: GripperSpec, physics: PhysicsConfig | None = None
) -> mjcf.RootElement:
    """The free-floating ``spec`` hand for grasp trials (see the module docstring).

    ``mount`` carries the six joints ``tx ty tz rx ry rz``, each with a position actuator of the
    same name (ctrl = offset from the grasp pose, metres or radians). Every moving body has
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
    gripper = spec.mjcf(physics)
    grasp_pos, grasp_quat = site_pose(gripper.find("site", spec.grasp_site))
    attach_pos, attach_quat = _inverse_pose(grasp_pos, grasp_quat)
    hand.add("site", name="gripper_attach", pos=attach_pos, quat=attach_quat).attach(gripper)
    for names, kp, kv, limit in (
        (MOUNT_SLIDES, MOUNT_KP_LINEAR, MOUNT_KV_LINEAR, MOUNT_RANGE_M),
        (MOUNT_HINGES, MOUNT_KP_ANGULAR, MOUNT_KV_ANGULAR, MOUNT_RANGE_RAD),
    ):
        for name in names:
            root.actuator.add(
                "position", name=name, joint=name, kp=kp, kv=kv, ctrlrange=[-limit, limit]
            )
    return root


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
    model.body_pos[element_id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + MOUNT_BODY)] = pose[:3]
    hand = element_id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + HAND_BODY)
    model.body_quat[hand] = quat_xyzw_to_wxyz(pose[3:])
