"""The sanity suite per hand: the can and a wide body for every built-in hand, and the frying
pan by its handle with the strong hand and the weak one (issue 11, part 5).

Every label is read off a rollout at the default (``fast``) fidelity and asserted with the
margin :mod:`test_actions` asks of it (its :data:`~test_actions.CRITERIA`); a pour, which
chaos decides particle by particle, is asserted through its rate over the seeded
perturbations of :func:`test_actions._perturbed` (8 grasps, N(0, 1 mm) and N(0, 1 deg)).

Measured 2026-12-17 on the shared 2-core AMD EPYC (MuJoCo 4.0.1), valid of the 8 perturbed
pours (poured fraction, spilled fraction):

    can from the side, approached along +y (tilted about the fingers' closing axis, no turn)
      tiago          8 of 8   0.875 to 1.0,   0 to 0.125
      panda          8 of 8   0.812 to 0.938, 0 to 0.188
      robotiq_2f85   8 of 8   0.812 to 1.0,   0 to 0.125
    can from the side, approached along +x (test_actions' "can around its body from the side")
      tiago          8 of 8
      panda          8 of 8   (1 of 8 before the travel was timed by its turn: 7 dropped)
      robotiq_2f85   8 of 8   (0 of 8 before: 8 dropped, at 0.4 to 1.4 deg of tilt)

Before, the +x pours of the short-padded hands dropped the can, not for their grip: the can,
held through the lift's 1 g tugs with 0.3 mm of slip, left the pads in the pour's travel,
before the tilt, while the hand turned 1.5 rad about the vertical (the can's axis) in the
0.5 s the travel's 0.26 m took (up to 3.6 rad/s). Three times the pads' friction (mu 3),
noslip iterations or a third of the squeeze did not keep it; a 1 ms time step did, and so
does a slower turn: the travel now takes at least its turn over ``turn_speed_rad_s`` (0.6
rad/s on average, 2.6 s for this quarter turn; at 1.0 rad/s the 2F-85 still dropped 2 of 8).
The 2 ms step's give of the short pads' contact under a fast turn is open; see
docs/grippers.md ("The side pour: short pads and a fast turn").

Top grasp, fingers across the lid (intrusion into the mouth's cylinder, 4 mm point spacing):
tiago 5.6 mm, panda 6.6 mm (-7.4 mm, not blocked, before the mouth check sampled the
palm densely), robotiq_2f85 6.6 mm; the lift holds (slip <= 1.1 mm).

The frying pan (742 g, its centre of mass at x = -0.038 m), clamped from above across its
22 mm handle: the weight's torque about the clamp, m g d, lies about the pads' normal, where
only the contact's torsional friction (MuJoCo condim 4, 0.01 m: at most 2 * 0.01 * F) and the
spread of the contact patch hold it: 1.40 N m for the Franka hand's 70 N, 0.87 for the 2F-85's
43.6 N, 0.32 for TIAGo's 16 N. At x = 0.06 (d = 98 mm, 0.71 N m) panda holds it in 9 of 9
(slip 5.7 to 6.2 mm, 4.5 to 4.8 deg), the 2F-85 lets it slip 2.1 to 3.0 cm in 9 of 9 (TIAGo's
110 mm pads reach the table there: ``collision``); at x = 0.167 (d = 205 mm, 1.49 N m) both
panda and TIAGo let it turn (5.2 cm, 16 deg) but panda carries it into the bin in 9 of 9
(clean ``ok``) and TIAGo in none (``dropped`` 4, ``missed_target`` 5). At the 1 ms step the
verdicts stand but the 2F-85's slip at the root is 11.6 mm, inside this test's 2 mm margin:
the margin holds at the default 2 ms only. See docs/grippers.md
("The frying pan by its handle: 70 N and 16 N").
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_actions import CRITERIA, SLIP, TURN, _across_up, _check_margins, _perturbed, _pose

from graspsim.assets.grippers import get_gripper
from graspsim.config import DEFAULT
from graspsim.errors import InputError
from graspsim.sim.judge import HELD_REASONS
from graspsim.sim.label import label_grasp

HANDS = ("tiago", "panda", "robotiq_2f85")

# The coke can (66 mm, mouth by its rim on +x) around its body at mid-height.
CAN_SIDE_Y = _pose([0, 0, 0.06], [1, 0, 0], [0, 1, 0])  # closing along x: tipped about it
CAN_SIDE_X = _pose([0, 0, 0.06], [0, 1, 0], [1, 0, 0])  # the travel turns it 90 deg first
CAN_TOP = _pose([0, 0, 0.092], [1, 0, 0], [0, 0, -1])  # fingers across the lid, over the mouth
# The dinner plate (270 mm) across its middle, in its floor: material at both open pads.
PLATE_ACROSS = _pose([0, 0, 0.003], [1, 0, 0], [0, 0, -1])
# The frying pan clamped from above, closing across its handle (rising 15 deg): near its root
# (x = 0.06 m, 98 mm from the centre of mass; TIAGo's 110 mm pads reach the table there) and
# where test_actions clamps it (x = 0.167 m, 205 mm).
PAN_HANDLE_ROOT = _pose([0.06, 0, 0.04], [0, 1, 0], -_across_up(15))
PAN_HANDLE_FAR = _pose([0.167, 0, 0.067], [0, 1, 0], -_across_up(15))

POUR_LEAST = 7  # of 8: a rate of 0.8 or more, as the can's side pour in test_actions
POUR_REASONS = {"ok", "missed_target", "spilled"}  # held throughout, the mouth clear


def _results(name, pose, actions, hand):
    return label_grasp(name, pose, actions, gripper=get_gripper(hand), config=DEFAULT)["results"]


def _pour_rate(pose, hand) -> tuple[int, list[str]]:
    entries = [_results("coke_can", p, "pour", hand)["pour"] for p in _perturbed(pose)]
    return sum(e["valid"] for e in entries), [e["reason"] for e in entries]


@pytest.mark.slow
@pytest.mark.parametrize("hand", HANDS)
def test_the_can_from_the_side_lifts_and_pours(hand):
    """Lift ``ok`` with margin (slip, turn, the gate), and the pour valid in at least 7 of 8
    perturbed grasps, never dropped or blocked."""
    lift = _results("coke_can", CAN_SIDE_Y, "lift", hand)["lift"]
    assert lift["reason"] == "ok", lift
    _check_margins("lift", True, lift, DEFAULT)
    valid, reasons = _pour_rate(CAN_SIDE_Y, hand)
    assert valid >= POUR_LEAST, reasons
    assert set(reasons) <= POUR_REASONS, reasons


@pytest.mark.slow
@pytest.mark.parametrize("hand", HANDS)
def test_the_can_from_the_side_pours_when_the_travel_turns_it(hand):
    """The same can approached along +x: the travel turns the hand 90 deg about the vertical
    before the tilt. A person expects every hand to pour it; the Franka hand and the 2F-85
    dropped it while the travel turned them at up to 3.6 rad/s (module docstring); timed by
    its turn (``turn_speed_rad_s``), they pour it."""
    lift = _results("coke_can", CAN_SIDE_X, "lift", hand)["lift"]
    assert lift["reason"] == "ok", lift
    valid, reasons = _pour_rate(CAN_SIDE_X, hand)
    assert valid >= POUR_LEAST, reasons
    assert set(reasons) <= POUR_REASONS, reasons


@pytest.mark.slow
@pytest.mark.parametrize("hand", HANDS)
def test_the_can_from_the_top_is_blocked_opening(hand):
    """Fingers across the lid: held, and the hand over the mouth by at least 0.5 mm."""
    results = _results("coke_can", CAN_TOP, "pour", hand)
    assert results["lift"]["reason"] in HELD_REASONS, results["lift"]
    _check_margins("lift", "held", results["lift"], DEFAULT)
    pour = results["pour"]
    assert (pour["valid"], pour["reason"]) == (False, "blocked_opening"), pour
    _check_margins("pour", "blocked_opening", pour, DEFAULT)


@pytest.mark.parametrize("hand", HANDS)
def test_a_body_wider_than_the_stroke_is_refused(hand):
    """The 270 mm plate across its middle: material at both open pads, wider than any of the
    hands opens (90, 80, 85 mm), refused before any physics."""
    with pytest.raises(InputError, match="wider than the gripper opens"):
        _results("plate_dinner", PLATE_ACROSS, "lift", hand)


@pytest.mark.slow
def test_the_frying_pan_by_its_handle_70_n_holds_where_weaker_hands_do_not():
    """Clamped from above across the handle: at 98 mm from the pan's centre of mass (0.71 N m)
    the Franka hand's 70 N holds it (lift ``ok``, slip and turn with margin) where the 2F-85's
    43.6 N lets it slip by more than 1 cm (2 mm to spare); at 205 mm (1.49 N m) both it and
    TIAGo's 16 N let it turn in the pads, but the 70 N still carries it into the bin and
    TIAGo's loses it on the way or lets it land outside. Measured: 9 of 9 perturbed grasps of
    each agree (docs/grippers.md)."""
    strong = _results("pan_frying", PAN_HANDLE_ROOT, "lift", "panda")["lift"]
    assert strong["reason"] == "ok", strong
    _check_margins("lift", True, strong, DEFAULT)
    medium = _results("pan_frying", PAN_HANDLE_ROOT, "lift", "robotiq_2f85")["lift"]
    assert medium["reason"] in ("slipped", "rotated"), medium
    assert SLIP.margin(medium["metrics"]["slip_m"], DEFAULT) <= -SLIP.minimum, medium["metrics"]

    strong = _results("pan_frying", PAN_HANDLE_FAR, "clean", "panda")
    assert strong["lift"]["reason"] in HELD_REASONS, strong["lift"]
    assert strong["clean"]["reason"] == "ok", strong["clean"]
    _check_margins("clean", True, strong["clean"], DEFAULT)
    weak = _results("pan_frying", PAN_HANDLE_FAR, "clean", "tiago")
    assert weak["lift"]["reason"] in HELD_REASONS, weak["lift"]
    assert weak["clean"]["reason"] in ("dropped", "missed_target"), weak["clean"]


def test_the_criteria_used_here_exist():
    """The margins asserted above are test_actions' own (a rename there fails here)."""
    for key in (("lift", "ok"), ("lift", "held"), ("pour", "blocked_opening"), ("clean", "ok")):
        assert key in CRITERIA
    assert dataclasses.is_dataclass(SLIP) and np.isfinite(TURN.minimum)
