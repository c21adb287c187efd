"""Progress of a bench run on stderr, as ``generate`` reports its own
(:mod:`graspsim.generate.progress`): a live bar per section on a terminal, else plain lines (a
section's start, a line every ``every_s`` seconds while it runs, its end with its wall time).

A section reports through the callback :meth:`BenchProgress.section` returns,
``report(done, total, what)``: ``done`` of ``total`` steps, the step just finished being
``what``. Stdout is never written to, so ``bench --json`` stays parseable.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TextIO

Report = Callable[[int, int, str], None]


def _silent(done: int, total: int, what: str) -> None:
    """The report of a bench run without progress."""


class BenchProgress:
    """One bench run's progress (see the module docstring)."""

    def __init__(
        self,
        label: str = "bench",
        *,
        stream: TextIO | None = None,
        every_s: float = 10.0,
        enabled: bool = True,
    ) -> None:
        self.stream = stream or sys.stderr
        self.label = label
        self.every_s = every_s
        self.enabled = enabled
        self.live = enabled and self.stream.isatty()
        self._bar: Any = None  # a rich Progress while live
        self._start = time.monotonic()

    def __enter__(self) -> BenchProgress:
        self._start = time.monotonic()
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
            from rich.progress import Progress as Bar

            self._bar = Bar(
                TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                TimeElapsedColumn(), TextColumn("{task.fields[what]}"),
                console=Console(file=self.stream), transient=False,
            )  # fmt: skip
            self._bar.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.stop()
        elif self.enabled and exc[0] is None:
            self._write(f"done in {time.monotonic() - self._start:.0f} s")

    def _write(self, text: str) -> None:
        self.stream.write(f"{self.label}: {text}\n")
        self.stream.flush()

    @contextmanager
    def section(self, name: str, index: int, count: int) -> Iterator[Report]:
        """The report callback of section ``name`` (the ``index``-th of ``count``, from 1)."""
        if not self.enabled:
            yield _silent
            return
        started = last = time.monotonic()
        title = f"{name} ({index}/{count})"
        bar = self._bar
        if bar is not None:
            task = bar.add_task(f"{self.label} {title}", total=None, what="")

            def live(done: int, total: int, what: str) -> None:
                bar.update(task, completed=done, total=total, what=what)

            yield live
            return
        self._write(f"{title} started")

        def report(done: int, total: int, what: str) -> None:
            nonlocal last
            now = time.monotonic()
            if now - last >= self.every_s:
                last = now
                self._write(f"{title} {done}/{total} steps, {now - started:.0f} s ({what})")

        yield report
        self._write(f"{title} done in {time.monotonic() - started:.0f} s")


__all__ = ["BenchProgress", "Report"]
