"""The study on a table whose labels follow geometric rules: choice, transfer, report, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.errors import InputError
from graspsim.learn.models import MODEL_NAMES
from graspsim.learn.splits import make_split
from graspsim.learn.synthetic import make_dataset
from graspsim.learn.table import LabelledTable
from graspsim.learn.train import select, train


@pytest.fixture(scope="module")
def table() -> LabelledTable:
    return LabelledTable.from_dataset(make_dataset(grasps_per_object=30, seed=0))


@pytest.fixture(scope="module")
def geometric_object(table):
    return train(table, "geometric", "object", seed=0)


def test_table_has_a_row_per_grasp_and_action(table):
    ds = make_dataset(grasps_per_object=30, seed=0)
    assert len(table.rows) == len(ds.poses) * len(ds.actions)
    pour = table.rows[table.rows["action"] == "pour"]
    assert np.array_equal(pour["valid"].to_numpy(), ds.labels["pour"][pour["grasp"].to_numpy()])
    assert table.actions == ("lift", "pour", "push")


def test_report_shape(geometric_object):
    model, result = geometric_object
    assert result["split"] == "object" and result["features"] == "geometric"
    assert list(result["models"]) == list(MODEL_NAMES)
    assert len(result["selected"]) == 3 and set(result["selected"]) <= set(MODEL_NAMES)
    for figures in [*result["models"].values(), result["vote"], result["soft_vote"]]:
        for metric in ("accuracy", "balanced_accuracy", "precision", "recall", "f1"):
            assert isinstance(figures[metric], float) and 0 <= figures[metric] <= 1
        assert set(figures["per_action"]) == {"lift", "pour", "push"}
    assert model.selected == result["selected"]
    # Test objects are named in the card and none of them was trained on.
    split = model.card["split"]
    assert not set(split["test_objects"]) & (
        set(split["fit_objects"]) | set(split["validation_objects"])
    )


def test_geometric_features_transfer_to_unseen_objects_and_paper_features_do_not(
    table, geometric_object
):
    _, geometric = geometric_object
    _, paper = train(table, "paper", "object", seed=0)
    assert geometric["vote"]["balanced_accuracy"] >= 0.8
    assert geometric["vote"]["balanced_accuracy"] > paper["vote"]["balanced_accuracy"] + 0.05
    # Trees learn the threshold rules; naive Bayes cannot represent them as well.
    trees = ("GradientBoostingClassifier", "DecisionTreeClassifier", "RandomForestClassifier")
    best_tree = max(geometric["models"][n]["balanced_accuracy"] for n in trees)
    assert best_tree >= 0.9 > geometric["models"]["BernoulliNB"]["balanced_accuracy"]


def test_choice_ignores_the_test_part(table):
    """Flip every test label: the choice, the validation scores and the models stay the same."""
    model, result = train(table, "paper", "random", seed=1)
    split = make_split(table.rows, "random", seed=1)
    rows = table.rows.copy()
    rows.loc[split.test, "valid"] = ~rows.loc[split.test, "valid"].to_numpy(dtype=bool)
    flipped = LabelledTable(rows=rows, actions=table.actions, sha256="flipped")
    model_f, result_f = train(flipped, "paper", "random", seed=1)
    assert result_f["selected"] == result["selected"]
    assert result_f["validation"] == result["validation"]
    probe = table.rows[model.schema.columns]
    for name in MODEL_NAMES:
        assert np.array_equal(
            model.models[name].predict(probe), model_f.models[name].predict(probe)
        )
    # ... while the test scores see the flip.
    assert result_f["vote"]["accuracy"] < 0.5 < result["vote"]["accuracy"]


def test_validation_folds_choose_on_every_training_object_and_leave_test_alone(table):
    """K folds score the nine on all the train part's objects: other validation scores than the
    one draw's, the same test part, and the choice still blind to it."""
    _, one = train(table, "geometric", "object", seed=0)
    _, folded = train(table, "geometric", "object", seed=0, folds=3)
    assert folded["validation_folds"] == 3 and one["validation_folds"] == 1
    assert folded["validation"] != one["validation"]
    assert folded["vote"]["rows"] == one["vote"]["rows"]
    assert len(folded["selected"]) == 3
    with pytest.raises(InputError, match="validation folds need"):
        train(table, "geometric", "object", seed=0, folds=len(table.objects))


def test_select_orders_by_validation_balanced_accuracy():
    scores = {name: {"balanced_accuracy": 0.5, "accuracy": 0.5} for name in MODEL_NAMES}
    scores["LinearSVC"] = {"balanced_accuracy": 0.9, "accuracy": 0.1}
    scores["GaussianNB"] = {"balanced_accuracy": 0.8, "accuracy": 0.9}
    scores["BernoulliNB"] = {"balanced_accuracy": 0.8, "accuracy": 0.95}
    assert select(scores) == ["LinearSVC", "BernoulliNB", "GaussianNB"]


def test_single_class_action_is_left_out_and_reported(table):
    rows = table.rows.copy()
    rows.loc[rows["action"] == "push", "valid"] = False
    model, result = train(LabelledTable(rows, table.actions, "x"), "paper", "random", seed=0)
    assert "push" in result["skipped_actions"]
    assert result["skipped_actions"]["push"].startswith("0 of ")
    assert model.actions == ["lift", "pour"]
    assert set(result["vote"]["per_action"]) == {"lift", "pour"}

    rows["valid"] = False
    with pytest.raises(InputError, match="single class"):
        train(LabelledTable(rows, table.actions, "x"), "paper", "random", seed=0)


def test_tables_of_two_datasets_learn_together(table):
    other = LabelledTable.from_dataset(make_dataset(grasps_per_object=5, seed=9))
    both = LabelledTable.concat([table, other])
    assert len(both.rows) == len(table.rows) + len(other.rows)
    assert both.rows.groupby("grasp")["object"].nunique().max() == 1  # ids stay distinct
    assert (
        both.rows["grasp"].nunique()
        == table.rows["grasp"].nunique() + other.rows["grasp"].nunique()
    )


# ------------------------------------------------------------------------------------ hands


@pytest.fixture(scope="module")
def two_hands() -> LabelledTable:
    return LabelledTable.from_dataset(
        make_dataset(grasps_per_object=8, seed=4, grippers=("tiago", "panda"))
    )


def test_the_gripper_split_trains_on_one_hand_and_tests_on_the_other(two_hands):
    from graspsim.assets.grippers import PANDA, TIAGO

    model, result = train(two_hands, "geometric", "gripper", seed=0, test_groups=["panda"])
    assert result["grippers"] == {"trained": ["tiago"], "test": ["panda"]}
    rows = two_hands.rows
    assert result["vote"]["rows"] == int((rows["gripper"] == "panda").sum())  # all of them
    (hand,) = model.card["grippers"]  # the held-out hand was never trained on
    assert hand["name"] == "tiago" and hand["max_opening_m"] == TIAGO.max_opening_m
    assert hand["finger_force_n"] == TIAGO.finger_force_n and hand["finger_length_m"] > 0.05
    assert hand["grasps"] == int(rows.loc[rows["gripper"] == "tiago", "grasp"].nunique())
    assert model.card["dataset"]["grippers"] == ["tiago", "panda"]
    assert model.card["split"]["test_grippers"] == ["panda"]
    assert result["warnings"] == []
    # Trained on both (the random split): the card has both hands and their figures.
    both, _ = train(two_hands, "geometric", "random", seed=0)
    names = [h["name"] for h in both.card["grippers"]]
    assert names == ["tiago", "panda"]
    assert both.card["grippers"][1]["finger_force_n"] == PANDA.finger_force_n
    assert [str(h.name) for h in both.known_hands] == names


def test_paper_features_pool_the_hands_and_say_so(two_hands):
    _, result = train(two_hands, "paper", "random", seed=0)
    assert len(result["warnings"]) == 1 and "pools tiago, panda" in result["warnings"][0]
    one = LabelledTable.from_dataset(make_dataset(grasps_per_object=8, seed=4))
    model, result = train(one, "paper", "random", seed=0)  # one hand: nothing to say
    assert result["warnings"] == [] and [h.name for h in model.known_hands] == ["tiago"]
    del model.card["grippers"]  # a card saved before hands: it learnt TIAGo's
    assert model.known_hands == ["tiago"]
    with pytest.raises(InputError, match="at least 2 hands"):
        train(one, "geometric", "gripper", seed=0)
