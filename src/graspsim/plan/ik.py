"""Inverse kinematics of the arm with mink: differential IK iterated to a goal, with restarts.

Each iteration solves mink's QP (solver ``daqp``)

    min_v  ||J_f v + k e_f||^2_W + c_p ||v - (q_0 - q) / dt||^2 + lambda ||v||^2
    s.t.   q_low <= q + v dt <= q_high   (ConfigurationLimit)
           |v_i| <= v_max,i              (VelocityLimit, :data:`~graspsim.plan.arm.VELOCITY_LIMITS`)
           d_k + J_k v dt >= d_min       (CollisionAvoidanceLimit: each torso or arm link
                                          against the table and the bin)

for the joint velocity ``v`` and integrates ``q += v dt``: ``e_f`` is the frame task's error of
the grasp site against the goal (position and orientation, equally weighted), ``q_0`` the
posture task's target (the start configuration: among the many 8-joint solutions, the one
nearest the start is preferred) with a small cost ``c_p``. The velocity limit bounds each
iteration's step to ``v_max dt``, so a far goal is reached along a path, not by a jump. The
collision limit keeps the links from sinking into the table while the arm stretches for a low
goal (without it, most solutions for a side grasp of a can put the elbow through the table);
the model IK runs on is the kitchen and the robot without the object
(:func:`~graspsim.scene.arm_world.kinematic_model`), so the object and the robot's own links
are left to the full collision check of ``accept``.

Before any iteration, a goal the arm cannot reach is refused by a bound from the links alone:
the grasp site lies ``w`` along arm_7's z axis, which is the approach axis ``a``, so the wrist
(arm_7's origin) must be at ``p - w a``, and it is never farther from the shoulder (arm_1's
origin, on a vertical segment as the torso lifts) than the summed link offsets arm_1 -> arm_7.
Goals behind the object as seen from the robot fail this test in microseconds.

A goal is reached when the site is within ``position_tolerance_m`` and
``orientation_tolerance_deg`` of it. From each start at most ``iterations`` iterations are run,
fewer when the error stalls (pressed against a joint or collision limit, most starts that fail
stall within 20 iterations at a few centimetres);
the first starts are the seeds given (the ready pose, and the pre-grasps of grasps solved
before: a neighbouring goal converges from those in a few iterations), the others are drawn
uniformly within the joint limits from a seeded generator, and redrawn while ``accept``
rejects them (a start in collision would stay stuck against the collision limit). A converged
configuration that ``accept`` rejects (in collision) counts as a failed start, and so does a
start from which the QP admits no step (daqp finds the limits infeasible: a start that
``seed_draws`` draws left pressed into the collision limit).
:class:`~graspsim.plan.errors.Unreachable` when no start converged,
:class:`~graspsim.plan.errors.ArmCollision` when all that converged collided.

:meth:`ArmIK.track` is one iteration with the control tick as ``dt``: the tracker that follows a
moving target in physics, within the velocity limits.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from graspsim.assets import robot
from graspsim.assets.grippers import DEFAULT_GRIPPER, PREFIX, GripperSpec
from graspsim.plan.arm import GROUP, HOME, ArmGroup
from graspsim.plan.errors import ArmCollision, Unreachable
from graspsim.scene.arm_world import ROBOT


def grasp_site_name(gripper: GripperSpec) -> str:
    """The hand's grasp site in the arm's models: ``tiago/gripper/<grasp_site>``."""
    return ROBOT + PREFIX + gripper.grasp_site


@dataclass(frozen=True)
class IKSettings:
    restarts: int = 12  # random starts after the seed
    iterations: int = 60  # per start
    step_s: float = 0.5  # dt of the differential IK while converging
    position_tolerance_m: float = 1e-3
    orientation_tolerance_deg: float = 1.0
    posture_cost: float = 1e-3
    frame_damping: float = 0.1  # Levenberg-Marquardt damping of the frame task
    damping: float = 1e-3
    solver: str = "daqp"
    collision_margin_m: float = 0.008  # d_min of the collision limit (above the checker's 5 mm)
    collision_detection_m: float = 0.25  # pairs farther apart are left out: above a step
    seed_draws: int = 20  # draws per random start to find a collision-free one
    stall_iterations: int = 8  # give a start up when its position error fell by less than
    stall_progress_m: float = 0.002  # this over the last stall_iterations iterations


@dataclass
class IKSolution:
    """A configuration of the group, its residual errors and what it cost to find."""

    q: np.ndarray
    position_error_m: float
    orientation_error_deg: float
    iterations: int
    starts: int
    time_s: float


def pose_error(pose: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """(distance in m, angle in degrees) between two 4x4 poses.

    The angle of ``R_t^T R`` from its trace, ``cos(theta) = (tr - 1) / 2`` (a hundredth of a
    degree is below every tolerance here, so the poor conditioning near 0 does not matter).
    """
    cosine = (np.einsum("ij,ij->", target[:3, :3], pose[:3, :3]) - 1.0) / 2.0
    turn = np.degrees(np.arccos(min(1.0, max(-1.0, cosine))))
    return float(np.linalg.norm(pose[:3, 3] - target[:3, 3])), float(turn)


class ArmIK:
    """mink IK of the grasp site over the group, on the robot-alone model."""

    def __init__(
        self,
        robot_model: mujoco.MjModel,
        settings: IKSettings | None = None,
        gripper: GripperSpec = DEFAULT_GRIPPER,
    ) -> None:
        """``robot_model``: the kinematic model (kitchen + robot with ``gripper``, no free
        bodies); the frame task is ``gripper``'s grasp site."""
        self.settings = settings or IKSettings()
        self.model = robot_model
        self.gripper = gripper
        self.site = grasp_site_name(gripper)
        self.group = ArmGroup.of(robot_model)
        self.configuration = mink.Configuration(robot_model)
        self._q = self.configuration.q.copy()  # full qpos: the fingers stay where they are
        self._q[self.group.qpos] = HOME
        self.frame = mink.FrameTask(
            self.site,
            "site",
            position_cost=1.0,
            orientation_cost=1.0,
            lm_damping=self.settings.frame_damping,
        )
        self.posture = mink.PostureTask(robot_model, cost=self.settings.posture_cost)
        self._wrist_offset, self._shoulder, self._reach = _reach_bound(
            robot_model, self.group, self.site
        )
        self.steps = 0  # QP solves so far (the unit of IK work, whatever the machine)
        velocities = {
            ROBOT + name: float(v) for name, v in zip(GROUP, self.group.velocity, strict=True)
        }
        self.limits = [
            mink.ConfigurationLimit(robot_model),
            mink.VelocityLimit(robot_model, velocities),
            mink.CollisionAvoidanceLimit(
                robot_model,
                [(_arm_link_geoms(robot_model, gripper), _obstacle_geoms(robot_model))],
                minimum_distance_from_collisions=self.settings.collision_margin_m,
                collision_detection_distance=self.settings.collision_detection_m,
            ),
        ]

    def _full(self, q: np.ndarray) -> np.ndarray:
        full = self._q.copy()
        full[self.group.qpos] = q
        return full

    def pose(self, q: np.ndarray) -> np.ndarray:
        """4x4 world pose of the grasp site at ``q`` (forward kinematics)."""
        self.configuration.update(self._full(q))
        return self.configuration.get_transform_frame_to_world(self.site, "site").as_matrix()

    def current_pose(self) -> np.ndarray:
        """4x4 world pose of the grasp site at the configuration the last call left."""
        return self.configuration.get_transform_frame_to_world(self.site, "site").as_matrix()

    def within_reach(self, target: np.ndarray) -> bool:
        """The link-length bound of the module docstring (necessary, not sufficient)."""
        wrist = target[:3, 3] - self._wrist_offset * target[:3, 2]
        low, high = self._shoulder
        along = np.clip(np.dot(wrist - low, high - low) / np.dot(high - low, high - low), 0, 1)
        return float(np.linalg.norm(wrist - (low + along * (high - low)))) <= self._reach

    def _step(self, dt: float) -> None:
        self.steps += 1
        velocity = mink.solve_ik(
            self.configuration,
            [self.frame, self.posture],
            dt,
            self.settings.solver,
            damping=self.settings.damping,
            limits=self.limits,
        )
        self.configuration.integrate_inplace(velocity, dt)

    def _error(self, target: np.ndarray) -> tuple[float, float]:
        return pose_error(self.current_pose(), target)

    def converge(
        self, target: np.ndarray, start: np.ndarray, posture: np.ndarray | None = None
    ) -> tuple[np.ndarray, float, float, int]:
        """Iterate from ``start`` towards ``target``: (q, position and angle error, iterations)."""
        s = self.settings
        self.configuration.update(self._full(self.group.clip(start)))
        self.frame.set_target(mink.SE3.from_matrix(target))
        self.posture.set_target(self._full(start if posture is None else posture))
        error = self._error(target)
        history = [error[0]]
        iterations = 0
        while iterations < s.iterations and not self.reached(error):
            try:
                self._step(s.step_s)
            except mink.NoSolutionFound:
                break  # the limits admit no step (a start pressed into them): a failed start
            error = self._error(target)
            iterations += 1
            history.append(error[0])
            window = s.stall_iterations
            if len(history) > window and history[-window - 1] - error[0] < s.stall_progress_m:
                break  # stuck against a limit: a fresh start does better
        q = self.configuration.q[self.group.qpos].copy()
        return q, error[0], error[1], iterations

    def reached(self, error: tuple[float, float]) -> bool:
        """Within the position and orientation tolerances."""
        s = self.settings
        return error[0] <= s.position_tolerance_m and error[1] <= s.orientation_tolerance_deg

    def solutions(
        self,
        target: np.ndarray,
        seed_q: np.ndarray,
        rng: np.random.Generator,
        accept: Callable[[np.ndarray], bool] | None = None,
    ) -> Iterator[IKSolution]:
        """Configurations that reach ``target`` and that ``accept`` accepts, one per start (see
        the module docstring); ``seed_q`` is one seed (8,) or several (k, 8), tried first. When
        the starts run out, the reason none (more) was found is raised: :class:`Unreachable`
        or :class:`ArmCollision`."""
        started = time.perf_counter()
        if not self.within_reach(target):
            raise Unreachable("the goal is beyond the arm's reach (wrist too far from shoulder)")
        iterations = 0
        collided = 0
        found = 0
        seeds = np.atleast_2d(np.asarray(seed_q, dtype=float))
        for start_index in range(self.settings.restarts + 1):
            if start_index < len(seeds):
                start = seeds[start_index]
            else:
                start = self._random_start(rng, accept)
            q, position, angle, used = self.converge(target, np.asarray(start, dtype=float))
            iterations += used
            if not self.reached((position, angle)):
                continue
            if accept is not None and not accept(q):
                collided += 1
                continue
            found += 1
            yield IKSolution(
                q, position, angle, iterations, start_index + 1, time.perf_counter() - started
            )
        error = ArmCollision if collided and not found else Unreachable
        raise error(
            f"no {'collision-free ' if collided else ''}configuration reaches the goal "
            f"({self.settings.restarts + 1} starts, {collided} in collision"
            + (f", {found} rejected later)" if found else ")")
        )

    def solve(
        self,
        target: np.ndarray,
        seed_q: np.ndarray,
        rng: np.random.Generator,
        accept: Callable[[np.ndarray], bool] | None = None,
    ) -> IKSolution:
        """The first of :meth:`solutions`."""
        return next(iter(self.solutions(target, seed_q, rng, accept)))

    def _random_start(
        self, rng: np.random.Generator, accept: Callable[[np.ndarray], bool] | None
    ) -> np.ndarray:
        q = self.group.sample(rng)
        for _ in range(self.settings.seed_draws - 1):
            if accept is None or accept(q):
                break
            q = self.group.sample(rng)
        return q

    def track(
        self, target: np.ndarray, q: np.ndarray, dt: float, posture: np.ndarray | None = None
    ) -> np.ndarray:
        """One velocity-limited differential-IK step of ``dt`` seconds from ``q`` to ``target``."""
        self.configuration.update(self._full(q))
        self.frame.set_target(mink.SE3.from_matrix(target))
        self.posture.set_target(self._full(q if posture is None else posture))
        self._step(dt)
        return self.configuration.q[self.group.qpos].copy()


def _geoms_under(model: mujoco.MjModel, root: str) -> list[int]:
    """Colliding geoms of the bodies in the subtree of body ``root``."""
    top = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root)
    inside = np.zeros(model.nbody, dtype=bool)
    for body in range(model.nbody):  # parents come before children
        inside[body] = body == top or (body > 0 and inside[model.body_parentid[body]])
    return [g for g in range(model.ngeom) if inside[model.geom_bodyid[g]] and model.geom_contype[g]]


def _arm_link_geoms(model: mujoco.MjModel, gripper: GripperSpec) -> list[int]:
    """The arm links' collision geoms (arm_1 to arm_7, not the hand: its flange's subtree)."""
    hand = set(_geoms_under(model, ROBOT + PREFIX + robot.hand_root_body(gripper)))
    return [g for g in _geoms_under(model, ROBOT + "arm_1_link") if g not in hand]


def _obstacle_geoms(model: mujoco.MjModel) -> list[int]:
    """The table and the bin's walls and floor."""
    names = ["table", "bin_floor", "bin_wall_px", "bin_wall_nx", "bin_wall_py", "bin_wall_ny"]
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in names]
    return [g for g in ids if g >= 0]


def _reach_bound(
    model: mujoco.MjModel, group: ArmGroup, site_name: str
) -> tuple[float, tuple[np.ndarray, np.ndarray], float]:
    """(grasp site's distance along arm_7's z, shoulder at torso low/high, arm_1 -> arm_7 reach):
    the distance is the hand's (its flange 0.0766 m out, plus the flange-to-grasp offset)."""
    data = mujoco.MjData(model)
    body = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROBOT + name)  # noqa: E731
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_name)
    shoulders = []
    for torso in (group.lower[0], group.upper[0]):
        q = HOME.copy()
        q[0] = torso
        group.put(data, q)
        mujoco.mj_kinematics(model, data)
        shoulders.append(data.xpos[body("arm_1_link")].copy())
    wrist = data.xpos[body("arm_7_link")]
    wrist_offset = float(np.linalg.norm(data.site_xpos[site] - wrist))
    links = [f"arm_{i}_link" for i in range(2, 8)]
    reach = float(sum(np.linalg.norm(model.body_pos[body(name)]) for name in links))
    return wrist_offset, (shoulders[0], shoulders[1]), reach
