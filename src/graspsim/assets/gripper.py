"""Transitional: the TIAGo gripper's old module constants (removed once every caller takes a
:class:`~graspsim.assets.grippers.GripperSpec`)."""

from graspsim.assets.grippers.floating import (  # noqa: F401
    HAND_BODY,
    MOUNT_BODY,
    MOUNT_HINGES,
    MOUNT_JOINTS,
    MOUNT_SLIDES,
    floating_gripper_mjcf,
    set_floating_gripper_pose,
)
from graspsim.assets.grippers.spec import PREFIX  # noqa: F401
from graspsim.assets.grippers.tiago import TIAGO
from graspsim.assets.mjcf_compile import (  # noqa: F401
    actuator_ids,
    apply_contact,
    apply_physics,
    compile_mjcf,
)

OPEN_CTRL = TIAGO.open_ctrl
CLOSED_CTRL = TIAGO.closed_ctrl
PALM_BEHIND_GRASP_M = TIAGO.palm_behind_grasp_m
GRASP_SITE = TIAGO.grasp_site
FINGER_JOINTS = TIAGO.finger_joints
FINGER_ACTUATORS = TIAGO.finger_actuators
PADS = TIAGO.pads
