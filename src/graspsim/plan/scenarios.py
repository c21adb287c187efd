"""The arm's kitchen scenarios: the paper's two with the coke can, a mug served, a pan pulled.

A scenario is an object, how it stands at the table's object spot (turned about the vertical),
an action and, where the story asks for a part of the object, which grasps count ("by its
handle"). The tests and ``experiments/arm_scenarios.py`` run the same definitions.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Scenario:
    name: str
    object_name: str
    action: str
    story: str
    object_yaw_deg: float = 0.0
    handle_beyond_x_m: float | None = None  # grasps only where the object frame's x exceeds it

    @property
    def object_yaw_rad(self) -> float:
        return float(np.radians(self.object_yaw_deg))

    def grasp_filter(self) -> Callable[[np.ndarray], bool] | None:
        if self.handle_beyond_x_m is None:
            return None
        beyond = self.handle_beyond_x_m
        return lambda pose: bool(pose[0] > beyond)


SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario
    for scenario in (
        Scenario(
            "pour_coke_can", "coke_can", "pour",
            "the paper's: the coke can, its mouth turned towards the glass, poured into it",
            object_yaw_deg=90.0,
        ),
        Scenario(
            "bin_coke_can", "coke_can", "clean",
            "the paper's: the coke can thrown into the bin",
        ),
        Scenario("serve_mug", "mug_classic", "serve", "a mug carried 30 cm and set down"),
        # The handle (object +x) points to the robot's right front; the pan's body is at
        # x < 0.016 in its frame, so x > 0.05 is the handle.
        Scenario(
            "pull_pan", "pan_small", "pull",
            "the small pan, its handle towards the robot, pulled by the handle",
            object_yaw_deg=-135.0, handle_beyond_x_m=0.05,
        ),
    )
}  # fmt: skip
