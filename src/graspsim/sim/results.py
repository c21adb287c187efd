"""What simulation returns: typed results, turned into JSON (and so HDF5 columns) once, here.

- :class:`Verdict`: valid, and the reason code;
- :class:`Metrics`: the base of every measurement set, units in the field names;
- :class:`LiftMetrics` and :class:`LiftResult`: the lift trial (the stability check);
- :class:`ActionResult`: one action's verdict, its own metrics (each action module defines its
  :class:`Metrics`), and the physics steps it took;
- :class:`LabelResult`: one grasp's labels for ``lift`` and the asked actions.

Inner code reads and writes the typed fields; ``to_dict`` is called at the boundary (the CLI's
JSON, the dataset writer), where every action's metrics also carry the strict lift's
``lift_valid``, ``lift_slip_m`` and ``lift_rotation_deg`` and its ``simulated_steps``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from graspsim.sim.schedule import Schedule


@dataclass(frozen=True)
class Verdict:
    valid: bool
    reason: str

    def to_dict(self) -> dict[str, Any]:
        return {"valid": self.valid, "reason": self.reason}


def _plain(value: Any) -> Any:
    """A JSON value: tuples and arrays become lists, numpy scalars Python numbers."""
    if isinstance(value, tuple | list | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass
class Metrics:
    """A set of named measurements; subclasses declare the fields (units in their names)."""

    def to_dict(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}


@dataclass
class LiftMetrics(Metrics):
    """What the lift trial measured (see :mod:`graspsim.sim.judge` for what decides what)."""

    collision: bool = False  # the open gripper overlapped something at the grasp pose
    approach_shift_m: float = 0.0  # how far the approach moved the object before the close
    approach_rotation_deg: float = 0.0
    closed_width_m: float = 0.0  # pad gap when the lift began
    object_in_gripper: bool = False  # both pads touch the object at the end
    slip_m: float = math.nan  # relative to the gripper, since the fingers closed
    rotation_deg: float = math.nan
    max_penetration_m: float = 0.0  # deepest gripper penetration seen
    final_width_m: float = math.nan
    left_pad_contacts: int = 0
    right_pad_contacts: int = 0
    table_contacts: int = 0  # most gripper-table contacts at one check
    simulated_steps: int = 0
    stopped_early: bool = False  # ended once its outcome was decided


@dataclass
class LiftResult:
    """A lift trial's verdict and metrics and, if the object is still held, the lifted
    snapshot the actions start from: ``lifted_state`` (``mj_getState``), the last mount target
    and the time."""

    verdict: Verdict
    metrics: LiftMetrics
    grasp_world: np.ndarray  # 4x4, where the grasp was asked for
    held: bool = False  # between the pads at the end, both touching it: actions may roll out
    lifted_state: np.ndarray | None = None
    lifted_mount_target: np.ndarray | None = None
    lifted_time_s: float = 0.0
    schedule: Schedule | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {**self.verdict.to_dict(), "metrics": self.metrics.to_dict()}

    def strict_metrics(self) -> dict[str, Any]:
        """The strict lift's outcome, carried by every action (so users can filter strictly)."""
        return {
            "lift_valid": self.verdict.valid,
            "lift_slip_m": self.metrics.slip_m,
            "lift_rotation_deg": self.metrics.rotation_deg,
        }


@dataclass(frozen=True)
class ActionResult:
    """An action's verdict; its metrics (None: nothing was simulated, e.g. ``lift_failed``)."""

    verdict: Verdict
    metrics: Metrics | None = None
    simulated_steps: int = 0

    def to_dict(self, lift: LiftResult | None = None) -> dict[str, Any]:
        """``{"valid", "reason", "metrics"}``; with ``lift``, the metrics of a simulated action
        also carry the strict lift's outcome and the steps simulated."""
        metrics = {} if self.metrics is None else self.metrics.to_dict()
        if self.metrics is not None and lift is not None:
            metrics.update(lift.strict_metrics(), simulated_steps=self.simulated_steps)
        return {**self.verdict.to_dict(), "metrics": metrics}


@dataclass
class LabelResult:
    """One grasp's labels: the lift, and each asked action in the order asked."""

    lift: LiftResult
    actions: dict[str, ActionResult]

    def verdict(self, action: str) -> Verdict:
        return self.lift.verdict if action == "lift" else self.actions[action].verdict

    def verdicts(self) -> dict[str, Verdict]:
        """Every label, ``lift`` first."""
        return {"lift": self.lift.verdict, **{n: r.verdict for n, r in self.actions.items()}}

    @property
    def simulated_steps(self) -> int:
        """Physics steps of the lift (approach and close included) and every rollout."""
        return self.lift.metrics.simulated_steps + sum(
            r.simulated_steps for r in self.actions.values()
        )

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """``{action: {"valid", "reason", "metrics"}}``, ``lift`` first."""
        results = {"lift": self.lift.to_dict()}
        for name, result in self.actions.items():
            results[name] = result.to_dict(self.lift)
        return results
