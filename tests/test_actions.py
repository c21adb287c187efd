"""The sanity suite: hand-placed canonical grasps and the labels a person expects.

Every label here is read off a physical rollout from the lifted snapshot; nothing is asserted
about a rollout that did not run.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.families import BUILTIN_OBJECTS
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.errors import InputError
from graspsim.sampling import sample_grasps
from graspsim.sampling.antipodal import frame_from_axes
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


def _labels(name, pose, actions, config=DEFAULT):
    result = label_grasp(name, pose, ",".join(actions), config=config)["results"]
    return {action: (entry["valid"], entry["reason"]) for action, entry in result.items()}


def _check(labels, expected):
    for action, want in expected.items():
        valid, reason = labels[action]
        if want == "held":
            assert reason in HELD_REASONS, f"{action}: {reason}"
        elif want is True:
            assert valid, f"{action}: {reason}"
        elif want is False:
            assert not valid, f"{action} was valid"
        else:
            assert (valid, reason) == (False, want), f"{action}: {reason}"


def test_all_means_the_five_actions():
    assert parse_actions("all") == ["clean", "serve", "pour", "push", "pull"]
    with pytest.raises(InputError):
        parse_actions("juggle")


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["fast", "reference"])
@pytest.mark.parametrize("case", list(SANITY))
def test_sanity_suite(case, fidelity):
    name, pose, expected = SANITY[case]
    actions = [a for a in expected if a != "lift"]
    config = dataclasses.replace(DEFAULT, fidelity=fidelity)
    _check(_labels(name, pose, actions, config), expected)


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
    "case", ["can around its body from the side", "mug by its handle", "glass around its body"]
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
    assert _labels(name, pose, actions, doubled) == _labels(name, pose, actions, reference)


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
