"""A :class:`~graspsim.assets.grippers.GripperSpec` as JSON-ready values, and back: how a
dataset's ``grippers`` table and a user hand's ``gripper.json`` store a spec. Kept apart from
the hands' package, which loads dm_control, so that reading a spec stays light.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspsim.errors import InputError

if TYPE_CHECKING:  # the hands' models load dm_control: imported where they are used
    from graspsim.assets.grippers import GripperSpec

# The spec's fields that name things or hold figures (all but the MJCF's path, stored as
# ``mjcf_file``: the file's path relative to the model folder).
_TUPLES = ("finger_joints", "finger_actuators", "pads", "pad_size_m")


def spec_to_dict(spec: GripperSpec) -> dict[str, Any]:
    """The spec as JSON-ready values, ``mjcf_path`` as ``mjcf_file`` (within its folder)."""
    data: dict[str, Any] = {}
    for item in dataclasses.fields(spec):
        value = getattr(spec, item.name)
        if item.name == "mjcf_path":
            data["mjcf_file"] = Path(value).name
        else:
            data[item.name] = list(value) if isinstance(value, tuple) else value
    return data


def spec_from_dict(data: Mapping[str, Any], mjcf_path: Path) -> GripperSpec:
    """The spec of :func:`spec_to_dict`, its MJCF at ``mjcf_path``."""
    from graspsim.assets.grippers import GripperSpec

    values = {k: v for k, v in data.items() if k != "mjcf_file"}
    for name in _TUPLES:
        values[name] = tuple(values[name])
    try:
        return GripperSpec(mjcf_path=mjcf_path, **values)
    except TypeError as exc:
        raise InputError(f"a stored gripper spec does not rebuild ({exc})") from None
