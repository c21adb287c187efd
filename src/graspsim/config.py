"""Every physics setting and threshold of graspsim, in typed objects.

A config is plain data: it serialises to a dict (and so to JSON or an HDF5 attribute) and back,
so a dataset records exactly the settings that produced its labels.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, is_dataclass
from typing import Any

from graspsim.errors import InputError


@dataclass(frozen=True)
class PhysicsConfig:
    """MuJoCo options and contact parameters that held grasps: with them a 0.2 kg cylinder slipped
    0.6 mm over a 10 cm lift and friction behaved as Coulomb predicts; MuJoCo's defaults (Euler,
    pyramidal cone, solref 0.02) dropped a 2 cm off-centre grasp that these held."""

    timestep: float = 0.002
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    impratio: float = 10.0
    friction: tuple[float, float, float] = (0.8, 0.01, 0.0001)
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    condim: int = 4
    table_friction: tuple[float, float, float] = (0.4, 0.005, 0.0001)


@dataclass(frozen=True)
class DecompositionConfig:
    """CoACD parameters. Part of the cache key: change one and hulls are recomputed."""

    threshold: float = 0.05
    max_convex_hull: int = 32
    preprocess_resolution: int = 50
    resolution: int = 2000
    mcts_nodes: int = 20
    mcts_iterations: int = 150
    mcts_max_depth: int = 3
    seed: int = 0


@dataclass(frozen=True)
class ImportConfig:
    """Limits and repair settings of ``graspsim objects add``."""

    max_extent_m: float = 2.0
    min_extent_m: float = 0.01
    # Voxel remesh (the ACRONYM route) when pymeshfix cannot close a mesh: cells per longest side.
    voxel_resolution: int = 128
    wall_m: float = 0.003
    default_density_kg_m3: float = 700.0


@dataclass(frozen=True)
class SamplerConfig:
    """Grasp candidate sampling (both samplers)."""

    friction_mu: float = 0.5
    # The widest contact pair: the hand's opening less this, leaving the pads room to close onto.
    width_clearance_m: float = 0.005
    min_width_m: float = 0.002
    approaches_per_pair: int = 8
    # Contacts reach out along the pads to this short of their ends (at most half the pads'
    # half-length: sampling.antipodal.contact_depth_range).
    depth_margin_m: float = 0.010
    approach_distance_m: float = 0.10  # the last approach segment checked for collisions
    approach_checks: int = 5
    uniform_margin_m: float = 0.03
    collision_depth_m: float = 0.0  # any overlap of the open gripper rejects a candidate


@dataclass(frozen=True)
class ContentsConfig:
    """Particles that fill containers (see :mod:`graspsim.scene.contents`)."""

    count: int = 32
    radius_fraction: float = 0.3  # of the opening's inner radius
    min_radius_m: float = 0.0025
    max_radius_m: float = 0.006
    gap_m: float = 0.0005
    density_kg_m3: float = 1000.0


@dataclass(frozen=True)
class TrialConfig:
    """The scripted lift trial: open-loop targets at ``control_period_steps`` x timestep."""

    control_period_steps: int = 5  # 100 Hz targets at dt 0.002, as a real arm controller
    contact_check_ticks: int = 2  # read penetration and table contacts every 2nd tick
    pregrasp_distance_m: float = 0.10
    approach_duration_s: float = 0.45
    settle_duration_s: float = 0.05
    close_duration_s: float = 0.5
    lift_height_m: float = 0.10
    lift_duration_s: float = 0.5
    hold_duration_s: float = 0.1
    tug_accel_m_s2: float = 9.81  # about 1 g, as the physics checks of ACRONYM and GraspGen
    tug_duration_s: float = 0.2
    tug_axes: tuple[str, ...] = ("+x", "-x", "+y", "-y", "+z")
    object_settle_s: float = 0.4


@dataclass(frozen=True)
class LiftCriteria:
    """When a lift is valid; every threshold in one place."""

    max_slip_m: float = 0.01
    max_rotation_deg: float = 15.0
    max_approach_shift_m: float = 0.005
    max_approach_rotation_deg: float = 5.0
    collision_depth_m: float = 0.001  # penetration of the open gripper at the grasp pose
    min_width_m: float = 0.001  # fingers closed to less than this held nothing
    lost_distance_m: float = 0.03  # object this far from where it was held: stop early


@dataclass(frozen=True)
class ActionConfig:
    """Scripted action rollouts and their physical criteria (see :mod:`graspsim.sim.actions`)."""

    # pour: the mouth's lip is brought over the glass, then the object is tipped about it
    # (sim/actions/pour.py). The tilt follows ``pour_profile``: (seconds, degrees) knots,
    # linear between them (a steady 60 deg/s while the contents leave, so that they leave as a
    # stream, not a gulp), smoothed over ``pour_profile_smoothing_s`` so it starts and ends at rest.
    pour_profile: tuple[tuple[float, float], ...] = (
        (0.0, 0.0), (0.5, 40.0), (2.2, 142.0), (2.6, 180.0),
    )  # fmt: skip
    pour_profile_smoothing_s: float = 0.2
    # At full tilt the last of the contents is shaken out, as a person shakes a can: the hand
    # moves ``pour_shakes`` times there and back by ``pour_shake_m`` along the stream's
    # direction, ``pour_shake_s`` each way (what rests on a flat lid beside the mouth falls).
    pour_shakes: int = 3
    pour_shake_m: float = 0.015
    pour_shake_s: float = 0.2
    pour_pause_s: float = 1.0
    pour_lip_from_centre_m: float = 0.012  # the lip, this far short of the glass's axis
    pour_height_above_rim_m: float = 0.02  # the lip at least this far above the glass rim
    pour_glass_clearance_m: float = 0.01  # held object and hand: this far clear of the glass
    pour_lip_descent_m_per_deg: float = 0.002  # the lip sinks at most this fast with the tilt
    pour_stream_from_deg: float = 45.0  # from this tilt on the hand must keep out of the stream
    pour_stream_radius_m: float = 0.015  # the stream's column, just ahead of the lip
    pour_min_fraction: float = 0.5  # of the contents must end in the glass
    pour_max_spilled_fraction: float = 0.2  # of the contents may end elsewhere (table, hand)
    mouth_inset_m: float = 0.002  # the mouth's cylinder: inner radius less this
    clearance_height_m: float = 0.10
    aim_check_deg: float = 120.0  # tilt at which the palm must stand above the mouth
    aim_tie_m: float = 0.005  # palm heights of the two senses this close: the mouth leads
    pour_rim_clearance_m: float = 0.03  # the lowest point rises this far above the glass rim
    off_centre_mouth_fraction: float = 0.5  # of the inner radius: a can's mouth tips first
    vertical_closing_sin: float = 0.3  # closing axis this near vertical: tip about world x

    @property
    def pour_tilt_deg(self) -> float:
        """The most the pour tips the object: the profile's last knot."""
        return float(self.pour_profile[-1][1])

    # push / pull
    slide_distance_m: float = 0.15
    slide_duration_s: float = 1.5
    slide_press_m: float = 0.0  # set down to touching: the weight alone presses on the table
    vertical_approach_deg: float = 30.0  # approaches this close to vertical push along +x
    max_tracking_error_m: float = 0.02
    min_travel_fraction: float = 0.8
    max_tilt_deg: float = 15.0
    min_table_contact_fraction: float = 0.9
    table_contact_tolerance_m: float = 0.002  # lowest point this close to the table: touching
    set_down_speed_m_s: float = 0.2  # lowering a held object onto the table (slides, serve)
    # serve
    serve_offset_m: tuple[float, float] = (0.30, 0.0)
    serve_rise_m: float = 0.10
    serve_carry_s: float = 1.5
    serve_max_spilled: int = 0
    serve_max_target_error_m: float = 0.03
    serve_max_tilt_deg: float = 10.0
    serve_max_drag_m: float = 0.01
    serve_set_down_gap_m: float = 0.001  # lowered until its lowest point is this far above
    serve_release_s: float = 0.4  # fingers opening before the hand withdraws
    serve_withdraw_speed_m_s: float = 0.2  # slower than a carry: the hand leaves a free object
    withdraw_distance_m: float = 0.10
    # clean
    clean_clearance_m: float = 0.05
    release_wait_s: float = 1.0
    # shared
    move_speed_m_s: float = 0.35
    turn_speed_rad_s: float = 0.6  # mean turn rate about the vertical of a carry (pour's)
    min_move_s: float = 0.3  # the shortest scripted move, however short the distance
    settle_s: float = 0.3


@dataclass(frozen=True)
class FastConfig:
    """What the ``fast`` fidelity simulates less of (see :mod:`graspsim.scene.hand_world`)."""

    particle_joints: str = "slide"  # 3 dofs a particle: a frictionless sphere never spins
    # Fewer, larger particles of the same total volume (None: as many as the reference).
    particle_count: int | None = 16
    # MuJoCo's maxhullvert on the object's hulls, in the contents model and in the rigid one.
    max_hull_vertices: int | None = 16
    rigid_max_hull_vertices: int | None = 16
    multiccd: bool = True  # several contact points per convex pair (MuJoCo's default)
    rest_speed_m_s: float = 0.02  # particles slower than this are at rest
    # Contents whose surface would reach the rim at a smaller tilt (a pan's, a shallow bowl's)
    # slosh and spill while the object is held: they are simulated throughout, as at reference.
    loose_spill_tilt_deg: float = 30.0


@dataclass(frozen=True)
class PerturbationConfig:
    """Perturbed worlds: how far a real robot's execution and the real object may be from the
    simulated ones (see :mod:`graspsim.sim.perturb`, ``graspsim trial --perturb K``).

    World k of ``trials`` is drawn by ``numpy.random.default_rng((seed, k))``, whatever the
    grasp: the grasp frame is offset by ``t ~ N(0, translation_sigma_m^2 I3)`` and turned by the
    rotation vector ``r ~ N(0, (rotation_sigma_deg)^2 I3)`` (both in the grasp frame); friction
    (object colliders, gripper pads, table), the object's mass (and its inertia with it) and
    the finger force are scaled by factors drawn uniformly from their ``(lo, hi)``; and, if
    ``vary_contents``, a container's particles are filled on a lattice shifted by its own seed.

    A perturbed grasp is executed as a robot executes its miss: the hand approaches the perturbed
    target and may shove the object; only a start pose whose open hand is more than
    ``deep_collision_m`` inside the object or the table is refused (``collision``), and the
    approach's shove is not judged (no ``approach_collision``). An action is robustly valid when
    its success rate over the worlds is at least ``valid_threshold``. ``trials`` 0: none.

    ``adaptive``: stop rolling out an action once :class:`~graspsim.sim.perturb.StoppingRule`
    decides its verdict (exactly, when no outcome of the remaining worlds could change it, or,
    after ``min_trials`` worlds, when they all agree); worlds stop once every action is decided,
    so only borderline grasps get all ``trials``. False: every action in all ``trials`` worlds.
    """

    trials: int = 0  # K perturbed worlds per grasp (0: none)
    seed: int = 0
    translation_sigma_m: float = 0.002  # per axis of the grasp frame
    rotation_sigma_deg: float = 2.0  # per axis of the grasp frame
    friction_scale: tuple[float, float] = (0.7, 1.3)
    mass_scale: tuple[float, float] = (0.8, 1.2)
    finger_force_scale: tuple[float, float] = (0.9, 1.1)
    vary_contents: bool = True
    deep_collision_m: float = 0.005  # an open hand deeper than this in something is refused
    valid_threshold: float = 0.8  # robustly valid: success rate >= this
    adaptive: bool = True  # stop an action's worlds once its verdict is decided
    min_trials: int = 2  # worlds that must agree before agreement alone decides (adaptive)

    def __post_init__(self) -> None:
        if self.trials < 0:
            raise InputError(f"perturbation.trials must be >= 0, got {self.trials}")
        if self.seed < 0:
            raise InputError(f"perturbation.seed must be >= 0, got {self.seed}")
        if self.min_trials < 1:
            raise InputError(f"perturbation.min_trials must be >= 1, got {self.min_trials}")
        for name in ("translation_sigma_m", "rotation_sigma_deg", "deep_collision_m"):
            value = getattr(self, name)
            if not value >= 0.0:  # NaN fails too
                raise InputError(f"perturbation.{name} must be >= 0, got {value}")
        for name in ("friction_scale", "mass_scale", "finger_force_scale"):
            lo, hi = getattr(self, name)
            if not 0.0 < lo <= hi:
                raise InputError(f"perturbation.{name} must be 0 < lo <= hi, got {(lo, hi)}")
        if not 0.0 <= self.valid_threshold <= 1.0:
            raise InputError(
                f"perturbation.valid_threshold must be in [0, 1], got {self.valid_threshold}"
            )


STAGING_SPOTS = ("centre", "edge", "auto")


@dataclass(frozen=True)
class StagingConfig:
    """Where the object stands on the table when a trial starts (:mod:`graspsim.scene.staging`).

    ``centre``: the table's centre. ``edge``: at the table's near edge (the robot's side, -x),
    its -x extreme ``overhang_m`` beyond the edge, as a person slides a plate to the edge to
    pinch its rim where it overhangs. ``auto``: the edge for an object whose centre allows no
    collision-free grasp (``probe_candidates`` sampled candidates, none clear), else the centre;
    it is resolved once per object (:func:`graspsim.sampling.staging.resolve_staging`) before a
    world is built, and the dataset records what it resolved to.
    """

    spot: str = "centre"
    overhang_m: float = 0.06
    probe_candidates: int = 256

    def __post_init__(self) -> None:
        if self.spot not in STAGING_SPOTS:
            raise InputError(
                f"unknown staging {self.spot!r} (choose from {', '.join(STAGING_SPOTS)})"
            )
        if not 0.0 < self.overhang_m < 1.0:  # NaN fails too
            raise InputError(f"the overhang must be in (0, 1) m, got {self.overhang_m}")
        if self.probe_candidates < 1:
            raise InputError(f"staging.probe_candidates must be >= 1, got {self.probe_candidates}")


FIDELITIES = ("fast", "reference")


@dataclass(frozen=True)
class Config:
    # "reference": every rollout at full fidelity; "fast": the same physics, simulated less
    # (see docs/benchmarks.md for how often the two agree).
    fidelity: str = "fast"
    fast: FastConfig = field(default_factory=FastConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    decomposition: DecompositionConfig = field(default_factory=DecompositionConfig)
    mesh_import: ImportConfig = field(default_factory=ImportConfig)
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    contents: ContentsConfig = field(default_factory=ContentsConfig)
    trial: TrialConfig = field(default_factory=TrialConfig)
    lift: LiftCriteria = field(default_factory=LiftCriteria)
    actions: ActionConfig = field(default_factory=ActionConfig)
    perturbation: PerturbationConfig = field(default_factory=PerturbationConfig)
    staging: StagingConfig = field(default_factory=StagingConfig)

    def __post_init__(self) -> None:
        if self.fidelity not in FIDELITIES:
            raise InputError(
                f"unknown fidelity {self.fidelity!r} (choose from {', '.join(FIDELITIES)})"
            )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Config:
        return _from_dict(cls, data)


def _from_dict(cls: type, data: dict[str, Any]) -> Any:
    kwargs = {}
    for f in fields(cls):
        if f.name not in data:
            continue
        value = data[f.name]
        default = f.default_factory() if callable(f.default_factory) else f.default
        if is_dataclass(default):
            value = _from_dict(type(default), value)
        elif isinstance(default, tuple):
            value = _tuples(value)
        kwargs[f.name] = value
    return cls(**kwargs)


def _tuples(value: Any) -> Any:
    """JSON's nested lists back into the nested tuples a frozen config holds."""
    return tuple(_tuples(v) for v in value) if isinstance(value, (list, tuple)) else value


DEFAULT = Config()
