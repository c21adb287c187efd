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
  each world; a loop over k that a caller may stop early. A perturbed grasp is carried out as a
  robot carries out its miss (:func:`executed_criteria`): the hand approaches the perturbed
  target and a finger that grazes the object shoves it; only an open hand deeper than
  ``deep_collision_m`` in the object or the table is refused, and the shove is not judged;
- **stopping** (:class:`StoppingRule`, :func:`robust_labels`): adaptive K. Worlds are rolled
  out in order k = 0, 1, ...; after each, every action whose verdict over all K the rule has
  decided is rolled out no further, the next world is simulated for the actions still open (its
  approach, close and lift serve them all) and the worlds stop once none is open;
- **summarising** (:class:`RobustTally`, :class:`RobustRate`): per action, successes of the
  worlds it was rolled out in, the Wilson 95 % interval, and ``valid`` when the rate reaches
  ``valid_threshold`` (which is the rule's decision, :class:`StoppingRule`).

The nominal world's label stays the label; the robust rate is extra.
"""

from __future__ import annotations

import contextlib
import math
from collections import Counter
from collections.abc import Callable, Collection, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.config import LiftCriteria, PerturbationConfig
from graspsim.frames import matrix_to_pose7, normalize_pose7, pose7_to_matrix
from graspsim.scene import contents as filling
from graspsim.scene.hand_world import TrialWorld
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


def _set_particles_qpos0(
    model: mujoco.MjModel, bodies: np.ndarray, positions: np.ndarray, spawn: np.ndarray
) -> None:
    """Where ``mj_resetData`` puts each particle: ``spawn + p`` (object frame ``p``; ``spawn``
    the object frame's origin before settling, the staging's spot)."""
    for body, point in zip(bodies, positions + spawn, strict=True):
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
            _set_particles_qpos0(m, scene.particle_bodies, fill.positions, world.spawn_position)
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
    on_tick: Callable[[TrialWorld], None] | None = None,
) -> Iterator[tuple[Perturbation, LabelResult]]:
    """The labels of ``pose_object`` (pose7, object frame) in perturbed worlds ``indices``
    (default ``range(config.trials)``), one world at a time. The world is restored before each
    result is yielded, so a caller may stop early (adaptive K) and leave it nominal.
    ``on_tick``: called after every control tick of every rollout (to film them)."""
    from graspsim.sim.label import label_in_world

    criteria = executed_criteria(world.config.lift, config)
    for k in range(config.trials) if indices is None else indices:
        p = draw(config, k)
        with perturbed(world, p):
            result = label_in_world(
                world, p.executed_pose(pose_object), actions, on_tick, lift_criteria=criteria
            )
        yield p, result


# --------------------------------------------------------------------------- stopping


@dataclass(frozen=True)
class StoppingRule:
    """When one action's robust verdict over ``trials`` (K) worlds is decided, after ``n`` of
    them were rolled out with ``s`` successes (:meth:`verdict`), the nominal world's verdict
    known or not.

    Over all K worlds the verdict is ``S_K / K >= threshold``, that is ``S_K >= need``, ``need``
    the least integer with ``need / K >= threshold`` (:attr:`need`, the very float comparison
    :attr:`RobustRate.valid` makes). After n worlds ``S_K`` lies in ``[s, s + K - n]``, so:

    1. **exact** (curtailment): valid once ``s >= need``, invalid once ``s + K - n < need``:
       no outcome of the worlds left can change it. At threshold 0.8 and K = 8 (need 7) this
       stops an invalid action at its second failure but a valid one only at its seventh
       success: alone it saves little where most labels are valid;
    2. **agreement**: once the n perturbed worlds all agree (``s = n`` or ``s = 0``) and they,
       with the nominal world if its verdict is known and the same, number at least
       ``min_trials``: their verdict. The nominal world costs nothing more (it was simulated for
       the label) and is the world a perturbation is drawn about, so with the default
       ``min_trials`` 2 one perturbed world that agrees with it decides, and one that does not
       leaves the action to two perturbed worlds that agree, or to rule 1. Not exact: an action
       of success rate p over the perturbed worlds is decided wrongly when its first
       ``m = min_trials - 1`` worlds (nominal valid) pass and ``Bin(K - m, 1 - p) > K - need``
       of the rest fail, with probability ``p^m P(Bin(K - m, 1 - p) > K - need)``; at K = 8,
       need 7, m = 1: 0.0020 for p = 0.99, 0.042 for 0.95, 0.135 for 0.9, 0.34 for 0.8
       (without the nominal, m = 2: 0.0014, 0.030, 0.093, 0.22). Nominal invalid: wrong when
       world 0 fails and all 7 others pass, ``(1 - p) p^7`` (at most 0.049, p = 7/8), or, as
       without the nominal, when worlds 0 and 1 pass and two of the rest fail. Only actions
       near the threshold risk it (``graspsim bench --section robust`` measures how
       many: ``robust_full_k_agreement``); a perturbed world that disagrees with the others
       rules agreement out for good and rule 1 alone goes on: borderline actions get all K.
       Measured on 96 labels (docs/benchmarks.md, *Robust labels: adaptive K*): cost 2.19
       nominal labels' steps against 3.16 with two perturbed worlds and no nominal vote, the
       same 93 of 96 verdicts as all K (the three others at the threshold, which only rule 1
       alone, at 7.5x, gets right).

    Either way the decided verdict is the rate's over the perturbed worlds rolled out: rule 1's
    valid has ``s / n >= s / K >= need / K >= threshold``, its invalid
    ``s / n <= (s + K - n) / K <= (need - 1) / K < threshold``, and agreement's rate is 1 or 0.

    The Wilson interval (:func:`wilson_interval`) would decide no better: after n successes of n
    its lower bound is ``n / (n + z^2)``, above 0.8 only from n = 16 (``4 z^2 = 15.4``), so at
    K = 8 it never decides valid, and it excludes 0.8 from above only where rule 1 has decided
    (1 of 3: upper bound 0.79). ``min_trials > K``: rule 1 alone, so adaptive K always agrees
    with all K. ``adaptive`` False: undecided until all K worlds are in.
    """

    trials: int
    threshold: float
    min_trials: int = 2
    adaptive: bool = True

    @classmethod
    def of(cls, config: PerturbationConfig) -> StoppingRule:
        return cls(config.trials, config.valid_threshold, config.min_trials, config.adaptive)

    @property
    def need(self) -> int:
        """The least successes of K that make the action valid (K + 1: none can)."""
        k = self.trials
        return next((s for s in range(k + 1) if k and s / k >= self.threshold), k + 1)

    def verdict(self, successes: int, trials: int, nominal: bool | None = None) -> bool | None:
        """The decided verdict after ``successes`` of ``trials`` perturbed worlds (``nominal``:
        the nominal world's verdict, None: not known), None while open."""
        if trials <= 0:
            return None  # a rate needs one perturbed world at least, whatever the threshold
        if trials >= self.trials:
            return successes >= self.need
        if not self.adaptive:
            return None
        if successes >= self.need:
            return True
        if successes + self.trials - trials < self.need:
            return False
        if successes in (0, trials):
            unanimous = successes == trials
            if trials + (nominal is not None and bool(nominal) == unanimous) >= self.min_trials:
                return unanimous
        return None

    def rolled_out(self, outcomes: Sequence[bool], nominal: bool | None = None) -> int:
        """How many of ``outcomes`` (worlds 0, 1, ... in order) the rule rolls out."""
        successes = 0
        for n, success in enumerate(outcomes, start=1):
            successes += bool(success)
            if self.verdict(successes, n, nominal) is not None:
                return n
        return len(outcomes)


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
    """One action's outcome over perturbed worlds: ``successes`` of the ``trials`` worlds it was
    rolled out in (of ``max_trials`` asked; 0: ``trials``); ``valid`` when the rate is at least
    ``threshold``; ``reasons``: how often each reason came."""

    trials: int
    successes: int
    threshold: float
    reasons: dict[str, int] = field(default_factory=dict)
    max_trials: int = 0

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
            "max_trials": self.max_trials or self.trials,
            "successes": self.successes,
            "rate": round(self.rate, 4),
            "valid": self.valid,
            "interval": [round(lo, 4), round(hi, 4)],
            "reasons": dict(self.reasons),
        }


class RobustTally:
    """Outcomes per action (``lift`` first) as perturbed worlds come in, and their rates.

    ``worlds[action]``: the indices k of the worlds the action was rolled out in (in order),
    ``outcomes[action]`` their verdicts; ``perturbations``: every world simulated for any
    action; ``simulated_steps``: the physics steps of those worlds, settling included."""

    def __init__(self, threshold: float, max_trials: int = 0) -> None:
        self.threshold = threshold
        self.max_trials = max_trials
        self.outcomes: dict[str, list[bool]] = {}
        self.worlds: dict[str, list[int]] = {}
        self.reasons: dict[str, Counter[str]] = {}
        self.perturbations: list[Perturbation] = []
        self.simulated_steps = 0

    def add(
        self,
        perturbation: Perturbation,
        labels: LabelResult,
        actions: Collection[str] | None = None,
        steps: int = 0,
    ) -> None:
        """World ``perturbation``'s ``labels`` of ``actions`` (default: every one), ``steps``
        physics steps simulating it."""
        self.perturbations.append(perturbation)
        self.simulated_steps += steps
        for action, verdict in labels.verdicts().items():
            if actions is not None and action not in actions:
                continue
            self.outcomes.setdefault(action, []).append(verdict.valid)
            self.worlds.setdefault(action, []).append(perturbation.index)
            self.reasons.setdefault(action, Counter())[verdict.reason] += 1

    def count(self, action: str) -> tuple[int, int]:
        """``(successes, trials)`` of ``action`` so far."""
        outcomes = self.outcomes.get(action, [])
        return sum(outcomes), len(outcomes)

    def rate(self, action: str) -> RobustRate:
        successes, trials = self.count(action)
        reasons = dict(self.reasons.get(action, Counter()).most_common())
        return RobustRate(trials, successes, self.threshold, reasons, self.max_trials)

    def rates(self) -> dict[str, RobustRate]:
        return {action: self.rate(action) for action in self.outcomes}


def settle_steps(world: TrialWorld) -> int:
    """The physics steps of settling a perturbed world's start (:meth:`TrialWorld.resettle`:
    ``trial.object_settle_s`` of the primary model's timestep)."""
    timestep = world.scenes()[0].model.opt.timestep
    return int(round(world.config.trial.object_settle_s / timestep))


def robust_labels(
    world: TrialWorld,
    pose_object: np.ndarray,
    actions: Sequence[str],
    config: PerturbationConfig,
    nominal: LabelResult | None = None,
    on_tick: Callable[[TrialWorld], None] | None = None,
    on_world: Callable[[Perturbation, LabelResult], None] | None = None,
) -> RobustTally:
    """``pose_object`` labelled in up to ``config.trials`` perturbed worlds, tallied: world k is
    rolled out for the labels (``lift`` and ``actions``) :class:`StoppingRule` has not decided
    after worlds 0 .. k-1 (``nominal``: the grasp's nominal labels, a vote in the rule's
    agreement), and the worlds stop once every label is decided (all K without
    ``config.adaptive``). The lift of world k is simulated whenever any label is open (every
    action starts from it) but is counted for ``lift`` only while ``lift`` is open, so that each
    label's record ends where the rule decided it. ``on_tick`` is called after every control
    tick of every rollout, ``on_world`` with each world's perturbation and labels (to film and
    caption them)."""
    rule = StoppingRule.of(config)
    tally = RobustTally(config.valid_threshold, config.trials)
    labels = ["lift", *(a for a in actions if a != "lift")]
    known = {} if nominal is None else {a: v.valid for a, v in nominal.verdicts().items()}
    settling = settle_steps(world)
    for k in range(config.trials):
        open_ = [a for a in labels if rule.verdict(*tally.count(a), known.get(a)) is None]
        if not open_:
            break
        rollouts = [a for a in open_ if a != "lift"]
        worlds = perturbed_labels(world, pose_object, rollouts, config, [k], on_tick)
        for perturbation, result in worlds:
            tally.add(perturbation, result, open_, settling + result.simulated_steps)
            if on_world is not None:
                on_world(perturbation, result)
    return tally


__all__ = [
    "Perturbation",
    "RobustRate",
    "RobustTally",
    "StoppingRule",
    "draw",
    "executed_criteria",
    "perturbed",
    "perturbed_labels",
    "robust_labels",
    "settle_steps",
    "wilson_interval",
]
