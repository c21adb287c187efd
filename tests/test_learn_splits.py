"""Splits keep grasps, objects and families whole across fit, validation and test."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from graspsim.errors import InputError
from graspsim.learn.splits import GROUP_COLUMN, SPLITS, make_split, validation_folds


@pytest.fixture(scope="module")
def rows() -> pd.DataFrame:
    """12 objects in 4 families, 10 grasps each, 3 actions per grasp; grasps by two hands."""
    objects = [f"obj{i}" for i in range(12)]
    families = {name: f"fam{i % 4}" for i, name in enumerate(objects)}
    grasp = np.repeat(np.arange(120), 3)
    obj = np.repeat(np.repeat(objects, 10), 3)
    return pd.DataFrame(
        {
            "grasp": grasp,
            "object": obj,
            "family": [families[o] for o in obj],
            "gripper": np.where(grasp % 10 < 5, "tiago", "panda"),
            "action": np.tile(["lift", "pour", "push"], 120),
        }
    )


def _with_hands(rows: pd.DataFrame, hands: list[str]) -> pd.DataFrame:
    return rows.assign(gripper=np.asarray(hands)[rows["grasp"].to_numpy() % len(hands)])


@pytest.mark.parametrize("kind", SPLITS)
def test_parts_cover_every_row_once_and_share_no_group(rows, kind):
    split = make_split(rows, kind, seed=3)
    parts = [split.fit, split.validation, split.test]
    assert sorted(np.concatenate(parts).tolist()) == list(range(len(rows)))
    assert all(len(part) for part in parts)
    column = GROUP_COLUMN[kind]
    groups = [set(rows[column].to_numpy()[part]) for part in parts]
    assert not groups[0] & groups[2] and not groups[1] & groups[2]
    # Validation holds out its own groups (the gripper split of two hands: grasps).
    inner = [set(rows[split.validation_column].to_numpy()[part]) for part in parts[:2]]
    assert not inner[0] & inner[1]
    # No grasp is ever split, whatever the kind: its actions travel together.
    grasps = [set(rows["grasp"].to_numpy()[part]) for part in parts]
    assert not grasps[0] & grasps[1] and not grasps[0] & grasps[2] and not grasps[1] & grasps[2]
    assert np.array_equal(split.train, np.sort(np.concatenate([split.fit, split.validation])))


def test_sizes_follow_the_fractions(rows):
    split = make_split(rows, "object", seed=0)
    assert len(set(split.groups(rows, "test"))) == 3  # ceil(0.2 * 12)
    assert len(set(split.groups(rows, "validation"))) == 2  # ceil(0.2 * 9)
    random = make_split(rows, "random", seed=0)
    assert len(random.test) == 3 * 24


def test_seeded(rows):
    a, b = make_split(rows, "family", seed=1), make_split(rows, "family", seed=1)
    assert np.array_equal(a.test, b.test) and np.array_equal(a.validation, b.validation)
    others = {tuple(make_split(rows, "object", seed=s).test) for s in range(5)}
    assert len(others) > 1


def test_too_few_groups_and_unknown_kind(rows):
    two = rows[rows["family"].isin(["fam0", "fam1"])]
    with pytest.raises(InputError, match="at least 3 families"):
        make_split(two, "family")
    with pytest.raises(InputError, match="unknown split"):
        make_split(rows, "by_colour")


def test_card_names_the_held_out_groups(rows):
    split = make_split(rows, "object", seed=0)
    card = split.to_dict(rows)
    assert card["kind"] == "object" and card["seed"] == 0
    assert set(card["test_objects"]) == set(split.groups(rows, "test"))
    assert sum(card["rows"].values()) == len(rows)


def test_fixed_test_groups(rows):
    split = make_split(rows, "object", seed=0, test_groups=["obj3", "obj7"])
    assert set(split.groups(rows, "test")) == {"obj3", "obj7"}
    assert not {"obj3", "obj7"} & set(split.groups(rows, "fit") + split.groups(rows, "validation"))
    with pytest.raises(InputError, match="no test part"):
        make_split(rows, "object", test_groups=["no_such_object"])


def test_the_gripper_split_holds_one_hand_out(rows):
    for seed in range(4):
        split = make_split(rows, "gripper", seed=seed)
        (held_out,) = set(split.groups(rows, "test"))
        trained = set(split.groups(rows, "fit")) | set(split.groups(rows, "validation"))
        assert trained == {"tiago", "panda"} - {held_out}
        # One hand left to train on: validation is drawn from its grasps.
        card = split.to_dict(rows)
        assert card["validation_by"] == "grasp" and card["test_grippers"] == [held_out]
        assert len(split.validation) and len(split.fit)
    assert {make_split(rows, "gripper", seed=s).groups(rows, "test")[0] for s in range(8)} == {
        "tiago",
        "panda",
    }  # the seed draws which hand
    fixed = make_split(rows, "gripper", seed=0, test_groups=["panda"])
    assert set(fixed.groups(rows, "test")) == {"panda"}


def test_many_hands_validate_on_a_hand_of_their_own(rows):
    four = _with_hands(rows, ["tiago", "panda", "robotiq_2f85", "rethink"])
    split = make_split(four, "gripper", seed=0)
    parts = [set(split.groups(four, part)) for part in ("fit", "validation", "test")]
    assert [len(p) for p in parts] == [2, 1, 1] and not (parts[0] & parts[1])
    assert "validation_by" not in split.to_dict(four)
    three = _with_hands(rows, ["tiago", "panda", "robotiq_2f85"])
    split = make_split(three, "gripper", seed=0)
    assert split.to_dict(three)["validation_by"] == "grasp"  # fit keeps both training hands
    assert len(set(split.groups(three, "fit"))) == 2


def test_one_hand_cannot_be_held_out(rows):
    with pytest.raises(InputError, match=r"at least 2 hands; the data has 1 \(tiago\)"):
        make_split(rows.assign(gripper="tiago"), "gripper")
    with pytest.raises(InputError, match="needs a 'gripper' column"):
        make_split(rows.drop(columns="gripper"), "gripper")
    with pytest.raises(InputError, match="no test part"):
        make_split(rows, "gripper", test_groups=["robotiq_2f85"])


@pytest.mark.parametrize("kind", ["object", "family", "random"])
def test_validation_folds_validate_every_training_group_once(rows, kind):
    split = make_split(rows, kind, seed=2)
    folds = validation_folds(rows, split, 3)
    assert len(folds) == 3
    column = GROUP_COLUMN[kind]
    held = np.concatenate([validation for _, validation in folds])
    assert sorted(held.tolist()) == split.train.tolist()  # each training row validated once
    for fit, validation in folds:
        assert sorted(np.concatenate([fit, validation]).tolist()) == split.train.tolist()
        fit_groups = set(rows[column].to_numpy()[fit])
        assert not fit_groups & set(rows[column].to_numpy()[validation])
        assert not fit_groups & set(rows[column].to_numpy()[split.test])


def test_one_validation_fold_is_the_splits_own_draw_and_too_many_are_refused(rows):
    split = make_split(rows, "family", seed=0)
    ((fit, validation),) = validation_folds(rows, split, 1)
    assert np.array_equal(fit, split.fit) and np.array_equal(validation, split.validation)
    with pytest.raises(InputError, match="4 validation folds need 4 training families"):
        validation_folds(rows, split, 4)  # 4 families: one is the test part
