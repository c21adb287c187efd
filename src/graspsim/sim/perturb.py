"""Perturbed worlds: how often a grasp's labels survive a real robot's miss and a real object.

A real robot misses its grasp pose by millimetres, and friction, mass and finger force are never
the simulator's. One concept, in four parts:

- **drawing** (:func:`draw`): world k of a :class:`~graspsim.config.PerturbationConfig` is the
  :class:`Perturbation` drawn by ``numpy.random.default_rng((seed, k))``, whatever the grasp, so
  it is reproducible from (seed, k) alone and every grasp meets the same K worlds;
- **applying and restoring** (:func:`perturbed`): a context manager that scales, in every
  compiled model of a :class:`~graspsim.scene.hand_world.TrialWorld` (fast fidelity: the rigid
  one and the contents one),

  - ``geom_friction`` (all three coefficients) of the object's colliders, the two gripper pads
    and the table. MuJoCo takes the larger friction of two geoms of equal priority, so a
    pad-object contact's coefficient is scaled; the table has priority, so its own friction
    decides object-table contacts, and it is scaled too;
  - the held mass: ``body_mass`` and ``body_inertia`` together (the shape is the same: inertia
    scales with mass) of the object and of its particles, so that the fast rigid model's frozen
    load (:func:`~graspsim.scene.contents.rigid_load`) and the contents model's particles weigh
    the same. The inertial frame (``body_ipos``, ``body_iquat``) stays: MuJoCo's midphase keeps
    a body's bounding volumes in it, and a moved frame loses contacts;
  - the finger actuators' ``actuator_forcerange``: the TIAGo's finger servos saturate at their
    effort limit once they squeeze (``assets/tiago_gripper/gripper.xml``: kp 10 kN/m, 16 N), so
    the limit is the grip force; the gain is left alone;
  - the containers' particle placement (another lattice phase,
    :func:`~graspsim.scene.contents.place_contents` with a seed) wherever particles are
    simulated (a pour's tilt and a serve's carry at fast fidelity, every rollout at reference);
    the fast rigid model's frozen load stays the nominal fill's (its centre of mass would move
    the inertial frame, above);

  then settles the start again in the perturbed models; on exit every array, the fill and the
  settled start are put back exactly. Constants MuJoCo derives at compile time
  (``body_invweight0``, which scales contact softness) are left at the nominal model's;
- **rolling out** (:func:`perturbed_labels`): the grasp, offset in its own frame, labelled in
  each world; a loop over k that a caller may stop early (adaptive K). A perturbed grasp is
  carried out as a robot carries out its miss (:func:`executed_criteria`): the hand approaches
  the perturbed target and a finger that grazes the object shoves it; only an open hand deeper
  than ``deep_collision_m`` in the object or the table is refused, and the shove is not judged;
- **summarising** (:class:`RobustTally`, :class:`RobustRate`): per action, successes of trials,
  the Wilson 95 % interval, and ``valid`` when the rate reaches ``valid_threshold``.

The nominal world's label stays the label; the robust rate is extra.
"""

from __future__ import annotations

import contextlib
import math
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.config import LiftCriteria, PerturbationConfig
from graspsim.frames import matrix_to_pose7, normalize_pose7, pose7_to_matrix
from graspsim.scene import contents as filling
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.kitchen import OBJECT_SPOT
from graspsim.sim.results import LabelResult

# The standard normal quantile of 0.975: a two-sided 95 % interval.
Z_95 = 1.959963984540054


@dataclass(frozen=True)
class Perturbation:
    """One perturbed world: the grasp's miss and the physical scales.

    ``translation_grasp_m`` and ``rotation_grasp_rad`` (a rotation vector) are in the grasp frame
    (+x closing, +z approach): the executed grasp is ``T_object_grasp @ [R(r) | t]``.
    ``contents_seed`` None: the nominal particle placement.
    """

    index: int
    translation_grasp_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_grasp_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction_scale: float = 1.0
    mass_scale: float = 1.0
    finger_force_scale: float = 1.0
    contents_seed: int | None = None

    def offset_grasp(self) -> np.ndarray:
        """4x4 ``T_grasp_executed``: the executed grasp frame in the asked one."""
        offset = np.eye(4)
        offset[:3, :3] = Rotation.from_rotvec(self.rotation_grasp_rad).as_matrix()
        offset[:3, 3] = self.translation_grasp_m
        return offset

    def executed_pose(self, pose_object: np.ndarray) -> np.ndarray:
        """The executed grasp (pose7, object frame) of the asked ``pose_object``."""
        asked = pose7_to_matrix(normalize_pose7(pose_object))
        return matrix_to_pose7(asked @ self.offset_grasp())

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "translation_grasp_m": [round(v, 6) for v in self.translation_grasp_m],
            "rotation_grasp_deg": [round(math.degrees(v), 4) for v in self.rotation_grasp_rad],
            "friction_scale": round(self.friction_scale, 6),
            "mass_scale": round(self.mass_scale, 6),
            "finger_force_scale": round(self.finger_force_scale, 6),
            "contents_seed": self.contents_seed,
        }


def draw(config: PerturbationConfig, k: int) -> Perturbation:
    """World ``k``: drawn by ``default_rng((config.seed, k))``, the grasp playing no part.

    The same variates are drawn whatever the settings (six standard normals, three uniforms, one
    integer), so changing a sigma or a range rescales world k and changes nothing else:
    ``t = sigma_t z[:3]``, ``r = radians(sigma_r) z[3:]``, ``scale = lo + (hi - lo) u``.
    """
    rng = np.random.default_rng((config.seed, k))
    z = rng.standard_normal(6)
    u = rng.uniform(size=3)
    contents_seed = int(rng.integers(0, 2**31 - 1))

    def scaled(bounds: tuple[float, float], unit: float) -> float:
        lo, hi = bounds
        return float(lo + (hi - lo) * unit)

    t = config.translation_sigma_m * z[:3]
    r = math.radians(config.rotation_sigma_deg) * z[3:]
    return Perturbation(
        index=k,
        translation_grasp_m=(float(t[0]), float(t[1]), float(t[2])),
        rotation_grasp_rad=(float(r[0]), float(r[1]), float(r[2])),
        friction_scale=scaled(config.friction_scale, u[0]),
        mass_scale=scaled(config.mass_scale, u[1]),
        finger_force_scale=scaled(config.finger_force_scale, u[2]),
        contents_seed=contents_seed if config.vary_contents else None,
    )


def executed_criteria(criteria: LiftCriteria, config: PerturbationConfig) -> LiftCriteria:
    """The lift criteria of a perturbed grasp, judged as executed: refused as ``collision`` only
    when the open hand is more than ``deep_collision_m`` inside something; the approach may shove
    the object (no ``approach_collision``: physics decides whether it is still held)."""
    return replace(
        criteria,
        collision_depth_m=config.deep_collision_m,
        max_approach_shift_m=math.inf,
        max_approach_rotation_deg=math.inf,
    )


# --------------------------------------------------------------------------- apply and restore

_SAVED_FIELDS = ("geom_friction", "body_mass", "body_inertia", "actuator_forcerange", "qpos0")


def _set_particles_qpos0(model: mujoco.MjModel, bodies: np.ndarray, positions: np.ndarray) -> None:
    """Where ``mj_resetData`` puts each particle: ``OBJECT_SPOT + p`` (object frame ``p``)."""
    for body, point in zip(bodies, positions + OBJECT_SPOT, strict=True):
        joint = model.body_jntadr[body]
        adr = model.jnt_qposadr[joint]
        if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
            model.qpos0[adr : adr + 3] = point
        else:  # three world-axis slides, displacements from the body's rest position
            model.qpos0[adr : adr + 3] = point - model.body_pos[body]


def _apply(world: TrialWorld, p: Perturbation) -> None:
    fill = world.fill
    if fill is not None and p.contents_seed is not None:
        settings, count = world.fill_settings()
        fill = filling.place_contents(world.record, settings, count, seed=p.contents_seed)
    for primary, scene in zip((True, False), world.scenes(), strict=False):
        m = scene.model
        touching = scene.is_object_geom.copy()
        touching[[world.left_pad, world.right_pad, world.table_geom]] = True
        m.geom_friction[touching] *= p.friction_scale
        m.actuator_forcerange[world.finger_actuators] *= p.finger_force_scale
        # The held mass: the object's and its contents' alike, so that the rigid model's frozen
        # load and the contents model's particles stay the same mass. Mass and inertia only:
        # MuJoCo's midphase keeps each body's bounding volumes in its inertial frame, so
        # body_ipos and body_iquat must not move.
        held = np.array([world.object_body, *scene.particle_bodies], dtype=int)
        m.body_mass[held] *= p.mass_scale
        m.body_inertia[held] *= p.mass_scale
        if primary and fill is not world.fill and len(scene.particle_bodies):
            # Particles simulated in the primary model: they start (and settle) where refilled.
            _set_particles_qpos0(m, scene.particle_bodies, fill.positions)
    world.fill = fill  # a separate contents model fills its particles from here
    world.resettle()


@contextlib.contextmanager
def perturbed(world: TrialWorld, p: Perturbation) -> Iterator[TrialWorld]:
    """``world`` as perturbation ``p`` makes it (module docstring), restored exactly on exit."""
    saved = [
        {name: getattr(s.model, name).copy() for name in _SAVED_FIELDS} for s in world.scenes()
    ]
    fill, start = world.fill, world.start()
    try:
        _apply(world, p)
        yield world
    finally:
        for scene, arrays in zip(world.scenes(), saved, strict=True):
            for name, values in arrays.items():
                getattr(scene.model, name)[...] = values
        world.fill = fill
        world.restore_start(start)
        world.set_state(world.start_state)


def perturbed_labels(
    world: TrialWorld,
    pose_object: np.ndarray,
    actions: Sequence[str],
    config: PerturbationConfig,
    indices: Sequence[int] | None = None,
) -> Iterator[tuple[Perturbation, LabelResult]]:
    """The labels of ``pose_object`` (pose7, object frame) in perturbed worlds ``indices``
    (default ``range(config.trials)``), one world at a time. The world is restored before each
    result is yielded, so a caller may stop early (adaptive K) and leave it nominal."""
    from graspsim.sim.label import label_in_world

    criteria = executed_criteria(world.config.lift, config)
    for k in range(config.trials) if indices is None else indices:
        p = draw(config, k)
        with perturbed(world, p):
            result = label_in_world(
                world, p.executed_pose(pose_object), actions, lift_criteria=criteria
            )
        yield p, result


# --------------------------------------------------------------------------- summary


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a binomial rate ``p = s / n``:

    ``(p + z^2 / 2n  -/+  z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)``,

    which, unlike ``p -/+ z sqrt(p (1 - p) / n)``, stays inside [0, 1] and is not empty at 0 or
    n successes (8 of 8: [0.68, 1]). ``(0, 1)`` for no trials.
    """
    if trials <= 0:
        return 0.0, 1.0
    n, p = float(trials), successes / trials
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    scale = 1 + z * z / n
    return max(0.0, (centre - half) / scale), min(1.0, (centre + half) / scale)


@dataclass(frozen=True)
class RobustRate:
    """One action's outcome over perturbed worlds: ``successes`` of ``trials``; ``valid`` when
    the rate is at least ``threshold``; ``reasons``: how often each reason came."""

    trials: int
    successes: int
    threshold: float
    reasons: dict[str, int] = field(default_factory=dict)

    @property
    def rate(self) -> float:
        return self.successes / self.trials if self.trials else math.nan

    @property
    def valid(self) -> bool:
        return self.trials > 0 and self.rate >= self.threshold

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.trials)

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.interval
        return {
            "trials": self.trials,
            "successes": self.successes,
            "rate": round(self.rate, 4),
            "valid": self.valid,
            "interval": [round(lo, 4), round(hi, 4)],
            "reasons": dict(self.reasons),
        }


class RobustTally:
    """Outcomes per action (``lift`` first) as perturbed worlds come in, and their rates."""

    def __init__(self, threshold: float) -> None:
        self.threshold = threshold
        self.outcomes: dict[str, list[bool]] = {}
        self.reasons: dict[str, Counter[str]] = {}
        self.perturbations: list[Perturbation] = []

    def add(self, perturbation: Perturbation, labels: LabelResult) -> None:
        self.perturbations.append(perturbation)
        for action, verdict in labels.verdicts().items():
            self.outcomes.setdefault(action, []).append(verdict.valid)
            self.reasons.setdefault(action, Counter())[verdict.reason] += 1

    def rate(self, action: str) -> RobustRate:
        outcomes = self.outcomes.get(action, [])
        reasons = dict(self.reasons.get(action, Counter()).most_common())
        return RobustRate(len(outcomes), sum(outcomes), self.threshold, reasons)

    def rates(self) -> dict[str, RobustRate]:
        return {action: self.rate(action) for action in self.outcomes}


def robust_labels(
    world: TrialWorld, pose_object: np.ndarray, actions: Sequence[str], config: PerturbationConfig
) -> RobustTally:
    """``pose_object`` labelled in the ``config.trials`` perturbed worlds, tallied."""
    tally = RobustTally(config.valid_threshold)
    for perturbation, labels in perturbed_labels(world, pose_object, actions, config):
        tally.add(perturbation, labels)
    return tally


__all__ = [
    "Perturbation",
    "RobustRate",
    "RobustTally",
    "draw",
    "executed_criteria",
    "perturbed",
    "perturbed_labels",
    "robust_labels",
    "wilson_interval",
]
