"""Action rollouts that label grasps. Each branches from the lift's snapshot.

``ACTIONS`` maps a name to ``run(world, lift, on_tick) -> ActionResult``; the modules document
each motion and its physical criteria. Every reason code an action can give:

``lift_failed`` (the lift before it failed: nothing more is simulated), ``dropped``,
``slipped``, ``spilled``, ``blocked_opening``, ``no_opening``, ``toppled``, ``missed_target``,
``collision``, ``lifted_off``, ``dragged``, ``not_released``.
"""

from __future__ import annotations

from graspsim.sim.actions.base import Action, ActionPlan, ActionResult, Trace
from graspsim.sim.actions.clean import CLEAN
from graspsim.sim.actions.pour import POUR
from graspsim.sim.actions.serve import SERVE
from graspsim.sim.actions.slide import PULL, PUSH

ACTIONS: dict[str, Action] = {action.name: action for action in (CLEAN, SERVE, POUR, PUSH, PULL)}

__all__ = ["ACTIONS", "Action", "ActionPlan", "ActionResult", "Trace"]
