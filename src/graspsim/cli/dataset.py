"""``graspsim generate``, ``inspect`` and ``replay``: labelled HDF5 datasets (issue 5)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction) -> None:
    """Adds nothing yet: the dataset commands land with issue 5."""
