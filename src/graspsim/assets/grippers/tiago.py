"""The TIAGo's PAL parallel gripper, graspsim's default hand.

Model: ``assets/tiago_gripper/gripper.xml`` (its header documents the frames). Its flange is
``gripper_link``; the right finger sits on +x and opens along +x, the left one on -x; a finger
position ``q`` in 0..0.045 m puts the pad inner faces at x = +-q, so the pad gap is ``2 q`` and
the hand opens 90 mm. Pads: boxes 10 x 50 x 110 mm. Fingers: position servos limited to 16 N.
The palm collider's centre lies 0.125 m behind the grasp frame (box at z = -0.04 in
``gripper_link``, the grasp site at z = -0.165). ``tests/test_grippers.py`` measures each figure
in simulation against this spec.
"""

from __future__ import annotations

from graspsim import paths
from graspsim.assets.grippers.spec import GripperSpec

_OPEN = 0.045  # finger joint travel, m

TIAGO = GripperSpec(
    name="tiago",
    mjcf_path=paths.assets_dir() / "tiago_gripper" / "gripper.xml",
    finger_joints=("left_finger", "right_finger"),
    finger_actuators=("left_finger", "right_finger"),
    pads=("left_pad", "right_pad"),
    grasp_site="grasp",
    mount_site="mount",
    open_ctrl=_OPEN,
    closed_ctrl=0.0,
    max_opening_m=2 * _OPEN,
    finger_force_n=16.0,
    pad_size_m=(0.010, 0.050, 0.110),
    palm_behind_grasp_m=0.125,
)
