"""The Robotiq 2F-85 adaptive gripper: two four-bar fingers on one servo, 85 mm, 43.6 N.

Model: ``assets/robotiq_2f85/gripper.xml`` (its header documents the frames and the linkage).
Its flange is ``robotiq_flange``; the right finger sits on +x, the left one on -x. Each finger
is a four-bar linkage (driver with the outer finger fixed to it, spring link, follower carrying
the pad, the follower pinned to the outer finger by a ``<connect>`` equality), the drivers held
equal by a joint equality, one position servo on the tendon of their mean angle. The finger
joints are the drivers: angle ``q`` in 0 (open) .. 0.8 rad (the pads meeting); the pad gap is
no longer ``2 q`` but the linkage's: 85.4 mm open, 66.7 mm at 0.2 rad, 45.6 mm at 0.4,
23.2 mm at 0.6, 5.9 mm at 0.75, 0 at the 0.8 rad stop (measured). Each finger is a
parallelogram (|AC| = |BD| = 57.5 mm, |AB| = |CD| = 19.0 mm), so the pads stay parallel to
the closing axis while their centres move along an arc of radius 57.5 mm: 14 mm further out
along the approach from open to closed. The grasp site sits at the middle of that arc: the
pads lie up to 7.0 mm behind it (open) or beyond it (nearly closed).

Sources and the figures carried over:

- google-deepmind/mujoco_menagerie ``robotiq_2f85/2f85.xml`` (derived from Robotiq's URDF):
  the pivots (driver at (0, +-0.0306, 0.0549) and spring link at (0, +-0.0132, 0.0609) in the
  base, outer finger tip 0.0575 m from the driver's pivot), the joint ranges (driver 0..0.8
  rad, spring link -0.297..0.8, follower +-0.873), armature 0.005 and damping 0.1 on the
  drivers, the equalities' solref 0.005 1 and solimp 0.95 0.99 0.001, the pad boxes
  (22 x 8 x 37.5 mm, here one box a pad), the masses (base 0.777 kg; 0.95 kg the whole hand,
  Robotiq's datasheet says 0.925 kg), and the servo: kp 100 N m/rad, kv 10 N m s/rad on
  tendon ``split`` (coef 0.5 a driver), force limit 5 N m, so 2.5 N m a driver. menagerie
  maps ctrl 0..255 onto 0..0.8 rad; graspsim's ctrl is the angle, and its closed target
  0.9 rad lies past the stop so that the servo squeezes at its limit on any width.
  Not menagerie's: armature 0.001 on the spring links and followers (menagerie gives them
  none), without which the links' tiny inertia leaves the soft ``<connect>`` loops too weak to
  carry a held object's load and the pads wander; and the follower's pivot on the spring
  link, (0, -0.0174, 0.0060) from the pin instead of menagerie's (0, -0.018, 0.0065), which
  closes the parallelogram of Robotiq's URDF (its mimic joints turn the inner knuckle by the
  driver's angle and the inner finger by minus it): menagerie's pivot tilts the pads by up to
  1.9 degrees (3.7 between them, nearly closed), so that a thin part such as a mug's rim is
  pinched on the pads' edges.
- Robotiq's datasheet: stroke 85 mm, grip force 20 to 235 N (set per grasp). graspsim models
  menagerie's limit, which the linkage turns into a pad force of 2.5 N m over the outer
  finger's lever, 0.0575 m times the cosine of its angle from the approach: 43.6 N a pad
  nearly closed (the 10 mm part of ``measure_gripper``: ``finger_force_n``), 45 N at 40 mm,
  53 N at 70 mm (measured; nearly open, the pads' slide along the approach as they close
  leaves friction on a fixed block that adds a few newtons), within the datasheet's range.

Not modelled: the finger's adaptive (encompassing) mode, in which the outer finger leaves its
spring-loaded stop when the inner finger meets the object first and the finger wraps it;
graspsim's coupler is fixed to the driver, the parallel pinch the hand performs on a part
between its pads. Pads: boxes 8 x 22 x 37.5 mm. The palm collider (the front of the housing,
box at z = -0.0808 in ``robotiq_flange``) lies 0.06767 m behind the grasp frame (the grasp site
at z = -0.14847). Closing from open to a 10 mm part takes 0.17 s (the real hand takes about
0.5 s at its 150 mm/s). ``tests/test_grippers.py`` measures each figure in simulation against
this spec.
"""

from __future__ import annotations

from graspsim import paths
from graspsim.assets.grippers.spec import GripperSpec

ROBOTIQ_2F85 = GripperSpec(
    name="robotiq_2f85",
    mjcf_path=paths.assets_dir() / "robotiq_2f85" / "gripper.xml",
    finger_joints=("left_driver", "right_driver"),
    finger_actuators=("fingers",),
    pads=("left_pad", "right_pad"),
    grasp_site="grasp",
    mount_site="mount",
    open_ctrl=0.0,
    closed_ctrl=0.9,
    max_opening_m=0.0854,
    finger_force_n=43.6,
    pad_size_m=(0.008, 0.022, 0.0375),
    palm_behind_grasp_m=0.06767,
)
