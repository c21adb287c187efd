"""Train / validation / test splits of the learning table that keep groups whole.

Four kinds, each a :class:`~sklearn.model_selection.GroupShuffleSplit` over a group column:

- ``random``: the paper's 80/20 split, of grasps rather than rows: all the actions of a grasp
  fall on one side (a row of ``pour`` in test whose ``lift`` row trained the model would leak);
- ``object``: whole objects held out: how F does on objects it never saw;
- ``family``: whole families held out: how F does on kinds of objects it never saw;
- ``gripper``: whole hands held out (a dataset of ``generate --gripper tiago,panda``): how F
  does on a hand it never saw.

The test part is ``test_size`` of the groups; the validation part is ``validation_size`` of the
remaining groups, split the same way (so choosing the three best also measures transfer to
unseen objects under the object split). Models are chosen on validation, never on test.
:func:`validation_folds` turns that one validation draw into K folds over every training group.

Hands are few (two or three), so the gripper split asks for two and holds out whole hands for
validation only when at least three remain to train on (fit then still spans two, and the hand
columns vary in what the nine are fitted on); otherwise validation is drawn from the training
hands' grasps, as the random split draws it (the card says which: ``validation_by``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.model_selection import GroupKFold, GroupShuffleSplit

from graspsim.errors import InputError

GROUP_COLUMN = {"random": "grasp", "object": "object", "family": "family", "gripper": "gripper"}
SPLITS = tuple(GROUP_COLUMN)
PLURAL = {"grasp": "grasps", "object": "objects", "family": "families", "gripper": "grippers"}
# The fewest groups a split needs: hands are few, and the gripper split can validate on grasps.
MIN_GROUPS = {"gripper": 2}
VALIDATION_HANDS = 3  # training hands needed to hold out hands for validation too


@dataclass(frozen=True)
class Split:
    """Row indices of each part: ``fit`` + ``validation`` = ``train``; ``test`` apart."""

    kind: str
    seed: int
    fit: np.ndarray
    validation: np.ndarray
    test: np.ndarray
    validation_column: str | None = None  # the groups validation holds out (None: as test)

    @property
    def train(self) -> np.ndarray:
        return np.sort(np.concatenate([self.fit, self.validation]))

    @property
    def group_column(self) -> str:
        return GROUP_COLUMN[self.kind]

    def groups(self, rows: pd.DataFrame, part: str) -> list:
        """The groups (grasps, objects or families) that lie in ``part`` of ``rows``."""
        return sorted(rows[self.group_column].to_numpy()[getattr(self, part)].tolist())

    def to_dict(self, rows: pd.DataFrame) -> dict:
        """The split as the model card keeps it: kind, seed, and which groups lie where."""
        counts = {part: int(len(getattr(self, part))) for part in ("fit", "validation", "test")}
        out = {"kind": self.kind, "seed": self.seed, "rows": counts}
        if self.kind != "random":
            for part in ("fit", "validation", "test"):
                out[f"{part}_{PLURAL[self.group_column]}"] = sorted(set(self.groups(rows, part)))
        if self.validation_column not in (None, self.group_column):
            out["validation_by"] = self.validation_column
        return out


def _group_split(groups: np.ndarray, size: float, seed: int):
    splitter = GroupShuffleSplit(n_splits=1, test_size=size, random_state=seed)
    return next(splitter.split(np.zeros(len(groups)), groups=groups))


def make_split(
    rows: pd.DataFrame,
    kind: str,
    seed: int = 0,
    *,
    test_size: float = 0.2,
    validation_size: float = 0.2,
    test_groups: Sequence | None = None,
) -> Split:
    """Split ``rows`` (with columns ``grasp``, ``object``, ``family``, and ``gripper`` for the
    gripper split) into fit/validation/test.

    ``test_groups`` holds out exactly those groups instead of drawing them (to compare two
    tables on the same test rows, or to name the hand held out); validation is drawn from the
    rest as usual.
    """
    if kind not in GROUP_COLUMN:
        raise InputError(f"unknown split {kind!r} (choose from {', '.join(SPLITS)})")
    column = GROUP_COLUMN[kind]
    if column not in rows:
        raise InputError(f"the {kind} split needs a {column!r} column in the rows")
    groups = rows[column].to_numpy()
    found = np.unique(groups)
    needed = MIN_GROUPS.get(kind, 3)
    if len(found) < needed:
        what = PLURAL[column]
        if kind == "gripper":
            raise InputError(
                f"the gripper split holds a hand out and needs at least 2 hands; the data has "
                f"{len(found)} ({', '.join(map(str, found))}): generate it with "
                "`graspsim generate --gripper tiago,panda` (or more hands)"
            )
        raise InputError(
            f"the {kind} split needs at least 3 {what} (fit, validation, test), "
            f"the data has {len(found)}"
        )
    if test_groups is None:
        train, test = _group_split(groups, test_size, seed)
    else:
        held_out = np.isin(groups, np.asarray(list(test_groups), dtype=groups.dtype))
        train, test = np.flatnonzero(~held_out), np.flatnonzero(held_out)
        # The gripper split validates on grasps when one hand is left: one hand can train.
        if not test.size or len(np.unique(groups[train])) < (1 if kind == "gripper" else 2):
            raise InputError("the asked test groups leave no test part or too few to train on")
    validation_column = column
    if kind == "gripper" and len(np.unique(groups[train])) < VALIDATION_HANDS:
        validation_column = GROUP_COLUMN["random"]  # too few hands left: validate on grasps
    # A second, independent stream carves the validation groups out of the training groups.
    inner = rows[validation_column].to_numpy()[train]
    fit, validation = _group_split(inner, validation_size, seed + 1)
    return Split(
        kind,
        seed,
        np.sort(train[fit]),
        np.sort(train[validation]),
        np.sort(test),
        validation_column,
    )


def validation_folds(
    rows: pd.DataFrame, parts: Split, k: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The train part in ``k`` folds of its validation groups, each fold's ``(fit, validation)``
    row indices; every training group is validated on once (``k`` = 1: the split's own draw).

    One draw holds out one or two families under the family split, and the three it chooses are
    those that transfer to *them*; ``k`` folds judge transfer to every training group, so the
    choice varies less with the seed. The folds' seed is the validation draw's (``seed + 1``).
    """
    if k < 1:
        raise InputError(f"validation folds must be at least 1, not {k}")
    if k == 1:
        return [(parts.fit, parts.validation)]
    train = parts.train
    column = parts.validation_column or parts.group_column
    groups = rows[column].to_numpy()[train]
    found = len(np.unique(groups))
    if k > found:
        raise InputError(
            f"{k} validation folds need {k} training {PLURAL[column]}; the train part has {found}"
        )
    folds = GroupKFold(n_splits=k, shuffle=True, random_state=parts.seed + 1)
    return [(train[f], train[v]) for f, v in folds.split(np.zeros(len(train)), groups=groups)]
