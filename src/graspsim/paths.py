"""Where graspsim finds its shipped assets and keeps the user's data.

Shipped assets live in the repository's ``assets/`` folder. Installed as a wheel they travel
inside the package as ``graspsim/_data``; in a source checkout (editable install) they are read
from the repository directly. User data (imported meshes, decomposition cache) lives under
``$GRASPSIM_HOME``, by default the per-user data folder, never inside the package.
"""

from __future__ import annotations

import os
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def assets_dir() -> Path:
    """The folder holding ``tiago_gripper/``, ``tiago/`` and ``kitchen/``."""
    bundled = _PACKAGE_DIR / "_data"
    if bundled.is_dir():
        return bundled
    checkout = _PACKAGE_DIR.parents[1] / "assets"
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"graspsim assets not found in {bundled} or {checkout}")


def home_dir() -> Path:
    """``$GRASPSIM_HOME``, else ``$XDG_DATA_HOME/graspsim``, else ``~/.local/share/graspsim``."""
    env = os.environ.get("GRASPSIM_HOME")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_DATA_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".local" / "share"
    return base / "graspsim"


def user_objects_dir() -> Path:
    """The user library: one folder per imported object."""
    return home_dir() / "objects"


def cache_dir() -> Path:
    """Content-addressed cache of convex decompositions."""
    return home_dir() / "cache"
