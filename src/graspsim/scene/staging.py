"""Where an object stands on the table when a trial starts: the table's centre, or its edge.

A plate lies flat, 12 to 13 mm tall: no open parallel gripper clears both it and the table at
the centre, so a person slides it to the table's edge and pinches its rim where it overhangs.
The ``edge`` staging does the same: the object in its resting pose at the table's near edge
(the robot's side, world -x, where the arm stands), its -x extreme ``overhang_m`` beyond the
edge, centred in y. The table's near edge lies at ``x_e = -TABLE_HALF_SIZE[0]``, so the object
frame's origin is put at

    p = (x_e - overhang_m - min_v x_v, 0, TABLE_TOP_Z)

(``v`` the hull's vertices in the object frame). The object must still stand: its centre of mass
has to lie at least :data:`MIN_SUPPORT_M` inside the edge, or the overhang is refused.

The plans and judges of the actions read positions relative to the start (``serve``'s target
is the start plus its offset, ``push`` and ``pull`` slide from where the object stands) or to
the fixed props (the bin, the glass), so they mean the same at either spot.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config, StagingConfig
from graspsim.errors import InputError, ModelError
from graspsim.scene.kitchen import OBJECT_SPOT, TABLE_HALF_SIZE, TABLE_TOP_Z

NEAR_EDGE_X = -TABLE_HALF_SIZE[0]  # the table's edge on the robot's side, world x
MIN_SUPPORT_M = 0.01  # the centre of mass at least this far inside the edge


def spawn_position_world(record: ObjectRecord, staging: StagingConfig) -> np.ndarray:
    """The world position of the object frame's origin before settling, for ``staging``."""
    if staging.spot == "centre":
        return OBJECT_SPOT.copy()
    if staging.spot != "edge":
        raise ModelError(
            f"staging {staging.spot!r} must be resolved to centre or edge before a world is "
            "built (graspsim.sampling.staging.resolve_staging)"
        )
    near = float(np.min(record.outline_vertices[:, 0]))
    x = NEAR_EDGE_X - staging.overhang_m - near
    support = x + float(record.com_m[0]) - NEAR_EDGE_X
    if support < MIN_SUPPORT_M:
        reach = float(record.com_m[0]) - near - MIN_SUPPORT_M
        raise InputError(
            f"an overhang of {staging.overhang_m:g} m puts the centre of mass of "
            f"{record.name!r} off the table's edge: use --overhang below {max(reach, 0):.3f}"
        )
    return np.array([x, 0.0, TABLE_TOP_Z])


def staging_record(record: ObjectRecord, staging: StagingConfig) -> dict[str, Any]:
    """What a dataset stores of an object's staging: ``{"spot", "overhang_m", "position_m"}``
    (``overhang_m`` null at the centre; ``position_m`` the object frame's origin, world, before
    settling)."""
    position = spawn_position_world(record, staging)
    return {
        "spot": staging.spot,
        "overhang_m": staging.overhang_m if staging.spot == "edge" else None,
        "position_m": [round(float(v), 6) for v in position],
    }


def staging_from_record(stored: Mapping[str, Any] | None, base: StagingConfig) -> StagingConfig:
    """The staging a dataset recorded (:func:`staging_record`; None, as in a file made before
    staging: the centre), on ``base``'s other settings."""
    if stored is not None and stored.get("spot") == "edge":
        return replace(base, spot="edge", overhang_m=float(stored["overhang_m"]))
    return replace(base, spot="centre")


def staging_label(stored: Mapping[str, Any] | None) -> str:
    """How a table names an object's staging: ``" (edge, 60 mm over)"``, or ``""`` at the
    centre (:func:`staging_record`'s dict, or None)."""
    if stored is None or stored.get("spot") != "edge":
        return ""
    return f" (edge, {1000 * float(stored['overhang_m']):.0f} mm over)"


def staged_config(config: Config, stored: Mapping[str, Any] | None) -> Config:
    """``config`` with the staging a dataset recorded for one object."""
    return replace(config, staging=staging_from_record(stored, config.staging))


__all__ = [
    "MIN_SUPPORT_M",
    "NEAR_EDGE_X",
    "spawn_position_world",
    "staged_config",
    "staging_label",
    "staging_from_record",
    "staging_record",
]
