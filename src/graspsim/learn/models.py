"""The paper's nine classifiers, each a scikit-learn pipeline that encodes and scales its own input.

Every pipeline starts with a :class:`~sklearn.compose.ColumnTransformer` over the schema's named
columns: numbers are standardised, names are label-encoded (the paper's scheme: each name a
number; a name never seen in training becomes -1) or one-hot encoded. The encoders and scalers
are fitted inside the pipeline, on the training rows only, so nothing leaks from the test rows.

Hyper-parameters are scikit-learn's defaults, as in the paper, except fixed seeds and enough
iterations for the linear solvers to converge on standardised features; the random forest
grows and asks its trees on every core (its predictions do not depend on how many).
"""

from __future__ import annotations

from collections.abc import Callable

from sklearn.base import ClassifierMixin
from sklearn.compose import ColumnTransformer
from sklearn.discriminant_analysis import LinearDiscriminantAnalysis
from sklearn.ensemble import GradientBoostingClassifier, RandomForestClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import BernoulliNB, GaussianNB
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import OneHotEncoder, OrdinalEncoder, StandardScaler
from sklearn.svm import LinearSVC
from sklearn.tree import DecisionTreeClassifier

from graspsim.learn.features import FeatureSchema

# The paper's nine (Sec. III-B), in its order, under their scikit-learn class names.
CLASSIFIERS: dict[str, Callable[[int], ClassifierMixin]] = {
    "GradientBoostingClassifier": lambda seed: GradientBoostingClassifier(random_state=seed),
    "GaussianNB": lambda seed: GaussianNB(),
    "LinearDiscriminantAnalysis": lambda seed: LinearDiscriminantAnalysis(),
    "KNeighborsClassifier": lambda seed: KNeighborsClassifier(),
    "DecisionTreeClassifier": lambda seed: DecisionTreeClassifier(random_state=seed),
    "BernoulliNB": lambda seed: BernoulliNB(),
    "LinearSVC": lambda seed: LinearSVC(random_state=seed, max_iter=10_000),
    "RandomForestClassifier": lambda seed: RandomForestClassifier(random_state=seed, n_jobs=-1),
    "LogisticRegression": lambda seed: LogisticRegression(max_iter=2_000),
}
MODEL_NAMES = tuple(CLASSIFIERS)


def preprocessor(schema: FeatureSchema) -> ColumnTransformer:
    """Scale the numbers; encode the names as the schema says (fitted on training rows only)."""
    if schema.encoding == "ordinal":
        names = Pipeline(
            [
                ("label", OrdinalEncoder(handle_unknown="use_encoded_value", unknown_value=-1)),
                ("scale", StandardScaler()),
            ]
        )
    else:
        names = OneHotEncoder(handle_unknown="ignore", sparse_output=False)
    return ColumnTransformer(
        [
            ("numbers", StandardScaler(), list(schema.numeric)),
            ("names", names, list(schema.categorical)),
        ],
        verbose_feature_names_out=False,
    )


def make_pipeline(name: str, schema: FeatureSchema, seed: int = 0) -> Pipeline:
    """The unfitted pipeline of classifier ``name`` over ``schema``'s columns."""
    return Pipeline([("features", preprocessor(schema)), ("classifier", CLASSIFIERS[name](seed))])
