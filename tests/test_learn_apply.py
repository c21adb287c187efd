"""The application phase: feasible means both the action's and the lift's vote, ranked by score."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin

from graspsim.assets.objects import get_object
from graspsim.errors import InputError
from graspsim.learn.apply import check_applicable, rank_grasps
from graspsim.learn.features import SCHEMAS
from graspsim.learn.train import TrainedModel
from graspsim.learn.vote import MajorityVote


class Rule(ClassifierMixin, BaseEstimator):
    """P(valid) of a row: ``lift`` for lift rows; for other rows the grasp's height z / 0.2."""

    def __init__(self, lift: float = 1.0):
        self.lift = lift

    def predict_proba(self, X):
        p = np.where(X["action"] == "lift", self.lift, np.clip(X["z"].to_numpy() / 0.2, 0, 1))
        return np.column_stack([1 - p, p])

    def predict(self, X):
        return (self.predict_proba(X)[:, 1] >= 0.5).astype(int)

    classes_ = np.array([0, 1])


def _model(lift: float, objects=("coke_can",)) -> TrainedModel:
    three = [(name, Rule(lift)) for name in ("a", "b", "c")]
    card = {"actions": ["lift", "pour"], "dataset": {"objects": list(objects)}}
    return TrainedModel(
        SCHEMAS["geometric"], {}, MajorityVote.of_fitted(three, "hard"),
        MajorityVote.of_fitted(three, "soft"), card,
    )  # fmt: skip


def test_ranked_by_score_and_gated_by_lift():
    record = get_object("coke_can")
    result = rank_grasps(_model(lift=1.0), record, "pour", n=20, top=5, seed=0)
    assert result["object"] == "coke_can" and result["action"] == "pour"
    heights = [g["pose"][2] for g in result["grasps"]]
    assert len(heights) == 5
    assert heights == sorted(heights, reverse=True) and all(z >= 0.1 for z in heights)
    assert [g["score"] for g in result["grasps"]] == pytest.approx(
        [z / 0.2 for z in heights], abs=1e-4
    )
    assert result["feasible"] >= len(result["grasps"]) and result["verified"] is None
    # The same pour scores, but F says no grasp would hold: none is offered.
    assert rank_grasps(_model(lift=0.0), record, "pour", n=20, top=5, seed=0)["grasps"] == []


def test_no_grasp_pours_from_an_object_without_a_mouth_whatever_f_says():
    """The Rule calls every high grasp's pour valid; physics labels each pour of a mouthless
    object ``no_opening`` before any rollout, and the ranking does the same."""
    plate = get_object("plate_side")
    assert plate.opening is None
    pour = rank_grasps(_model(lift=1.0), plate, "pour", n=12, top=5, seed=0)
    assert pour["decided"] == "no_opening" and pour["grasps"] == [] and pour["feasible"] == 0
    assert pour["sampled"] > 0
    lift = rank_grasps(_model(lift=1.0), plate, "lift", n=12, top=5, seed=0)
    assert "decided" not in lift and len(lift["grasps"]) == 5  # F decides the lift


def test_refusals():
    record = get_object("glass_tumbler")
    model = _model(1.0)
    with pytest.raises(InputError, match="not trained for 'serve'"):
        check_applicable(model, record, "serve")
    model.card["skipped_actions"] = {"serve": "0 of 9 valid"}
    with pytest.raises(InputError, match="single class: 0 of 9 valid"):
        check_applicable(model, record, "serve")
    paper = _model(1.0)
    paper.schema = SCHEMAS["paper"]
    with pytest.raises(InputError, match="--features geometric"):
        check_applicable(paper, record, "pour")
    check_applicable(paper, get_object("coke_can"), "pour")  # a trained object: fine


def test_a_hand_the_model_never_saw():
    from dataclasses import replace

    from graspsim.assets.grippers import PANDA, TIAGO
    from graspsim.learn.apply import unseen_hand
    from graspsim.learn.features import HandFigures

    tiago, panda = HandFigures.of_spec(TIAGO), HandFigures.of_spec(PANDA)
    old = _model(1.0)  # a card saved before hands: TIAGo's
    assert unseen_hand(old, tiago) is None
    message = unseen_hand(old, panda)
    assert message is not None and "never saw the 'panda'" in message and "tiago" in message
    model = _model(1.0)
    model.card["grippers"] = [panda.to_dict()]
    assert unseen_hand(model, panda) is None and unseen_hand(model, tiago) is not None
    # The same name with other figures (a user hand added again): not the hand it learnt.
    stronger = replace(panda, finger_force_n=140.0)
    message = unseen_hand(model, stronger)
    assert message is not None and "other figures" in message and "140.0 N" in message
