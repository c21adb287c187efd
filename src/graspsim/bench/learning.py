"""Learning throughput: classifying (grasp, action) rows with the vote of three fitted models.

The three are the paper's (gradient boosting, decision tree, random forest), fitted here on the
geometric features of the synthetic rule-labelled table (:mod:`graspsim.learn.synthetic`, no
physics, seconds). Measured in one run, back to back:

- ``vote_seconds`` / ``vote_rows_per_s``: the hard vote over ``vote_rows`` = 100,000 rows
  (the issue's target: under a second); ``vote_soft_seconds``: the soft vote over the same rows;
- ``vote_models_seconds``: the three pipelines' own ``predict`` over the same rows, one after
  another, and ``vote_overhead_ratio = vote_seconds / vote_models_seconds`` (1.0 = the vote
  costs nothing beyond its three models);
- ``vote_feature_grasps_per_s``: geometric features computed from poses of ``object_name``
  (``trials`` x 10 random poses about it, 120 when ``trials`` is None; the closing width
  dominates).

Wall time (``perf_counter``), as the issue's target is stated; the quick run measures the same.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.bench.progress import Report
from graspsim.learn.features import SCHEMAS, grasp_columns
from graspsim.learn.models import make_pipeline
from graspsim.learn.shape import ObjectShape
from graspsim.learn.synthetic import make_dataset
from graspsim.learn.table import LabelledTable
from graspsim.learn.vote import MajorityVote

ROWS = 100_000
PAPER_THREE = ("GradientBoostingClassifier", "DecisionTreeClassifier", "RandomForestClassifier")


def _timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def run(
    object_name: str | None = None,
    *,
    trials: int | None = None,
    seed: int = 0,
    quick: bool = False,
    report: Report | None = None,
) -> dict[str, Any]:
    """The figures above; ``object_name``: the object (the first of a comma list; coke_can);
    ``quick`` changes nothing here (seconds either way)."""
    object_name = (object_name or "coke_can").split(",")[0]
    trials = 12 if trials is None else trials
    report = report or (lambda done, total, what: None)
    schema = SCHEMAS["geometric"]
    table = LabelledTable.from_dataset(make_dataset(grasps_per_object=60, seed=seed))
    X, y = table.rows[schema.columns], table.labels
    fitted = [(name, make_pipeline(name, schema, seed).fit(X, y)) for name in PAPER_THREE]
    report(1, 3, "the three classifiers fitted")
    hard = MajorityVote.of_fitted(fitted, "hard")
    soft = MajorityVote.of_fitted(fitted, "soft")
    rows = X.iloc[np.random.default_rng(seed).integers(0, len(X), ROWS)].reset_index(drop=True)

    vote_s = _timed(lambda: hard.predict(rows))
    soft_s = _timed(lambda: soft.predict(rows))
    models_s = sum(_timed(lambda m=model: m.predict(rows)) for _, model in fitted)
    report(2, 3, f"votes over {ROWS} rows")

    record = get_object(object_name)
    rng = np.random.default_rng(seed)
    low, high = record.mesh.bounds
    n_poses = 10 * trials
    poses = np.column_stack(
        [rng.uniform(low, high, (n_poses, 3)), Rotation.random(n_poses, random_state=rng).as_quat()]
    )
    shape = ObjectShape.from_record(record)
    feature_s = _timed(lambda: grasp_columns(shape, poses))
    report(3, 3, f"features of {n_poses} grasps")
    return {
        "vote_rows": ROWS,
        "vote_seconds": round(vote_s, 4),
        "vote_rows_per_s": round(ROWS / vote_s),
        "vote_soft_seconds": round(soft_s, 4),
        "vote_models_seconds": round(models_s, 4),
        "vote_overhead_ratio": round(vote_s / models_s, 3),
        "vote_feature_grasps_per_s": round(n_poses / feature_s, 1),
    }
