"""Action rollouts that label grasps, and the registry every list of action names derives from.

``ACTIONS`` maps each action's name to its :class:`Action` (plan, judge, rollout), in report
order; ``LABELS`` is every label a grasp gets: ``lift``, the stability check the others need,
then the actions. The modules document each motion and its physical criteria. Every reason
code an action can give:

``lift_failed`` (the lift before it failed: nothing more is simulated), ``dropped``,
``slipped``, ``spilled``, ``blocked_opening``, ``no_opening``, ``toppled``, ``missed_target``,
``collision``, ``lifted_off``, ``dragged``, ``not_released``.
"""

from __future__ import annotations

from graspsim.errors import InputError
from graspsim.sim.actions.base import Action, ActionPlan, Trace
from graspsim.sim.actions.clean import CLEAN
from graspsim.sim.actions.pour import POUR
from graspsim.sim.actions.serve import SERVE
from graspsim.sim.actions.slide import PULL, PUSH

ACTIONS: dict[str, Action] = {action.name: action for action in (CLEAN, SERVE, POUR, PUSH, PULL)}
LABELS: tuple[str, ...] = ("lift", *ACTIONS)


def check_action(name: str) -> str:
    """``name`` if it is a label (``lift`` or an action); :class:`InputError` otherwise."""
    if name not in LABELS:
        raise InputError(f"unknown action {name!r} (choose from {', '.join(LABELS)})")
    return name


def parse_actions(text: str) -> list[str]:
    """``"lift"``, an action, a comma list, or ``"all"`` (the five); InputError otherwise."""
    names = list(ACTIONS) if text == "all" else [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in LABELS]
    if unknown or not names:
        raise InputError(
            f"unknown action {', '.join(unknown) or text!r} (choose from {', '.join(LABELS)}, all)"
        )
    return names


__all__ = ["ACTIONS", "LABELS", "Action", "ActionPlan", "Trace", "check_action", "parse_actions"]
