"""``graspsim train``, ``evaluate`` and ``label``: learning F(grasp, action, object) (issue 7)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction) -> None:
    """Adds nothing yet: the learning commands land with issue 7."""
