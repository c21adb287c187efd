"""The paper's study on a labelled table: nine classifiers, the three best, their votes.

:func:`train` does, in order:

1. leaves out (and reports) every action whose label has a single class in the data: F cannot
   learn from it, and its scores would mean nothing;
2. splits the rows (:mod:`graspsim.learn.splits`) into fit / validation / test;
3. fits the nine pipelines on *fit* and scores them on *validation*; the three with the best
   validation balanced accuracy (ties: accuracy, then the paper's order) are chosen. The paper
   chose on accuracy; physics labels are unbalanced (a third of grasps pour, four fifths lift),
   so accuracy would reward a classifier for saying the majority label;
4. refits the nine on *train* (fit + validation), builds the hard and the soft vote of the
   three, and scores everything on *test*, which played no part in any choice.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from sklearn.exceptions import ConvergenceWarning
from sklearn.pipeline import Pipeline

from graspsim.errors import InputError
from graspsim.learn.evaluate import report
from graspsim.learn.features import FeatureSchema, get_schema
from graspsim.learn.models import MODEL_NAMES, make_pipeline
from graspsim.learn.splits import Split, make_split
from graspsim.learn.table import LabelledTable
from graspsim.learn.vote import MajorityVote

N_SELECTED = 3


@dataclass
class TrainedModel:
    """The nine fitted pipelines, the chosen three's votes, and the model card describing them."""

    schema: FeatureSchema
    models: dict[str, Pipeline]
    vote: MajorityVote
    soft_vote: MajorityVote
    card: dict = field(default_factory=dict)

    @property
    def selected(self) -> list[str]:
        return self.vote.names

    @property
    def actions(self) -> list[str]:
        return list(self.card["actions"])

    @property
    def known_objects(self) -> list[str]:
        return list(self.card["dataset"]["objects"])

    def classifiers(self) -> dict:
        """Every classifier by its report name: the nine, ``vote`` and ``soft_vote``."""
        return {**self.models, "vote": self.vote, "soft_vote": self.soft_vote}

    def evaluate(self, rows: pd.DataFrame) -> dict:
        """Metrics of the nine and the votes on labelled ``rows`` (the JSON of the issue)."""
        X, y = rows[self.schema.columns], rows["valid"].to_numpy(dtype=int)
        actions = rows["action"].to_numpy()
        result = {
            name: report(y, est.predict(X), actions) for name, est in self.classifiers().items()
        }
        return {
            "selected": self.selected,
            "models": {name: result[name] for name in self.models},
            "vote": result["vote"],
            "soft_vote": result["soft_vote"],
        }


def _fit(name: str, schema: FeatureSchema, seed: int, X: pd.DataFrame, y: np.ndarray) -> Pipeline:
    with warnings.catch_warnings():
        # LDA on constant-per-object columns and LinearSVC near a separable set warn; the
        # scores on held-out rows are what count.
        warnings.simplefilter("ignore", ConvergenceWarning)
        warnings.simplefilter("ignore", UserWarning)
        return make_pipeline(name, schema, seed).fit(X, y)


def _check_two_classes(y: np.ndarray, part: str, split: str) -> None:
    if len(np.unique(y)) < 2:
        raise InputError(
            f"the {part} part of the {split} split holds only "
            f"{'valid' if y.size and y[0] else 'invalid'} rows: more data is needed"
        )


def select(validation: dict[str, dict], k: int = N_SELECTED) -> list[str]:
    """The ``k`` best by validation balanced accuracy, then accuracy, then the paper's order."""
    order = {name: i for i, name in enumerate(MODEL_NAMES)}
    ranked = sorted(
        validation,
        key=lambda n: (-validation[n]["balanced_accuracy"], -validation[n]["accuracy"], order[n]),
    )
    return ranked[:k]


def train(
    table: LabelledTable,
    features: str = "paper",
    split: str = "random",
    seed: int = 0,
    test_groups=None,
) -> tuple[TrainedModel, dict]:
    """Run the study on ``table``; return the trained model and the test report (the JSON).

    ``test_groups`` fixes which groups (objects, families) are the test part, see
    :func:`~graspsim.learn.splits.make_split`.
    """
    schema = get_schema(features)
    skipped = table.single_class_actions()
    if len(skipped) == len(table.actions):
        raise InputError(
            "every action has a single class in this dataset ("
            + "; ".join(f"{a}: {why}" for a, why in skipped.items())
            + "): nothing to learn"
        )
    table = table.without_actions(list(skipped))
    rows = table.rows
    parts: Split = make_split(rows, split, seed, test_groups=test_groups)
    X, y = rows[schema.columns], table.labels
    for part in ("fit", "validation", "test"):
        _check_two_classes(y[getattr(parts, part)], part, split)

    fit_X, fit_y = X.iloc[parts.fit], y[parts.fit]
    val_X, val_y, val_actions = (
        X.iloc[parts.validation],
        y[parts.validation],
        rows["action"].to_numpy()[parts.validation],
    )
    validation = {}
    for name in MODEL_NAMES:
        model = _fit(name, schema, seed, fit_X, fit_y)
        validation[name] = report(val_y, model.predict(val_X), val_actions)
    selected = select(validation)

    train_X, train_y = X.iloc[parts.train], y[parts.train]
    models = {name: _fit(name, schema, seed, train_X, train_y) for name in MODEL_NAMES}
    chosen = [(name, models[name]) for name in selected]
    trained = TrainedModel(
        schema=schema,
        models=models,
        vote=MajorityVote.of_fitted(chosen, "hard"),
        soft_vote=MajorityVote.of_fitted(chosen, "soft"),
    )
    test_rows = rows.iloc[parts.test]
    result = {"split": split, "features": features, "seed": seed, **trained.evaluate(test_rows)}
    result["validation"] = {
        name: {m: validation[name][m] for m in ("accuracy", "balanced_accuracy")}
        for name in MODEL_NAMES
    }
    result["skipped_actions"] = skipped
    trained.card = {
        "actions": list(table.actions),
        "skipped_actions": skipped,
        "dataset": {
            "sha256": table.sha256,
            "objects": table.objects,
            "families": table.families,
            "grasps": int(rows["grasp"].nunique()),
            "rows": int(len(rows)),
        },
        "features": {**schema.to_dict(), "hash": schema.hash},
        "split": parts.to_dict(rows),
        "seed": seed,
        "selected": selected,
        "metrics": result,
    }
    return trained, result
