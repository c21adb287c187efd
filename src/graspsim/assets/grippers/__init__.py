"""Parallel grippers: a :class:`GripperSpec` per hand, the floating mount of grasp trials, and
their figures measured in simulation. ``GRIPPERS`` names the built-in hands: TIAGo's PAL
gripper (the default), the Franka hand and the Robotiq 2F-85.
"""

from graspsim.assets.grippers.panda import PANDA
from graspsim.assets.grippers.robotiq_2f85 import ROBOTIQ_2F85
from graspsim.assets.grippers.spec import PREFIX, GripperSpec
from graspsim.assets.grippers.tiago import TIAGO
from graspsim.errors import InputError

GRIPPERS: dict[str, GripperSpec] = {spec.name: spec for spec in (TIAGO, PANDA, ROBOTIQ_2F85)}
DEFAULT_GRIPPER = TIAGO


def get_gripper(name: str) -> GripperSpec:
    """The built-in hand called ``name``; :class:`InputError` naming the choices otherwise."""
    if name not in GRIPPERS:
        raise InputError(f"unknown gripper {name!r} (choose from {', '.join(GRIPPERS)})")
    return GRIPPERS[name]


__all__ = [
    "DEFAULT_GRIPPER",
    "GRIPPERS",
    "PANDA",
    "PREFIX",
    "ROBOTIQ_2F85",
    "TIAGO",
    "GripperSpec",
    "get_gripper",
]
