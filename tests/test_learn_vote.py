"""The multi-model classifier: valid iff at least 2 of 3 say so (hard), or mean P(valid) >= 0.5."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.svm import LinearSVC
from sklearn.tree import DecisionTreeClassifier

from graspsim.learn.vote import MajorityVote, positive_score


class Fixed(ClassifierMixin, BaseEstimator):
    """Says P(valid) = ``p`` for every row (valid iff p >= 0.5)."""

    def __init__(self, p: float = 0.5):
        self.p = p

    def fit(self, X, y):
        self.classes_ = np.array([0, 1])
        return self

    def predict_proba(self, X):
        n = len(X)
        return np.column_stack([np.full(n, 1 - self.p), np.full(n, self.p)])

    def predict(self, X):
        return (self.predict_proba(X)[:, 1] >= 0.5).astype(int)


X = np.zeros((4, 2))


@pytest.mark.parametrize("verdicts", list(itertools.product([0, 1], repeat=3)))
def test_hard_vote_is_at_least_two_of_three(verdicts):
    voters = [(f"m{i}", Fixed(0.9 if v else 0.1).fit(X, None)) for i, v in enumerate(verdicts)]
    vote = MajorityVote.of_fitted(voters, "hard")
    expected = int(sum(verdicts) >= 2)
    assert vote.predict(X).tolist() == [expected] * len(X)
    assert vote.predict_proba(X)[0, 1] == pytest.approx(sum(verdicts) / 3)


def test_soft_vote_averages_probabilities_and_can_disagree_with_hard():
    voters = [("a", Fixed(0.95)), ("b", Fixed(0.4)), ("c", Fixed(0.4))]
    voters = [(n, e.fit(X, None)) for n, e in voters]
    hard = MajorityVote.of_fitted(voters, "hard")
    soft = MajorityVote.of_fitted(voters, "soft")
    assert hard.predict(X).tolist() == [0] * 4  # one of three says valid
    assert soft.predict(X).tolist() == [1] * 4  # mean 0.583
    assert soft.predict_proba(X)[0, 1] == pytest.approx((0.95 + 0.4 + 0.4) / 3)
    assert hard.names == ["a", "b", "c"]


def test_classifier_without_probabilities_scores_its_margin():
    rng = np.random.default_rng(0)
    features = rng.normal(size=(200, 2))
    labels = (features[:, 0] > 0).astype(int)
    svc = LinearSVC().fit(features, labels)
    score = positive_score(svc, features)
    assert np.all((score > 0) & (score < 1))
    assert np.array_equal(score > 0.5, svc.decision_function(features) > 0)
    soft = MajorityVote.of_fitted([("svc", svc), ("t1", Fixed(0.5).fit(X, None))], "soft")
    assert soft.predict(features).shape == (200,)


def test_is_a_scikit_learn_estimator():
    rng = np.random.default_rng(1)
    features = rng.normal(size=(300, 3))
    labels = (features[:, 0] + features[:, 1] > 0).astype(int)
    voters = [(f"tree{i}", DecisionTreeClassifier(max_depth=3, random_state=i)) for i in range(3)]
    vote = MajorityVote(voters, "hard").fit(features, labels)
    assert not hasattr(voters[0][1], "tree_")  # fit fits clones, as VotingClassifier does
    assert vote.score(features, labels) > 0.9
    assert clone(vote).get_params()["voting"] == "hard"
    with pytest.raises(ValueError, match="voting"):
        MajorityVote(voters, "loud").fit(features, labels)
