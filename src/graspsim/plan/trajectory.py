"""Time parameterisation of a joint path within the velocity limits.

Each segment ``q_k -> q_k+1`` of the path is a rest-to-rest minimum-jerk move,
``q(t) = q_k + s(t / T_k) (q_k+1 - q_k)`` with ``s(u) = 10 u^3 - 15 u^4 + 6 u^5``, whose peak
speed is ``15/8`` of the mean. Joint ``j`` then peaks at ``15/8 |dq_j| / T_k``, so the
shortest duration within the limits ``v_j`` is

    T_k = max(T_min, 15/8 max_j |dq_j| / v_j).

The segments stop at every waypoint (the simplified paths have a handful); the trajectory is
sampled at the control tick for the position servos.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.sim.schedule import minimum_jerk

PEAK_OVER_MEAN = 15.0 / 8.0


@dataclass
class Trajectory:
    """Joint targets (n, 8) one per tick of ``tick_s``; ``durations_s`` per segment."""

    tick_s: float
    positions: np.ndarray
    durations_s: np.ndarray

    @property
    def duration_s(self) -> float:
        return float(self.durations_s.sum())

    def velocities(self) -> np.ndarray:
        """Finite-difference joint velocities between ticks, (n - 1, 8)."""
        return np.diff(self.positions, axis=0) / self.tick_s


def segment_duration(
    delta: np.ndarray, velocity_limits: np.ndarray, minimum_s: float = 0.1
) -> float:
    """The shortest minimum-jerk duration that keeps every joint within its limit."""
    return max(minimum_s, PEAK_OVER_MEAN * float(np.max(np.abs(delta) / velocity_limits)))


def time_parameterize(
    waypoints: np.ndarray, velocity_limits: np.ndarray, tick_s: float
) -> Trajectory:
    """The waypoints as minimum-jerk segments at the limits, sampled every ``tick_s``.

    Durations are rounded up to whole ticks, so sampled speeds stay within the limits too.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    rows = [waypoints[0]]
    durations = []
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        ticks = int(np.ceil(segment_duration(b - a, velocity_limits) / tick_s - 1e-9))
        durations.append(ticks * tick_s)
        rows.extend(a + s * (b - a) for s in minimum_jerk(ticks))
    return Trajectory(tick_s, np.asarray(rows), np.asarray(durations))
