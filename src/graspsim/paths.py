"""Where graspsim finds its shipped assets and keeps the user's data.

Shipped assets live in the repository's ``assets/`` folder. Installed as a wheel they travel
inside the package as ``graspsim/_data``; in a source checkout (editable install) they are read
from the repository directly. User data (imported meshes, decomposition cache) lives under
``$GRASPSIM_HOME``, by default the per-user data folder, never inside the package. Folders
graspsim writes (an object, a model) are staged and renamed into place whole.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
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


def user_grippers_dir() -> Path:
    """The user's hands (``graspsim gripper add``): one folder per hand."""
    return home_dir() / "grippers"


def cache_dir() -> Path:
    """Content-addressed cache of convex decompositions."""
    return home_dir() / "cache"


@contextmanager
def staged_folder(final: Path) -> Iterator[Path]:
    """Yield an empty folder beside ``final`` to fill; if the block ends without an error, the
    folder takes ``final``'s place by rename (an existing ``final`` is renamed aside, then
    deleted), so a reader finds the old folder or the new one, never half of either. On an
    error, or an interrupt, the staged folder is removed and ``final`` is untouched."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".tmp-{final.name}-", dir=final.parent))
    try:
        yield staging
        if final.exists():
            retired = final.with_name(f".old-{final.name}-{os.getpid()}")
            os.replace(final, retired)
            os.replace(staging, final)
            shutil.rmtree(retired)
        else:
            os.replace(staging, final)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
