"""The Franka Emika Panda hand (Franka Hand): two coupled slides, 2 x 40 mm, 70 N.

Model: ``assets/panda_hand/gripper.xml`` (its header documents the frames). Its flange is
``panda_hand``; the right finger sits on +x and opens along +x, the left one on -x; a finger
position ``q`` in 0..0.04 m puts the pad inner faces at x = +-q, so the pad gap is ``2 q`` and
the hand opens 80 mm (Franka datasheet: stroke 80 mm, 2 x 40 mm).

Sources and the figures carried over:

- google-deepmind/mujoco_menagerie ``franka_emika_panda/hand.xml``: the fingers' slide joints
  0.0584 m below the flange, range 0..0.04 m; the fingers coupled by a joint
  equality (solref 0.005 1, solimp 0.95 0.99 0.001) and driven by one actuator on a tendon
  ``split`` (coef 0.5 each), so that its force divides equally between them; the fingertip pad
  17 x 17 mm, 0.0445 m down the finger (its centre 0.1029 m from the flange; Franka's TCP is
  at 0.1034 m); masses 0.73 kg (hand) and 0.015 kg (a finger).
- Franka datasheet (Franka Hand): grasping force 70 N continuous, 140 N peak. graspsim
  models the continuous figure: the tendon's force limit is 140 N, 70 N a finger. menagerie's
  own servo (kp 100 on the 0..0.04 m tendon, forcerange 100) squeezes at most 4 N, its kp
  times the stroke, and never reaches its limit; graspsim's is stiff (kp 20000) and its closed
  target lies 1 cm past the stop, so that it squeezes at the limit on any width.

Pads: boxes 8 x 17 x 17 mm (menagerie's main fingertip box, its face moved onto the finger's
inner face at x = +-q, where menagerie's ridges are). The palm collider (the front of the
housing, box at z = -0.053 in ``panda_hand``) lies 0.0499 m behind the grasp frame (the grasp
site at z = -0.1029). Closing speed: 0.2 m/s a finger at most (damping 350 N s/m), faster than
the real hand's, so that it closes within a trial's 0.5 s close phase. Armature 1 kg a finger
(robosuite's figure, not menagerie's 0.1): with 0.1 the implicit damping made the squeeze
chatter by 1.4 mm and +-26 N on a rigid part. ``tests/test_grippers.py`` measures each figure
in simulation against this spec.
"""

from __future__ import annotations

from graspsim import paths
from graspsim.assets.grippers.spec import GripperSpec

_OPEN = 0.04  # finger joint travel, m

PANDA = GripperSpec(
    name="panda",
    mjcf_path=paths.assets_dir() / "panda_hand" / "gripper.xml",
    finger_joints=("left_finger", "right_finger"),
    finger_actuators=("fingers",),
    pads=("left_pad", "right_pad"),
    grasp_site="grasp",
    mount_site="mount",
    open_ctrl=_OPEN,
    closed_ctrl=-0.01,
    max_opening_m=2 * _OPEN,
    finger_force_n=70.0,
    pad_size_m=(0.008, 0.017, 0.017),
    palm_behind_grasp_m=0.0499,
)
