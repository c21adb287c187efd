"""Writing one section of a shared document, leaving the others as they are."""

from __future__ import annotations

from pathlib import Path


def write_section(path: Path, heading: str, text: str, title: str = "") -> None:
    """Replace the section that starts with ``heading`` (a ``## `` line) by ``text``, which
    starts with that heading; append it if absent. A new file starts with ``title``."""
    old = path.read_text() if path.exists() else (title.rstrip("\n") + "\n" if title else "")
    start = old.find(heading)
    if start < 0:
        new = old.rstrip("\n") + ("\n\n" if old.strip() else "") + text
    else:
        end = old.find("\n## ", start + len(heading))
        new = old[:start] + text.rstrip("\n") + "\n" + ("" if end < 0 else old[end:])
    path.write_text(new.rstrip("\n") + "\n")
