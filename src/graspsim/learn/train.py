"""The paper's study on a labelled table: nine classifiers, the three best, their votes.

:func:`train` does, in order:

1. leaves out (and reports) every action whose label has a single class in the data: F cannot
   learn from it, and its scores would mean nothing;
2. splits the rows (:mod:`graspsim.learn.splits`) into fit / validation / test;
3. fits the nine pipelines on *fit* and scores them on *validation*; the three with the best
   validation balanced accuracy (ties: accuracy, then the paper's order) are chosen. The paper
   chose on accuracy; physics labels are unbalanced (a third of grasps pour, four fifths lift),
   so accuracy would reward a classifier for saying the majority label. With
   ``validation_folds`` K > 1 the nine are scored on the pooled predictions of K folds of the
   train part's groups instead (:func:`~graspsim.learn.splits.validation_folds`);
4. refits the nine on *train* (fit + validation), builds the hard and the soft vote of the
   three, and scores everything on *test*, which played no part in any choice.

**The robust target** (a table of ``target="robust"``): the label is whether a grasp's success
rate ``r = s / n`` over its perturbed worlds reaches the threshold θ
(``perturbation.valid_threshold``, 0.8), and ``r`` says how sure that label is. The nine are
classifiers, so the rate enters as a **sample weight**, not a soft target (a soft target would
need regressors, i.e. other models than the paper's). A row's confidence is how far its rate lies
from the threshold, as a share of the way to certainty on its side:

    c = (θ - r) / θ        if r < θ   (invalid: 1 at r = 0)
    c = (r - θ) / (1 - θ)  if r >= θ  (valid: 1 at r = 1)

so a grasp on the threshold tells little (6 of 8 at θ = 0.8: c = 0.06; 7 of 8: 0.38) and one
that never or always works tells all; at θ = 0.5 it is ``|2 r - 1|``. The number of worlds does
not enter: adaptive K (``sim.perturb.StoppingRule``) stops a grasp's worlds once its verdict is
decided, so a 2-of-2 grasp is as decided as an 8-of-8 one (a Beta posterior would call it a coin
flip at θ = 0.8). The weights are normalised within each class, ``w_i = c_i / mean_{j: y_j =
y_i} c_j``, so each class keeps the weight of its row count, as unweighted training gives it, and
confidence only says which rows of a class to trust; a row with no trials weighs 0. Seven of the
nine take ``sample_weight`` in ``fit`` (through the pipeline: ``fit(X, y,
classifier__sample_weight=w)``); ``LinearDiscriminantAnalysis`` and ``KNeighborsClassifier`` do
not and are trained unweighted (:func:`weighted_models` lists which). Choice and scores use the
plain labels: the question is how often F is right.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from sklearn.exceptions import ConvergenceWarning
from sklearn.pipeline import Pipeline
from sklearn.utils.validation import has_fit_parameter

from graspsim.assets.grippers import DEFAULT_GRIPPER
from graspsim.errors import InputError
from graspsim.learn.evaluate import report
from graspsim.learn.features import FeatureSchema, HandFigures, get_schema
from graspsim.learn.models import CLASSIFIERS, MODEL_NAMES, make_pipeline
from graspsim.learn.splits import Split, make_split, validation_folds
from graspsim.learn.table import LabelledTable
from graspsim.learn.vote import MajorityVote

N_SELECTED = 3
WEIGHTINGS = ("confidence", "none")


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
    def target(self) -> str:
        """The label F learnt: ``nominal`` or ``robust`` (cards without one: ``nominal``)."""
        return str(self.card.get("target", "nominal"))

    @property
    def known_objects(self) -> list[str]:
        return list(self.card["dataset"]["objects"])

    @property
    def known_hands(self) -> list[HandFigures | str]:
        """The hands whose rows trained the models (the card's ``grippers``): their figures, or
        a bare name where a card saved before hands has none (such a model learnt TIAGo's)."""
        hands = self.card.get("grippers")
        if not hands:
            return [DEFAULT_GRIPPER.name]
        return [
            HandFigures.from_dict(hand) if "finger_length_m" in hand else str(hand["name"])
            for hand in hands
        ]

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


def weighted_models() -> list[str]:
    """The classifiers whose ``fit`` takes ``sample_weight`` (the others train unweighted)."""
    return [n for n in MODEL_NAMES if has_fit_parameter(CLASSIFIERS[n](0), "sample_weight")]


def label_confidence(successes: np.ndarray, trials: np.ndarray, threshold: float) -> np.ndarray:
    """``c`` of the module docstring: ``(θ - r) / θ`` below the threshold, ``(r - θ) / (1 - θ)``
    at or above it, with ``r = successes / trials``; 0 where no trial ran."""
    s, n = np.asarray(successes, dtype=float), np.asarray(trials, dtype=float)
    rate = np.divide(s, n, out=np.zeros_like(s), where=n > 0)
    below = (threshold - rate) / threshold if threshold > 0 else np.zeros_like(rate)
    above = (rate - threshold) / (1.0 - threshold) if threshold < 1 else np.ones_like(rate)
    return np.where(n > 0, np.where(rate < threshold, below, above), 0.0)


def robust_weights(rows: pd.DataFrame, threshold: float) -> np.ndarray:
    """Each row's :func:`label_confidence`, normalised to mean 1 within its class of ``valid``
    (a class whose rows all have confidence 0 keeps weight 1: nothing tells them apart)."""
    confidence = label_confidence(rows["robust_successes"], rows["robust_trials"], threshold)
    valid = rows["valid"].to_numpy(dtype=bool)
    weights = np.ones(len(rows))
    for cls in (False, True):
        mask = valid == cls
        mean = confidence[mask].mean() if mask.any() else 0.0
        if mean > 0:
            weights[mask] = confidence[mask] / mean
    return weights


def _fit(
    name: str,
    schema: FeatureSchema,
    seed: int,
    X: pd.DataFrame,
    y: np.ndarray,
    weights: np.ndarray | None = None,
) -> Pipeline:
    pipeline = make_pipeline(name, schema, seed)
    routed = {}
    if weights is not None and has_fit_parameter(
        pipeline.named_steps["classifier"], "sample_weight"
    ):
        routed["classifier__sample_weight"] = weights
    with warnings.catch_warnings():
        # LDA on constant-per-object columns and LinearSVC near a separable set warn; the
        # scores on held-out rows are what count.
        warnings.simplefilter("ignore", ConvergenceWarning)
        warnings.simplefilter("ignore", UserWarning)
        return pipeline.fit(X, y, **routed)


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
    weighting: str = "confidence",
    folds: int = 1,
) -> tuple[TrainedModel, dict]:
    """Run the study on ``table``; return the trained model and the test report (the JSON).

    ``test_groups`` fixes which groups (objects, families, hands) are the test part, see
    :func:`~graspsim.learn.splits.make_split`. The report's ``grippers`` says which hands
    trained the models and which the test part holds; the card's ``grippers`` keeps the trained
    hands' figures (:mod:`graspsim.learn.persist`). F learns ``table.target``'s label; for the
    robust target ``weighting`` ``confidence`` weighs rows by :func:`robust_weights`, ``none``
    not at all (a nominal table is never weighted). ``folds``: the validation folds the three
    are chosen on (1: the split's one validation part, as the paper).
    """
    if weighting not in WEIGHTINGS:
        raise InputError(f"unknown weighting {weighting!r} (choose from {', '.join(WEIGHTINGS)})")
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
    fold_parts = validation_folds(rows, parts, folds)
    held = np.concatenate([val for _, val in fold_parts])  # every fold's validation rows
    for fit, _ in fold_parts:
        _check_two_classes(y[fit], "fit", split)
    _check_two_classes(y[held], "validation", split)
    _check_two_classes(y[parts.test], "test", split)
    weighted = table.target == "robust" and weighting == "confidence"

    def weights(part: np.ndarray) -> np.ndarray | None:
        # Normalised within the part's classes: the part is what the classifier is fitted on.
        return robust_weights(rows.iloc[part], table.valid_threshold) if weighted else None

    actions = rows["action"].to_numpy()
    validation = {}
    for name in MODEL_NAMES:
        predicted = np.concatenate([
            _fit(name, schema, seed, X.iloc[fit], y[fit], weights(fit)).predict(X.iloc[val])
            for fit, val in fold_parts
        ])  # fmt: skip
        validation[name] = report(y[held], predicted, actions[held])
    selected = select(validation)

    train_X, train_y = X.iloc[parts.train], y[parts.train]
    train_w = weights(parts.train)
    models = {name: _fit(name, schema, seed, train_X, train_y, train_w) for name in MODEL_NAMES}
    chosen = [(name, models[name]) for name in selected]
    trained = TrainedModel(
        schema=schema,
        models=models,
        vote=MajorityVote.of_fitted(chosen, "hard"),
        soft_vote=MajorityVote.of_fitted(chosen, "soft"),
    )
    test_rows = rows.iloc[parts.test]
    result = {
        "split": split,
        "features": features,
        "seed": seed,
        "target": table.target,
        **trained.evaluate(test_rows),
    }
    result["weighting"] = _weighting_card(table, weighted)
    result["validation"] = {
        name: {m: validation[name][m] for m in ("accuracy", "balanced_accuracy")}
        for name in MODEL_NAMES
    }
    result["validation_folds"] = folds
    result["skipped_actions"] = skipped
    # The hands the saved models learnt from: the train part's (a held-out hand is not one).
    train_rows = rows.iloc[parts.train]
    result["grippers"] = {
        "trained": [h["name"] for h in _trained_hands(table, train_rows)],
        "test": list(dict.fromkeys(test_rows["gripper"])),
    }
    result["warnings"] = _hand_warnings(schema, table)
    trained.card = {
        "target": table.target,
        "weighting": result["weighting"],
        "actions": list(table.actions),
        "skipped_actions": skipped,
        "dataset": {
            "sha256": table.sha256,
            "objects": table.objects,
            "families": table.families,
            "grasps": int(rows["grasp"].nunique()),
            "rows": int(len(rows)),
            "grippers": list(dict.fromkeys(rows["gripper"])),
        },
        "grippers": _trained_hands(table, train_rows),
        "features": {**schema.to_dict(), "hash": schema.hash},
        "split": parts.to_dict(rows),
        "seed": seed,
        "selected": selected,
        "metrics": result,
    }
    return trained, result


def _trained_hands(table: LabelledTable, train_rows: pd.DataFrame) -> list[dict]:
    """The card's ``grippers``: each hand of the train part, its figures (where the table has
    them) and how many of its grasps the models learnt from, in the file's order."""
    figures = {hand.name: hand.to_dict() for hand in table.hands}
    names = list(dict.fromkeys([*table.grippers, *train_rows["gripper"]]))
    grasps = train_rows.groupby("gripper")["grasp"].nunique()
    return [
        {**figures.get(name, {"name": name}), "grasps": int(grasps[name])}
        for name in names
        if name in grasps.index
    ]


def _hand_warnings(schema: FeatureSchema, table: LabelledTable) -> list[str]:
    """What the report should say about the hands: a schema without hand columns pools them."""
    hands = list(dict.fromkeys(table.rows["gripper"]))
    if len(hands) > 1 and not any(c in schema.columns for c in ("stroke_m", "gripper")):
        return [
            f"the {schema.id!r} features do not encode the hand: F pools "
            f"{', '.join(hands)} (--features geometric tells them apart)"
        ]
    return []


def _weighting_card(table: LabelledTable, weighted: bool) -> dict:
    """How the rows were weighted, as the report and the model card say it."""
    if not weighted:
        return {"scheme": "none"}
    names = weighted_models()
    return {
        "scheme": "confidence",
        "valid_threshold": table.valid_threshold,
        "weighted": names,
        "unweighted": [n for n in MODEL_NAMES if n not in names],
    }
