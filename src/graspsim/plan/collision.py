"""Is a configuration of the arm free of contact? MuJoCo's collision check on a scratch copy.

The checker holds its own copy of the arm world's model and one scratch ``MjData``; a check puts
the group at ``q`` (the object and everything else where the settled start state has them, the
fingers open), runs ``mj_kinematics`` and ``mj_collision``, and reads the contacts. The world's
own ``MjData`` is never touched, so planning can run between physics ticks.

Only contacts that involve the robot matter, so the copy's collision bits are rewritten once:
robot geoms ``contype 1, conaffinity 3``, scene geoms ``contype 2, conaffinity 0``, particles
``0, 0``. MuJoCo collides two geoms when ``contype_a & conaffinity_b`` or the reverse is
non-zero, so robot-robot and robot-scene pairs are generated and scene-scene pairs (the object
resting on the table) are not: a check costs only what the robot adds. The robot's own
exclusions (parent-child links, the fingers) still apply.

A configuration is in collision when any generated contact has ``dist < -tolerance_m``
(penetration; 0 by default), or when a torso or arm link comes within ``arm_clearance_m`` of
the scene (their geoms carry that margin in the copy, so MuJoCo reports such near contacts):
the servos lag their targets (by millimetres, with the feed-forward of
:mod:`graspsim.plan.rollout`), and a forearm planned a millimetre above the table touched it.
The hand needs no clearance from the table (a low pre-grasp has the pads 5 mm over it), but
away from the grasp (``allow_pads=False``: the transit, the pre-grasp) the whole robot keeps
``object_clearance_m`` from the object: a transit planned past a can with a millimetre to
spare knocked it over in physics.

At a grasp goal the object is an obstacle except for the pads:
``allow_pads=True`` ignores pad-object contacts, which a grasp with the pads at the surface
makes by design. ``arm_only=True`` counts only contacts of a torso or arm link (the hand's own
contacts belong to the action's criteria) and ignores the object (it is in the hand).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from graspsim.plan.arm import ArmGroup
from graspsim.scene.arm_world import ArmWorld

ROBOT_BITS = (1, 3)
SCENE_BITS = (2, 0)


@dataclass(frozen=True)
class Contact:
    """A contact between two named geoms; ``dist < 0`` is penetration (m)."""

    geom1: str
    geom2: str
    dist: float


class CollisionChecker:
    """Contact queries for configurations of the arm group in one arm world."""

    def __init__(
        self,
        world: ArmWorld,
        tolerance_m: float = 0.0,
        arm_clearance_m: float = 0.005,
        object_clearance_m: float = 0.005,
    ) -> None:
        self.world = world
        model = copy.copy(world.model)
        robot, particles = world.is_robot_geom, world.is_particle_geom
        solid = (model.geom_contype > 0) | (model.geom_conaffinity > 0)
        scene = solid & ~robot & ~particles
        model.geom_contype[robot], model.geom_conaffinity[robot] = ROBOT_BITS
        model.geom_contype[scene], model.geom_conaffinity[scene] = SCENE_BITS
        model.geom_contype[particles] = model.geom_conaffinity[particles] = 0
        model.geom_margin[robot] = object_clearance_m
        model.geom_margin[world.is_arm_geom] = max(arm_clearance_m, object_clearance_m)
        self.model = model
        self.data = mujoco.MjData(model)
        self.group = ArmGroup.of(model)
        self.tolerance_m = tolerance_m
        self.arm_clearance_m = arm_clearance_m
        self.object_clearance_m = object_clearance_m
        self.checks = 0
        mujoco.mj_setState(model, self.data, world.start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        self.data.qpos[world.finger_qpos] = world.gripper.open_ctrl
        self._is_arm = world.is_arm_geom
        self._is_robot = world.is_robot_geom
        self._is_object = world.is_object_geom
        self._is_pad = np.zeros(model.ngeom, dtype=bool)
        self._is_pad[[world.left_pad, world.right_pad]] = True

    def _collide(self, q: np.ndarray) -> int:
        self.group.put(self.data, q)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_collision(self.model, self.data)
        self.checks += 1
        return self.data.ncon

    def _hits(
        self, n: int, allow_pads: bool, arm_only: bool, clearance: float | None
    ) -> np.ndarray:
        """Indices of the contacts (of ``n``) that count as collisions."""
        contact = self.data.contact
        g1, g2 = contact.geom1[:n], contact.geom2[:n]
        dist = contact.dist[:n]
        arm_scene = (self._is_arm[g1] & ~self._is_robot[g2]) | (
            self._is_arm[g2] & ~self._is_robot[g1]
        )
        clearance = (
            self.arm_clearance_m if clearance is None else min(clearance, self.arm_clearance_m)
        )
        counts = (dist < -self.tolerance_m) | (arm_scene & (dist < clearance))
        if not allow_pads:  # away from the grasp, the whole robot keeps off the object
            robot_object = (self._is_robot[g1] & self._is_object[g2]) | (
                self._is_robot[g2] & self._is_object[g1]
            )
            counts |= robot_object & (dist < self.object_clearance_m)
        else:
            pad_object = (self._is_pad[g1] & self._is_object[g2]) | (
                self._is_pad[g2] & self._is_object[g1]
            )
            counts &= ~pad_object
        if arm_only:
            counts &= self._is_arm[g1] | self._is_arm[g2]
            counts &= ~(self._is_object[g1] | self._is_object[g2])
        return np.flatnonzero(counts)

    def is_free(
        self,
        q: np.ndarray,
        *,
        allow_pads: bool = False,
        arm_only: bool = False,
        arm_clearance_m: float | None = None,
    ) -> bool:
        """True when no counted contact exists at ``q`` (see the module docstring);
        ``arm_clearance_m`` narrows the arm's clearance for this check (not widens it)."""
        n = self._collide(q)
        return n == 0 or len(self._hits(n, allow_pads, arm_only, arm_clearance_m)) == 0

    def contacts(
        self, q: np.ndarray, *, allow_pads: bool = False, arm_only: bool = False
    ) -> list[Contact]:
        """The counted contacts at ``q``, by geom name (for reports and tests)."""
        n = self._collide(q)
        contact = self.data.contact
        return [
            Contact(
                self.model.geom(contact.geom1[i]).name,
                self.model.geom(contact.geom2[i]).name,
                float(contact.dist[i]),
            )
            for i in self._hits(n, allow_pads, arm_only, None)
        ]

    def segment_is_free(self, a: np.ndarray, b: np.ndarray, step_rad: float, **kwargs) -> bool:
        """Every configuration on the straight joint-space segment ``a -> b``, at most
        ``step_rad`` apart (max-norm), is free (both ends included)."""
        count = max(1, int(np.ceil(np.max(np.abs(b - a)) / step_rad)))
        return all(self.is_free(a + (b - a) * s, **kwargs) for s in np.linspace(0, 1, count + 1))
