"""``graspsim execute``: the TIAGo arm to the chosen grasp, then the action (issue 8)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction) -> None:
    """Adds nothing yet: the arm command lands with issue 8."""
