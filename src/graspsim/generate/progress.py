"""Progress of a generate run on stderr: a live bar on a terminal, else a plain log line every
``every_s`` seconds (objects done, grasps done, labels/s, ETA). A label is one grasp judged for
one action."""

from __future__ import annotations

import sys
import time
from collections import Counter
from collections.abc import Mapping
from typing import Any, TextIO


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    """Counts finished units; ``units_per_object`` gives how many units each object has."""

    def __init__(
        self,
        units_per_object: Mapping[str, int],
        grasps_total: int,
        n_actions: int,
        *,
        stream: TextIO | None = None,
        every_s: float = 10.0,
        enabled: bool = True,
    ) -> None:
        self.stream = stream or sys.stderr
        self.units_left = Counter(units_per_object)
        self.objects_total = len(units_per_object)
        self.grasps_total = grasps_total
        self.grasps_done = 0
        self.n_actions = n_actions
        self.every_s = every_s
        self.enabled = enabled
        self.live = enabled and self.stream.isatty()
        self._bar: Any = None  # a rich Progress while live
        self._start = time.monotonic()
        self._last_line = self._start
        self._new_grasps = 0

    @property
    def objects_done(self) -> int:
        return self.objects_total - sum(1 for n in self.units_left.values() if n > 0)

    def skip(self, object_name: str, grasps: int) -> None:
        """A unit committed by an earlier run (``--resume``)."""
        self.units_left[object_name] -= 1
        self.grasps_done += grasps

    def __enter__(self) -> Progress:
        self._start = self._last_line = time.monotonic()
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn
            from rich.progress import Progress as Bar

            self._bar = Bar(
                TextColumn("generate"), BarColumn(), MofNCompleteColumn(), TextColumn("grasps"),
                TextColumn("{task.fields[status]}"), console=Console(file=self.stream),
                transient=False,
            )  # fmt: skip
            self._bar.start()
            self._task = self._bar.add_task(
                "generate", total=self.grasps_total, completed=self.grasps_done,
                status=self._status(),
            )  # fmt: skip
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.stop()
        elif self.enabled and exc[0] is None:
            self._line()

    def _status(self) -> str:
        elapsed = max(time.monotonic() - self._start, 1e-9)
        rate = self._new_grasps / elapsed
        left = self.grasps_total - self.grasps_done
        eta = _clock(left / rate) if rate > 0 else "?"
        return (
            f"{self.objects_done}/{self.objects_total} objects · "
            f"{rate * self.n_actions:.2f} labels/s · ETA {eta}"
        )

    def _line(self) -> None:
        self.stream.write(
            f"generate: {self.grasps_done}/{self.grasps_total} grasps · {self._status()}\n"
        )
        self.stream.flush()

    def advance(self, object_name: str, grasps: int, planned: int) -> None:
        """A unit finished with ``grasps`` of its ``planned`` grasps labelled."""
        self.units_left[object_name] -= 1
        self.grasps_done += grasps
        self.grasps_total -= planned - grasps  # a sampler found fewer than asked
        self._new_grasps += grasps
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(
                self._task, completed=self.grasps_done, total=self.grasps_total,
                status=self._status(),
            )  # fmt: skip
        elif time.monotonic() - self._last_line >= self.every_s:
            self._last_line = time.monotonic()
            self._line()
