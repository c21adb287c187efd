"""Parallel grippers: a :class:`GripperSpec` per hand, the floating mount of grasp trials, and
their figures measured in simulation. ``GRIPPERS`` names the built-in hands: TIAGo's PAL
gripper (the default), the Franka hand and the Robotiq 2F-85; :func:`get_gripper` and
:func:`all_grippers` also find the user's hands (``graspsim gripper add``,
:mod:`graspsim.assets.grippers.user`), stored under ``$GRASPSIM_HOME/grippers``.
"""

from graspsim.assets.grippers.panda import PANDA
from graspsim.assets.grippers.robotiq_2f85 import ROBOTIQ_2F85
from graspsim.assets.grippers.spec import PREFIX, GripperSpec
from graspsim.assets.grippers.tiago import TIAGO
from graspsim.errors import InputError

GRIPPERS: dict[str, GripperSpec] = {spec.name: spec for spec in (TIAGO, PANDA, ROBOTIQ_2F85)}
DEFAULT_GRIPPER = TIAGO


def get_gripper(name: str) -> GripperSpec:
    """The built-in or user hand called ``name``; :class:`InputError` naming the choices
    otherwise."""
    from graspsim.assets.grippers.user import load_user_gripper, user_gripper_names

    if name in GRIPPERS:
        return GRIPPERS[name]
    spec = load_user_gripper(name)
    if spec is None:
        choices = ", ".join([*GRIPPERS, *user_gripper_names()])
        raise InputError(f"unknown gripper {name!r} (choose from {choices})")
    return spec


def checked_gripper_names(names: list[str], label: str = "gripper") -> tuple[str, ...]:
    """``names`` if each is a known hand and none comes twice; :class:`InputError` otherwise
    (``label`` starts the message: the flag or key they came from)."""
    for name in names:
        get_gripper(name)  # unknown gripper ... (choose from ...)
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise InputError(f"{label} names {twice[0]!r} twice")
    return tuple(names)


def all_grippers() -> dict[str, GripperSpec]:
    """Every hand by name: the built-in ones (``GRIPPERS``), then the user's, sorted."""
    from graspsim.assets.grippers.user import load_user_gripper, user_gripper_names

    hands = dict(GRIPPERS)
    for name in user_gripper_names():
        spec = load_user_gripper(name)
        if spec is not None:
            hands[name] = spec
    return hands


__all__ = [
    "checked_gripper_names",
    "DEFAULT_GRIPPER",
    "GRIPPERS",
    "PANDA",
    "PREFIX",
    "ROBOTIQ_2F85",
    "TIAGO",
    "GripperSpec",
    "all_grippers",
    "get_gripper",
]
