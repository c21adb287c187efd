"""Action rollouts that label grasps. Each branches from the lift's snapshot.

``ACTIONS`` maps a name to ``run(world, lift, on_tick) -> ActionResult``; the modules document
each motion and its physical criteria. Every reason code an action can give:

``lift_failed`` (the lift before it failed: nothing more is simulated), ``dropped``,
``slipped``, ``spilled``, ``blocked_opening``, ``no_opening``, ``toppled``, ``missed_target``,
``collision``, ``lifted_off``, ``dragged``, ``not_released``.
"""

from __future__ import annotations

from graspsim.sim.actions.base import ActionResult
from graspsim.sim.actions.clean import run_clean
from graspsim.sim.actions.pour import run_pour
from graspsim.sim.actions.serve import run_serve
from graspsim.sim.actions.slide import run_pull, run_push

ACTIONS = {
    "clean": run_clean,
    "serve": run_serve,
    "pour": run_pour,
    "push": run_push,
    "pull": run_pull,
}

__all__ = ["ACTIONS", "ActionResult"]
