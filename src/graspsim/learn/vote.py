"""The paper's multi-model classifier: a vote of the three best classifiers (Sec. III-C).

``hard`` (the paper's): a row is valid iff more than half of the estimators say valid, i.e. at
least 2 of 3. ``soft``: valid iff the mean of their scores ``s_i = P_i(valid)`` is at least 0.5.
A classifier without probabilities (``LinearSVC``) scores ``1 / (1 + exp(-margin))``.

:class:`MajorityVote` is a scikit-learn estimator (``fit`` fits clones, as ``VotingClassifier``
does); :meth:`MajorityVote.of_fitted` wraps classifiers fitted already, which is how training
builds it after choosing the three. Labels are 0 (invalid) and 1 (valid).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone

VOTINGS = ("hard", "soft")


def positive_score(estimator, X) -> np.ndarray:
    """``P(valid)`` of each row, or the logistic of the margin for a classifier without it."""
    if hasattr(estimator, "predict_proba"):
        proba = estimator.predict_proba(X)
        return proba[:, list(estimator.classes_).index(1)]
    return 1.0 / (1.0 + np.exp(-estimator.decision_function(X)))


class MajorityVote(ClassifierMixin, BaseEstimator):
    """Vote of ``estimators`` (a list of ``(name, estimator)``); ``voting`` ``"hard"|"soft"``."""

    def __init__(self, estimators: Sequence[tuple[str, object]], voting: str = "hard"):
        self.estimators = estimators
        self.voting = voting

    def fit(self, X, y):
        if self.voting not in VOTINGS:
            raise ValueError(f"voting must be one of {VOTINGS}, got {self.voting!r}")
        self.estimators_ = [clone(estimator).fit(X, y) for _, estimator in self.estimators]
        self.classes_ = np.array([0, 1])
        return self

    @classmethod
    def of_fitted(cls, estimators: Sequence[tuple[str, object]], voting: str = "hard"):
        """The vote of classifiers that are fitted already (nothing is refitted)."""
        if voting not in VOTINGS:
            raise ValueError(f"voting must be one of {VOTINGS}, got {voting!r}")
        vote = cls(list(estimators), voting)
        vote.estimators_ = [estimator for _, estimator in estimators]
        vote.classes_ = np.array([0, 1])
        return vote

    @property
    def names(self) -> list[str]:
        return [name for name, _ in self.estimators]

    def votes(self, X) -> np.ndarray:
        """(n, k) 0/1: each estimator's verdict on each row."""
        return np.column_stack([np.asarray(e.predict(X), dtype=int) for e in self.estimators_])

    def scores(self, X) -> np.ndarray:
        """(n, k): each estimator's score of each row being valid."""
        return np.column_stack([positive_score(e, X) for e in self.estimators_])

    def valid_score(self, X) -> np.ndarray:
        """(n,): the hard vote's share of valid verdicts, or the soft vote's mean score."""
        return (self.votes(X) if self.voting == "hard" else self.scores(X)).mean(axis=1)

    def predict(self, X) -> np.ndarray:
        if self.voting == "hard":
            votes = self.votes(X)
            return (2 * votes.sum(axis=1) > votes.shape[1]).astype(int)
        return (self.scores(X).mean(axis=1) >= 0.5).astype(int)

    def predict_proba(self, X) -> np.ndarray:
        valid = self.valid_score(X)
        return np.column_stack([1.0 - valid, valid])
