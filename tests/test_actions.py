"""The sanity suite: hand-placed canonical grasps and the labels a person expects.

Every label here is read off a physical rollout from the lifted snapshot; nothing is asserted
about a rollout that did not run.

Margins. A label that sits near its threshold, or that chaotic contact order decides, is decided
by one machine's arithmetic: the pour of the can with its mouth towards the wrist ended ``ok``
on an Intel Xeon and ``missed_target`` on an AMD EPYC (the pour before issue 10). So no label
is asserted here without the
margin it was decided by. :data:`CRITERIA` names, for each (action, reason), the metrics of
``results[action]["metrics"]`` its judge compared, their thresholds in :mod:`graspsim.config`,
and the least margin (how far on the winning side) accepted, with why; the suite asserts the
label *and* that margin, so a case that drifts towards its threshold fails loudly ("decided by
0.3 mm only") instead of flipping silently on another CPU. Decisions a judge takes from a
boolean with no metric are listed in :data:`ROBUST_BOOLEANS` with why they are robust. A label
too thin for that is not asserted exactly: :data:`PERTURBED` asserts it through its success rate
over seeded perturbations of the grasp pose.

Measured 2026-12-17 on "AMD EPYC" (``grep -m1 'model name' /proc/cpuinfo``; 2 cores; the pour
rows after issue 10's pour about the lip and its shake at full tilt), MuJoCo
4.0.1, numpy 2.4.6. Per (case, action): the criterion nearest its least margin (relative to
that margin; every other criterion of the label lies further), as "metric side threshold,
least margin", then "value (margin)" at fast and at reference. ``*``: too thin, asserted by
PERTURBED instead. Lengths in m, angles in degrees. At fast, a blocked pour is decided before
any motion (not simulated); at reference it is simulated and still decided by the geometry.

    can around its body from the side
      lift   slip_m <= 0.01, 0.002                    9.8e-05 (0.0099)      4.3e-05 (0.00996)
      pour   spilled_fraction <= 0.2, 0.1             0.062 (0.138)         0 (0.2); poured 1.0 *
      clean  bin_inset_m >= 0, 0.005                  0.01 (0.01)           0.01 (0.01)
      serve  target_error_m <= 0.03, 0.01             2.4e-04 (0.0298)      3.0e-05 (0.03)
      push   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
    can from the top, fingers across the lid
      lift   slip_m <= 0.01, 0.002                    2.8e-04 (0.00973)     3.1e-04 (0.00969)
      pour   opening_intrusion_m >= 0, 5.0e-04        9.6e-04 (9.6e-04)     9.9e-04 (9.9e-04)
      clean  bin_inset_m >= 0, 0.005                  0.01 (0.01)           0.01 (0.01)
    mug around its body
      lift   slip_m <= 0.01, 0.002                    5.2e-04 (0.00948)     5.7e-04 (0.00943)
      pour   spilled_fraction <= 0.2, 0.1             0 (0.2)               0 (0.2)
      push   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
    mug by its handle
      lift   slip_m <= 0.01, 0.002                    0.00227 (0.00773)     0.00659 (0.00341)
      pour   spilled_fraction <= 0.2, 0.1             0 (0.2)               0 (0.2)
    mug from the top across its rim
      lift   slip_m <= 0.01, 0.002                    6.3e-04 (0.00937)     8.7e-04 (0.00913)
      pour   opening_intrusion_m >= 0, 5.0e-04        0.0343 (0.0343)       0.0345 (0.0345)
    glass around its body
      lift   rotation_deg <= 15, 3                    0.067 (14.9)          0.111 (14.9)
      pour   spilled_fraction <= 0.2, 0.1             0 (0.2)               0 (0.2)
      clean  bin_inset_m >= 0, 0.005                  0.01 (0.01)           0.01 (0.01)
      push   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
    small pan by its long handle
      lift   slip_m <= 0.01, 0.002                    0.00707 (0.00293)     0.00707 (0.00293)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      push   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      clean  bin_inset_m >= 0, 0.005                  0.0161 (0.0161)       0.0161 (0.0161)
    frying pan by its long handle
      lift   slip_m >= 0.01, 0.002                    0.0454 (0.0354)       0.0454 (0.0354)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
    bowl pinched at its rim
      lift   approach_rotation_deg <= 5, 1            0.001 (5)             0.001 (5)
      clean  bin_inset_m >= 0, 0.005                  0.01 (0.01)           0.01 (0.01)
      push   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      pull   table_contact_fraction >= 0.9, 0.05      1 (0.1)               1 (0.1)
      pour   opening_intrusion_m >= 0, 5.0e-04        0.0174 (0.0174)       0.0174 (0.0174)
    small cup from the side, pads just above the rim
      lift   slip_m <= 0.01, 0.002                    9.2e-05 (0.00991)     9.2e-05 (0.00991)
      pour   spilled_fraction <= 0.2, 0.1             0.036 (0.164)         0.036 (0.164)
    can from the side, mouth towards the wrist
      lift   slip_m <= 0.01, 0.002                    9.2e-05 (0.00991)     4.2e-05 (0.00996)
      pour   spilled_fraction <= 0.2, 0.1             0 (0.2) *             0 (0.2) *
             (poured 0.875 and 1.0: 0.375 and 0.5 clear of the 0.5)
    jug by its handle
      lift   closed_width_m >= 0.001, 0.005           0.0158 (0.0148)       0.016 (0.015)
      pour   spilled_fraction <= 0.2, 0.1             0 (0.2)               0 (0.2)
      clean  bin_inset_m >= 0, 0.005                  0.0131 (0.0131)       0.01 (0.01)
    mug pinched at its rim, a finger in the mouth
      lift   closed_width_m >= 0.001, 0.005           0.0143 (0.0133)       0.0145 (0.0135)
      pour   opening_intrusion_m >= 0, 5.0e-04        0.0258 (0.0258)       0.0259 (0.0259)
      clean  bin_inset_m >= 0, 0.005                  0.01 (0.01)           0.01 (0.01)
    plate at its rim
      pour   no_opening no_opening (no metric: ROBUST_BOOLEANS)

The thinnest margins asserted exactly: the can's lid grasp blocks the mouth by 0.96 mm (fast)
and 0.99 mm (reference), a gripper point 6.0 mm from the axis of the 7.0 mm cylinder: geometry,
twice the 0.5 mm least (the lift slips 0.3 mm); the small pan's slip, 7.1 mm of the 10 (2.9 mm
clear of it, 2 mm least); the mug-by-handle's slip at reference, 6.6 mm (3.4 mm clear).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.families import BUILTIN_OBJECTS
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.sampling import sample_grasps
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene import BIN_CENTER
from graspsim.scene.kitchen import BIN_HALF_SIZE
from graspsim.sim.judge import HELD_REASONS
from graspsim.sim.label import label_grasp, parse_actions


def _pose(position, closing, approach) -> np.ndarray:
    rotation = frame_from_axes(np.asarray(closing, float), np.asarray(approach, float))
    return np.concatenate([position, Rotation.from_matrix(rotation).as_quat()])


def _along(rise_deg: float) -> np.ndarray:
    """Unit vector along a pan handle rising ``rise_deg`` from +x."""
    rise = np.radians(rise_deg)
    return np.array([np.cos(rise), 0.0, np.sin(rise)])


def _across_up(rise_deg: float) -> np.ndarray:
    """Unit vector across that handle, in the vertical plane, pointing up."""
    rise = np.radians(rise_deg)
    return np.array([-np.sin(rise), 0.0, np.cos(rise)])


# (object, grasp, expected labels: True = valid, False = invalid, a string = that reason)
SANITY = {
    "can around its body from the side": (
        "coke_can", _pose([0, 0, 0.06], [0, 1, 0], [1, 0, 0]),
        {"lift": True, "pour": True, "clean": True, "serve": True, "push": True, "pull": True},
    ),
    "can from the top, fingers across the lid": (
        "coke_can", _pose([0, 0, 0.092], [1, 0, 0], [0, 0, -1]),
        {"lift": True, "pour": "blocked_opening", "clean": True},
    ),
    "mug around its body": (
        "mug_classic", _pose([-0.017, 0, 0.045], [0, 1, 0], [1, 0, 0]),
        {"lift": True, "pour": True, "push": True, "pull": True},
    ),
    # The pads pinch the 12 mm handle's outer bar alone, 3 cm in from the fingertips.
    "mug by its handle": (
        "mug_classic", _pose([0.085, 0, 0.055], [0, 1, 0], [-1, 0, 0]),
        {"lift": True, "pour": True},
    ),
    "mug from the top across its rim": (
        "mug_classic", _pose([-0.017, 0, 0.065], [0, 1, 0], [0, 0, -1]),
        {"lift": True, "pour": "blocked_opening"},
    ),
    "glass around its body": (
        "glass_tumbler", _pose([0, 0, 0.05], [0, 1, 0], [1, 0, 0]),
        {"lift": True, "pour": True, "clean": True, "push": True, "pull": True},
    ),
    # Fingers above and below the 16 mm handle rod (rising 25 deg), the pads along it: the
    # weight's torque about the grasp is taken by the pads' length, not by torsional friction.
    "small pan by its long handle": (
        "pan_small", _pose([0.143, 0, 0.080], _across_up(25), -_along(25)),
        {"lift": True, "pull": True, "push": True, "clean": True},
    ),
    # The same clamp on the 742 g frying pan: its weight's torque, ~1.5 N m about the grasp,
    # turns it in the two 16 N pads, so the strict lift fails; still held, it is judged by pull's
    # own criteria: set down hanging 22 deg in the pads, it slides after the hand, on the table.
    "frying pan by its long handle": (
        "pan_frying", _pose([0.167, 0, 0.067], _across_up(15), -_along(15)),
        {"lift": False, "pull": True},
    ),
    # Pinched at the rim from above, one finger inside: it slips and turns in the pinch
    # (``lift`` is strict), but it stays held, so it is thrown in the bin and slid; the finger
    # in the mouth blocks the pour.
    "bowl pinched at its rim": (
        "bowl_cereal", _pose([0.073, 0, 0.062], [1, 0, 0], [0, 0, -1]),
        {"lift": "held", "clean": True, "push": True, "pull": True, "pour": "blocked_opening"},
    ),
    # The pads' top edges stand 4 mm above the rim, beside the wall: not over the mouth.
    "small cup from the side, pads just above the rim": (
        "cup_small", _pose([0, 0, 0.054], [0, 1, 0], [1, 0, 0]),
        {"lift": True, "pour": True},
    ),
    # The can's mouth is by its rim on +x; approached from +x, the mouth faces the wrist.
    "can from the side, mouth towards the wrist": (
        "coke_can", _pose([0, 0, 0.06], [0, 1, 0], [-1, 0, 0]),
        {"lift": True, "pour": True},
    ),
    # The jug's body is too wide for the pads; its handle's outer bar is pinched from the side,
    # fingertips short of the body. The strict lift slips ~1 cm; held, it pours.
    "jug by its handle": (
        "jug_milk", _pose([0.105, 0, 0.095], [0, 1, 0], [-1, 0, 0]),
        {"lift": "held", "pour": True, "clean": True},
    ),
    "mug pinched at its rim, a finger in the mouth": (
        "mug_classic", _pose([-0.0168, 0.039, 0.075], [0, 1, 0], [0, 0, -1]),
        {"lift": True, "pour": "blocked_opening", "clean": True},
    ),
    "plate at its rim": (
        "plate_dinner", _pose([0.13, 0, 0.01], [1, 0, 0], [0, 0, -1]),
        {"pour": "no_opening"},
    ),
}  # fmt: skip


BELOW, ABOVE = "<=", ">="  # the side of its threshold on which a metric gives the label


@dataclass(frozen=True)
class Criterion:
    """A metric a judge compares with a threshold, and the least margin this suite accepts."""

    metric: str
    threshold: str | float  # "section.field" of graspsim.config.Config, "a*b", or a number
    side: str  # BELOW or ABOVE: where the metric lies for the label being checked
    minimum: float  # least margin on that side, in the metric's unit
    why: str

    def limit(self, config: Config) -> float:
        if not isinstance(self.threshold, str):
            return float(self.threshold)
        value = 1.0
        for name in self.threshold.split("*"):
            section, field = name.split(".")
            value *= getattr(getattr(config, section), field)
        return value

    def margin(self, value: float, config: Config) -> float:
        limit = self.limit(config)
        return limit - value if self.side == BELOW else value - limit


# fmt: off
SLIP = Criterion("slip_m", "lift.max_slip_m", BELOW, 0.002,
                 "2 mm: a fifth of the 1 cm; the pads' micro-slip differs by tenths of a mm")
TURN = Criterion("rotation_deg", "lift.max_rotation_deg", BELOW, 3.0, "a fifth of the 15 deg")
# What makes a lift *held* short of its slip and turn (the gate of every action).
LIFT_GATE = (
    Criterion("approach_shift_m", "lift.max_approach_shift_m", BELOW, 0.001,
              "a fifth of the 5 mm; hand-placed grasps start clear of the object (0 here)"),
    Criterion("approach_rotation_deg", "lift.max_approach_rotation_deg", BELOW, 1.0,
              "a fifth of the 5 deg"),
    Criterion("closed_width_m", "lift.min_width_m", ABOVE, 0.005,
              "the thinnest thing pinched here, a 12 mm handle, is 11 mm clear of it"),
)
# The mouth's cylinder is geometry of the lifted grasp, not chaos: between machines it moves
# only with the lift's slip (sub-millimetre in every case below but the bowl's, whose
# intrusion is 17 mm), and the two fidelities, whose lifts differ more than two CPUs do,
# agree on it within 0.2 mm.
INTRUSION_MM = 0.0005
# Particles go in or out one by one, in an order chaos decides: under 1 mm / 1 deg
# perturbations of the can's side grasp the poured fraction spreads with a standard
# deviation of 0.07 (fast: 0.56 to 0.88) and 0.05 (reference: 0.50 to 0.69), so 0.15, two
# particles of 16, is the least; the spilled fraction spreads over 0 to 0.125 (fast).
FRACTION = Criterion("poured_fraction", "actions.pour_min_fraction", ABOVE, 0.15,
                     "2 standard deviations of the chaotic spread (0.05-0.07)")
SPILL = Criterion("spilled_fraction", "actions.pour_max_spilled_fraction", BELOW, 0.1,
                  "0 to 0.125 spilled under perturbation: 0.1 below the 0.2 keeps clear of it")
SLIDE = (
    Criterion("gripper_table_contacts", 0, BELOW, 0,
              "a count that tolerates none: 0 is as far as it goes (see ROBUST_BOOLEANS)"),
    Criterion("tracking_error_m", "actions.max_tracking_error_m", BELOW, 0.005,
              "a quarter of the 2 cm"),
    Criterion("tilt_deg", "actions.max_tilt_deg", BELOW, 3.0, "a fifth of the 15 deg"),
    Criterion("table_contact_fraction", "actions.min_table_contact_fraction", ABOVE, 0.05,
              "half the 10 % of ticks it may spend off the table"),
    Criterion("object_travel_m", "actions.min_travel_fraction*actions.slide_distance_m", ABOVE,
              0.01, "1 cm of the 3 cm between 12 and 15 cm"),
)
# (action, reason) -> the criteria that decided it; "held" is the gate of the actions
# (ok, slipped or rotated). Every criterion of a valid label decided it.
CRITERIA: dict[tuple[str, str], tuple[Criterion, ...]] = {
    ("lift", "ok"): (*LIFT_GATE, SLIP, TURN),
    ("lift", "held"): LIFT_GATE,
    ("lift", "slipped"): (dataclasses.replace(SLIP, side=ABOVE),),
    ("lift", "rotated"): (dataclasses.replace(TURN, side=ABOVE),),
    ("pour", "ok"): (
        Criterion("opening_intrusion_m", 0.0, BELOW, INTRUSION_MM,
                  "0.5 mm: geometry, moved between machines only by the lift's slip"),
        FRACTION,
        SPILL,
    ),
    ("pour", "blocked_opening"): (
        Criterion("opening_intrusion_m", 0.0, ABOVE, INTRUSION_MM,
                  "0.5 mm: geometry, moved between machines only by the lift's slip"),
    ),
    ("pour", "no_opening"): (),  # a property of the object (ROBUST_BOOLEANS)
    ("clean", "ok"): (
        Criterion("bin_inset_m", 0.0, ABOVE, 0.005,
                  "from final_position_m: an object lying in the bin sits on its 10 mm floor"),
    ),
    ("serve", "ok"): (
        Criterion("particles_spilled", "actions.serve_max_spilled", BELOW, 0,
                  "a count that tolerates none: 0 is as far as it goes (see ROBUST_BOOLEANS)"),
        Criterion("tilt_deg", "actions.serve_max_tilt_deg", BELOW, 2.0, "a fifth of the 10 deg"),
        Criterion("target_error_m", "actions.serve_max_target_error_m", BELOW, 0.01,
                  "a third of the 3 cm"),
        Criterion("drag_m", "actions.serve_max_drag_m", BELOW, 0.003, "a third of the 1 cm"),
    ),
    ("push", "ok"): SLIDE,
    ("pull", "ok"): SLIDE,
}
# fmt: on

# Decisions a judge takes from a boolean (or a zero-tolerance count) with no distance to read,
# and why no machine's arithmetic can tip them.
ROBUST_BOOLEANS = {
    "lift object_in_gripper, pour held, serve/clean held on arrival": (
        "both pads touch the object: a held object is pressed by two 16 N pads, a lost one is"
        " centimetres away (lost_distance_m 3 cm); there is no state near the boundary"
    ),
    "pour no_opening": "a property of the object's record (a plate has none), not of physics",
    "clean released": (
        "no gripper geom touches it after the fingers opened fully and the hand withdrew 10 cm"
    ),
    "serve particles_spilled = 0": (
        "the fill lies at the bottom, below the rim or the can's lid, and the carry accelerates"
        " gently (1.5 s for 30 cm): no particle comes near the mouth; the count is the same"
        " at 32 and 64 particles (test_labels_do_not_change_when_the_particle_count_doubles)"
    ),
    "push/pull gripper_table_contacts = 0": (
        "the slides set the object down by its own lowest point, so the fingers stay as high"
        " above the table as the grasp is above the object's bottom (centimetres here)"
    ),
}

# (case, action) -> {fidelity: least valid of PERTURBATIONS perturbed grasps}: labels too
# thin to assert exactly at that fidelity, asserted by their success rate instead
# (test_thin_labels_by_their_success_rate_under_perturbation). Measured here (AMD EPYC,
# 2026-12-17, the pour about the lip with its shake at full tilt), valid of the 8 the test
# draws:
#
# - the can's side grasp, mouth away from the wrist, at reference: 8 of 8, poured 0.97 to 1.0,
#   spilled 0 to 0.03; at fast (0.812, asserted exactly) 8 of 8, 0.81 to 0.88.
# - the can's side grasp, mouth towards the wrist: 8 of 8 at fast (poured 0.81 to 0.94) and at
#   reference (0.91 to 1.0). Before the shake it was a coin flip (fast 4 of 8, reference 6 of
#   8, the misses pouring 0.25 to 0.44): frictionless particles stayed on the can's flat lid
#   once the trailing mouth came round; the shake lets them fall through the mouth.
# Asserted: at least 7 of 8, a rate of 0.8 or more, as a person expects of a can held from the
# side whichever side its mouth is on, and never a reason other than ok, missed_target or
# spilled: the can stays held and the mouth clear.
PERTURBED: dict[tuple[str, str], dict[str, int]] = {
    ("can around its body from the side", "pour"): {"reference": 7},
    ("can from the side, mouth towards the wrist", "pour"): {"fast": 7, "reference": 7},
}
# The reasons a perturbed pour may give: dropped and blocked_opening are decided with margin
# for these grasps (held throughout, the pads 36 mm off the mouth's cylinder).
PERTURBED_REASONS = {"pour": {"ok", "missed_target", "spilled"}}
PERTURBATIONS = 8
PERTURBATION_SEED = 9
POSITION_SIGMA_M = 0.001  # per axis, object frame
ROTATION_SIGMA_DEG = 1.0  # per axis of the grasp frame


def _perturbed(pose, count: int = PERTURBATIONS, seed: int = PERTURBATION_SEED) -> list:
    """``count`` grasps around ``pose``: shifted by N(0, 1 mm) per axis, turned by N(0, 1 deg)
    about each axis of the grasp frame; child ``i`` of ``SeedSequence(seed)`` draws grasp
    ``i`` (so the first 8 of 16 are the 8)."""
    pose = np.asarray(pose, dtype=float)
    poses = []
    for child in np.random.SeedSequence(seed).spawn(count):
        rng = np.random.default_rng(child)
        position = pose[:3] + rng.normal(0.0, POSITION_SIGMA_M, 3)
        turn = Rotation.from_rotvec(np.radians(rng.normal(0.0, ROTATION_SIGMA_DEG, 3)))
        rotation = Rotation.from_quat(pose[3:]) * turn
        poses.append(np.concatenate([position, rotation.as_quat()]))
    return poses


def _results(name, pose, actions, config=DEFAULT) -> dict:
    """``{action: {"valid", "reason", "metrics"}}``, ``lift`` first (only the lift if none)."""
    return label_grasp(name, pose, ",".join(actions) or "lift", config=config)["results"]


def _labels(name, pose, actions, config=DEFAULT):
    result = _results(name, pose, actions, config)
    return {action: (entry["valid"], entry["reason"]) for action, entry in result.items()}


def _metrics(action: str, metrics: dict) -> dict:
    """The judge's metrics, with ``bin_inset_m`` for clean: how far inside the bin's walls,
    above its floor and below its rim the object's final position lies (>= 0: in the bin)."""
    metrics = dict(metrics)
    if action == "clean" and "final_position_m" in metrics:
        offset = np.asarray(metrics["final_position_m"]) - BIN_CENTER
        hx, hy, hz = BIN_HALF_SIZE
        metrics["bin_inset_m"] = float(
            min(hx - abs(offset[0]), hy - abs(offset[1]), offset[2], 2 * hz - offset[2])
        )
    return metrics


def margins(action: str, want, entry: dict, config: Config = DEFAULT) -> list[tuple]:
    """``[(criterion, value, margin)]`` of the label ``entry`` got, read as ``want`` (SANITY's
    expectation: "held" reads a lift by its gate)."""
    key = (action, "held") if want == "held" else (action, entry["reason"])
    assert key in CRITERIA, f"{action}: no criteria for {entry['reason']!r}"
    metrics = _metrics(action, entry["metrics"])
    rows = []
    for criterion in CRITERIA[key]:
        value = metrics[criterion.metric]
        rows.append((criterion, value, criterion.margin(value, config)))
    return rows


def _check_margins(action, want, entry, config) -> None:
    for criterion, value, margin in margins(action, want, entry, config):
        assert margin >= criterion.minimum, (
            f"{action}: {entry['reason']} decided by {margin:.4g} only: {criterion.metric} "
            f"{value} vs {criterion.limit(config):.4g} (at least {criterion.minimum:g} wanted: "
            f"{criterion.why})"
        )


def _check(results, expected, config=DEFAULT):
    for action, want in expected.items():
        valid, reason = results[action]["valid"], results[action]["reason"]
        if want == "held":
            assert reason in HELD_REASONS, f"{action}: {reason}"
        elif want is True:
            assert valid, f"{action}: {reason}"
        elif want is False:
            assert not valid, f"{action} was valid"
        else:
            assert (valid, reason) == (False, want), f"{action}: {reason}"
        _check_margins(action, want, results[action], config)


def _exact(case: str, fidelity: str) -> dict:
    """SANITY's expectations of ``case`` that are asserted exactly at ``fidelity``."""
    _, _, expected = SANITY[case]
    return {a: w for a, w in expected.items() if fidelity not in PERTURBED.get((case, a), {})}


def test_all_means_the_five_actions():
    assert parse_actions("all") == ["clean", "serve", "pour", "push", "pull"]
    with pytest.raises(InputError):
        parse_actions("juggle")


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["fast", "reference"])
@pytest.mark.parametrize("case", list(SANITY))
def test_sanity_suite(case, fidelity):
    """Each label, and the margin it was decided by (labels in PERTURBED are not run here)."""
    name, pose, _ = SANITY[case]
    expected = _exact(case, fidelity)
    actions = [a for a in expected if a != "lift"]
    config = dataclasses.replace(DEFAULT, fidelity=fidelity)
    _check(_results(name, pose, actions, config), expected, config)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "action", "fidelity"),
    [(case, action, fidelity) for (case, action), rates in PERTURBED.items() for fidelity in rates],
)
def test_thin_labels_by_their_success_rate_under_perturbation(case, action, fidelity):
    """A label chaos decides, over PERTURBATIONS seeded perturbations of its grasp: at least
    the stated number valid (well inside what was measured), every reason an expected one."""
    name, pose, expected = SANITY[case]
    assert expected[action] is True  # a rate of valid labels
    least = PERTURBED[(case, action)][fidelity]
    config = dataclasses.replace(DEFAULT, fidelity=fidelity)
    entries = [_results(name, p, [action], config)[action] for p in _perturbed(pose)]
    reasons = [entry["reason"] for entry in entries]
    assert sum(entry["valid"] for entry in entries) >= least, reasons
    assert set(reasons) <= PERTURBED_REASONS[action], reasons


@pytest.mark.slow
def test_the_top_grasp_of_the_can_never_pours_under_perturbation():
    """Fingers across the lid: a pour rate of 0 of 8. Measured (AMD EPYC, 2026-12-17, fast):
    all 16 of the seed's first 16 blocked_opening, the deepest gripper point 0.48 to 1.2 mm in
    the mouth's cylinder; a grasp shifted out of it would be poured and judged by physics."""
    name, pose, _ = SANITY["can from the top, fingers across the lid"]
    entries = [_results(name, p, ["pour"])["pour"] for p in _perturbed(pose)]
    assert not any(entry["valid"] for entry in entries), [e["reason"] for e in entries]


@pytest.mark.slow
def test_a_failed_lift_that_still_holds_rolls_the_actions_out_with_its_slip():
    """``lift`` stays strict; the actions are gated by *held* and carry the lift's slip."""
    name, pose, _ = SANITY["bowl pinched at its rim"]
    results = label_grasp(name, pose, "clean")["results"]
    assert results["lift"]["reason"] in ("slipped", "rotated")
    clean = results["clean"]["metrics"]
    assert clean["lift_valid"] is False
    assert clean["lift_slip_m"] == results["lift"]["metrics"]["slip_m"]
    assert clean["lift_rotation_deg"] == results["lift"]["metrics"]["rotation_deg"]


@pytest.mark.slow
@pytest.mark.parametrize(
    "case", ["mug around its body", "mug by its handle", "glass around its body"]
)
def test_labels_do_not_change_when_the_particle_count_doubles(case):
    """At reference fidelity, where every particle of the count is simulated."""
    name, pose, expected = SANITY[case]
    reference = dataclasses.replace(DEFAULT, fidelity="reference")
    doubled = dataclasses.replace(
        reference,
        contents=dataclasses.replace(DEFAULT.contents, count=2 * DEFAULT.contents.count),
    )
    actions = ["pour", "serve"]
    labels = {}
    for config in (reference, doubled):
        results = _results(name, pose, actions, config)
        for action in actions:  # both decided with margin, or the comparison means nothing
            _check_margins(action, expected.get(action, True), results[action], config)
        labels[config.contents.count] = {a: results[a]["reason"] for a in actions}
    assert labels[doubled.contents.count] == labels[reference.contents.count]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "thickness_m"), [("mug by its handle", 0.012), ("small pan by its long handle", 0.016)]
)
def test_handle_grasps_hold_the_handle_alone(case, thickness_m):
    """The pads close to the handle's thickness: nothing else lies between them."""
    name, pose, _ = SANITY[case]
    lift = label_grasp(name, pose)["results"]["lift"]
    assert lift["metrics"]["closed_width_m"] == pytest.approx(thickness_m, abs=0.001)


def test_failed_lift_fails_every_action_without_simulating_it():
    beside = _pose([0, 0.10, 0.06], [0, 1, 0], [1, 0, 0])
    result = label_grasp("coke_can", beside, "all")["results"]
    assert not result["lift"]["valid"]
    for action in ("clean", "serve", "pour", "push", "pull"):
        assert result[action] == {"valid": False, "reason": "lift_failed", "metrics": {}}


def test_action_results_carry_their_metrics():
    result = label_grasp("coke_can", SANITY["can around its body from the side"][1], "all")
    results = result["results"]
    assert set(results) == {"lift", "clean", "serve", "pour", "push", "pull"}
    assert results["pour"]["metrics"]["particles"] > 0  # the fidelity decides how many
    assert results["pour"]["metrics"]["tilt_deg"] >= 100
    assert "tracking_error_m" in results["push"]["metrics"]
    assert "particles_spilled" in results["serve"]["metrics"]
    assert results["clean"]["metrics"]["in_bin"] is True


@pytest.mark.slow
@pytest.mark.parametrize("name", [spec.name for spec in BUILTIN_OBJECTS])
def test_every_library_object_gets_a_label_for_every_action(name):
    """`graspsim trial --action all` labels any object: a sampled grasp, or, where none is
    collision-free (a plate flat on the table), a pose over its middle."""
    record = get_object(name)
    grasps = sample_grasps(record, 1, seed=0)
    pose = grasps.poses[0] if len(grasps) else [0, 0, 0.05, 1.0, 0.0, 0.0, 0.0]
    results = label_grasp(record, pose, "all")["results"]
    assert set(results) == {"lift", "clean", "serve", "pour", "push", "pull"}
    for action, entry in results.items():
        assert isinstance(entry["valid"], bool) and entry["reason"], action
        assert entry["valid"] == (entry["reason"] == "ok"), action
