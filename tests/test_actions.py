"""Action rollouts from the lifted snapshot: hand-placed grasps with the labels a person expects.

These are the cases of the sanity suite that hold today; see the README for the ones still open.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.sim.label import label_grasp, parse_actions


def _pose(position, closing, approach) -> np.ndarray:
    rotation = frame_from_axes(np.asarray(closing, float), np.asarray(approach, float))
    return np.concatenate([position, Rotation.from_matrix(rotation).as_quat()])


CAN_SIDE = _pose([0, 0, 0.06], [0, 1, 0], [1, 0, 0])
CAN_TOP = _pose([0, 0, 0.092], [1, 0, 0], [0, 0, -1])  # fingers across the lid


def _labels(name, pose, actions="all"):
    result = label_grasp(name, pose, actions)["results"]
    return {action: (entry["valid"], entry["reason"]) for action, entry in result.items()}


def test_all_means_lift_and_the_five_actions():
    assert parse_actions("all") == ["clean", "serve", "pour", "push", "pull"]
    with pytest.raises(InputError):
        parse_actions("juggle")


@pytest.mark.slow
def test_can_from_the_top_across_the_lid_cannot_pour():
    """The paper's Fig. 1b: the hand over the lid blocks the mouth."""
    labels = _labels("coke_can", CAN_TOP, "pour")
    assert labels["lift"] == (True, "ok")
    assert labels["pour"] == (False, "blocked_opening")


@pytest.mark.slow
def test_can_from_the_side_can_be_thrown_in_the_bin_and_served():
    labels = _labels("coke_can", CAN_SIDE, "clean,serve")
    assert labels["clean"] == (True, "ok")
    assert labels["serve"] == (True, "ok")


@pytest.mark.slow
def test_glass_held_around_its_body_pours():
    labels = _labels("glass_tumbler", _pose([0, 0, 0.05], [0, 1, 0], [1, 0, 0]), "pour")
    assert labels["pour"] == (True, "ok")


@pytest.mark.slow
def test_mug_held_from_the_top_across_its_rim_does_not_pour():
    labels = _labels("mug_classic", _pose([-0.017, 0, 0.065], [0, 1, 0], [0, 0, -1]), "pour")
    assert labels["lift"] == (True, "ok")
    assert labels["pour"] == (False, "blocked_opening")


def test_plate_is_never_valid_for_pour():
    labels = _labels("plate_dinner", _pose([0.13, 0, 0.01], [1, 0, 0], [0, 0, -1]), "pour")
    assert labels["pour"] == (False, "no_opening")


def test_failed_lift_fails_every_action_without_simulating_it():
    beside = CAN_SIDE + [0, 0.10, 0, 0, 0, 0, 0]
    result = label_grasp("coke_can", beside, "all")["results"]
    assert not result["lift"]["valid"]
    for action in ("clean", "serve", "pour", "push", "pull"):
        assert result[action] == {"valid": False, "reason": "lift_failed", "metrics": {}}
