"""Joint-space motion planning with OMPL's RRTConnect, checked against the MuJoCo scene.

The space is the group's 8 joints (torso + 7 arm joints, a ``RealVectorStateSpace`` bounded by
the joint limits); a state is valid when :class:`~graspsim.plan.collision.CollisionChecker`
finds no contact there (``mj_kinematics`` + ``mj_collision`` on a scratch ``MjData``). OMPL
checks motions at discrete states ``resolution x`` the space's extent apart (about 0.05 rad
here), so a thin obstacle can slip between two checked states: the simplified path is
re-checked densely, every segment at most ``dense_step_rad`` apart in the max-norm, and a path
that fails is planned again (up to ``attempts`` times, each at half the resolution before).
Why 0.005 rad: between two checked states a link point a metre from the joints moves about
5 mm, the clearance the checker keeps the arm links from the scene
(:mod:`graspsim.plan.collision`), so no link can pass into an obstacle unseen.

Nothing here is bounded by time, so a loaded machine plans the same path: an attempt stops
after ``max_checks`` validity checks, and the path is simplified until no shortcut or vertex
reduction shortens it any more (``PathSimplifier.simplifyMax``). Its length is reported as
``sum_k ||q_k+1 - q_k||_2`` over the seven arm joints in radians (the torso travels in
metres, reported apart).

ompl 2.0.1 (nanobind) quirks honoured here: states are read with ``s[i]`` (``copyToReals``
leaves its list unchanged), the space is set up before states are written, and a plain Python
function is the validity checker. Every attempt reseeds OMPL's seed generator
(``RNG.setSeed``) before it creates its planner, whose generators draw their seeds from it:
a plan depends on its own seed alone, not on what was planned before in the process (OMPL logs
that seeding after the first generator is "not deterministic"; it is for generators created
afterwards, and its log is silenced).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from graspsim.plan.collision import CollisionChecker
from graspsim.plan.errors import NoPath


@dataclass(frozen=True)
class RRTSettings:
    max_checks: int = 20_000  # validity checks per attempt (~0.5 s): a budget, not a clock
    resolution: float = 0.005  # OMPL's motion-check step, as a fraction of the space's extent
    dense_step_rad: float = 0.005  # dense re-check: at most this far apart, max-norm
    attempts: int = 3


@dataclass
class JointPath:
    """Waypoints of the group (k, 8) from start to goal, and what it cost to find them."""

    waypoints: np.ndarray
    planning_time_s: float
    attempts: int
    checks: int

    @property
    def length_rad(self) -> float:
        """Summed joint-space length of the seven arm joints, radians."""
        return float(np.linalg.norm(np.diff(self.waypoints[:, 1:], axis=0), axis=1).sum())

    @property
    def torso_travel_m(self) -> float:
        return float(np.abs(np.diff(self.waypoints[:, 0])).sum())


def seed_ompl(seed: int) -> None:
    """Seed OMPL's seed generator: planners created from now on sample from ``seed``."""
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)  # OMPL reads 0 as "choose one"


def densely_free(
    checker: CollisionChecker, waypoints: np.ndarray, step_rad: float, **kwargs: bool
) -> bool:
    """Every segment of ``waypoints`` is free, checked at most ``step_rad`` apart."""
    return all(
        checker.segment_is_free(a, b, step_rad, **kwargs)
        for a, b in zip(waypoints[:-1], waypoints[1:], strict=True)
    )


def _solve_once(
    checker: CollisionChecker,
    start: np.ndarray,
    goal: np.ndarray,
    settings: RRTSettings,
    resolution: float,
    seed: int,
) -> np.ndarray | None:
    from ompl import base as ob
    from ompl import geometric as og

    seed_ompl(seed)
    group = checker.group
    space = ob.RealVectorStateSpace(len(group))
    bounds = ob.RealVectorBounds(len(group))
    for i, (low, high) in enumerate(zip(group.lower, group.upper, strict=True)):
        bounds.setLow(i, float(low))
        bounds.setHigh(i, float(high))
    space.setBounds(bounds)
    space.setup()
    info = ob.SpaceInformation(space)
    dimension = len(group)

    def valid(state) -> bool:
        return checker.is_free(np.array([state[i] for i in range(dimension)]))

    info.setStateValidityChecker(valid)
    info.setStateValidityCheckingResolution(resolution)
    info.setup()
    start_state, goal_state = space.allocState(), space.allocState()
    for i in range(dimension):
        start_state[i] = float(start[i])
        goal_state[i] = float(goal[i])
    problem = ob.ProblemDefinition(info)
    problem.setStartAndGoalStates(start_state, goal_state)
    planner = og.RRTConnect(info)
    planner.setProblemDefinition(problem)
    planner.setup()
    spent = checker.checks
    budget = ob.PlannerTerminationCondition(lambda: checker.checks - spent >= settings.max_checks)
    status = planner.solve(budget)
    if status.getStatus() != ob.PlannerStatus.EXACT_SOLUTION:
        return None
    path = problem.getSolutionPath()
    og.PathSimplifier(info).simplifyMax(path)
    states = path.getStates()
    return np.array([[state[i] for i in range(dimension)] for state in states])


def plan_path(
    checker: CollisionChecker,
    start: np.ndarray,
    goal: np.ndarray,
    settings: RRTSettings | None = None,
    seed: int = 0,
) -> JointPath:
    """A densely re-checked, simplified collision-free path ``start -> goal`` (both free),
    planned from ``seed`` (attempt ``k`` from ``seed + k``).

    :class:`~graspsim.plan.errors.NoPath` when every attempt failed (no solution in time, or
    one whose dense re-check found a collision).
    """
    settings = settings or RRTSettings()
    started = time.perf_counter()
    checks_before = checker.checks
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    if not checker.is_free(start) or not checker.is_free(goal):
        raise NoPath("the start or the goal configuration is in collision")
    resolution = settings.resolution
    for attempt in range(1, settings.attempts + 1):
        waypoints: np.ndarray | None
        if checker.segment_is_free(start, goal, settings.dense_step_rad):
            waypoints = np.stack([start, goal])  # the straight line is free: nothing to plan
        else:
            waypoints = _solve_once(checker, start, goal, settings, resolution, seed + attempt)
        if waypoints is not None and densely_free(checker, waypoints, settings.dense_step_rad):
            return JointPath(
                waypoints, time.perf_counter() - started, attempt, checker.checks - checks_before
            )
        resolution /= 2
    raise NoPath(f"RRTConnect found no collision-free path in {settings.attempts} attempts")
