"""An export's output folder, all or nothing: written under a temporary name beside ``--out`` and
renamed into place once complete, so a failure or an interruption leaves no half-written export
(and an ``--overwrite``'s old folder stays until the new one is in place)."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspsim.errors import InputError


def check_out(out: Path, overwrite: bool) -> None:
    """Refuse an ``out`` that is a file, or a folder with something in it (unless ``overwrite``)."""
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise InputError(f"{out}: exists and is not a folder")
        if not overwrite and any(out.iterdir()):
            raise InputError(f"{out}: exists and is not empty (give --overwrite to replace it)")


@contextmanager
def staged_folder(out: Path, overwrite: bool) -> Iterator[Path]:
    """A temporary folder to write the export into; on success it becomes ``out``."""
    out = Path(out)
    check_out(out, overwrite)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror or exc}") from None
    try:
        yield staging
        _commit(staging, out)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


def _commit(staging: Path, out: Path) -> None:
    old = None
    try:
        if out.is_dir():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old)  # onto an empty folder: atomic
        os.replace(staging, out)
    except OSError as exc:
        if old is not None and not out.exists():
            os.replace(old, out)
            old = None
        raise InputError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
