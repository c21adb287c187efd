"""Scores of classifiers on labelled rows, overall and per action, and the paper's figures.

Metrics of the positive class (``valid``): accuracy, balanced accuracy (the mean of the recall
of valid and of invalid rows, which a classifier that always says "invalid" cannot game when
most grasps fail an action), precision, recall, F1, and the confusion matrix
``[[TN, FP], [FN, TP]]``. A part without valid rows has precision and recall 0, not NaN.

Figures (matplotlib, Agg): the accuracy of the nine and the votes as bars (the paper's Figs. 4
and 5), and the confusion matrices of the three chosen classifiers and the vote (Fig. 6).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from sklearn.metrics import (
    accuracy_score,
    balanced_accuracy_score,
    confusion_matrix,
    f1_score,
    precision_score,
    recall_score,
)

from graspsim.render import pyplot, save_figure

METRICS = ("accuracy", "balanced_accuracy", "precision", "recall", "f1")


def scores(y_true: np.ndarray, y_pred: np.ndarray) -> dict:
    """The metrics of one prediction (plain numbers, rounded to 1e-4), its counts and matrix."""
    y_true = np.asarray(y_true, dtype=int)
    y_pred = np.asarray(y_pred, dtype=int)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a single-class part: sklearn warns, the value stands
        out = {
            "accuracy": accuracy_score(y_true, y_pred),
            "balanced_accuracy": balanced_accuracy_score(y_true, y_pred),
            "precision": precision_score(y_true, y_pred, zero_division=0),
            "recall": recall_score(y_true, y_pred, zero_division=0),
            "f1": f1_score(y_true, y_pred, zero_division=0),
        }
    out = {key: round(float(value), 4) for key, value in out.items()}
    out["rows"] = int(len(y_true))
    out["valid_rows"] = int(y_true.sum())
    out["confusion"] = confusion_matrix(y_true, y_pred, labels=[0, 1]).tolist()
    return out


def report(y_true: np.ndarray, y_pred: np.ndarray, actions: np.ndarray) -> dict:
    """:func:`scores` over all rows, with ``per_action`` the same for each action's rows."""
    out = scores(y_true, y_pred)
    actions = np.asarray(actions)
    out["per_action"] = {
        str(action): {
            k: v
            for k, v in scores(y_true[actions == action], y_pred[actions == action]).items()
            if k != "confusion"
        }
        for action in dict.fromkeys(actions.tolist())
    }
    return out


# --------------------------------------------------------------------------- figures


SHORT = {
    "GradientBoostingClassifier": "GBC",
    "GaussianNB": "GNC",
    "LinearDiscriminantAnalysis": "LDA",
    "KNeighborsClassifier": "KNC",
    "DecisionTreeClassifier": "DTC",
    "BernoulliNB": "BNC",
    "LinearSVC": "LSC",
    "RandomForestClassifier": "RFC",
    "LogisticRegression": "LRC",
    "vote": "vote",
    "soft_vote": "soft vote",
}


def plot_accuracy(result: Mapping, path: Path, title: str) -> Path:
    """Bars of accuracy and balanced accuracy: the nine (the three chosen darker), the votes."""
    plt = pyplot()
    names = [*result["models"], "vote", "soft_vote"]
    figures = [*result["models"].values(), result["vote"], result["soft_vote"]]
    chosen = set(result["selected"]) | {"vote", "soft_vote"}
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(9, 3.6), dpi=110)
    for offset, metric, colour in (
        (-0.2, "accuracy", "tab:blue"),
        (0.2, "balanced_accuracy", "tab:orange"),
    ):
        values = [f[metric] for f in figures]
        alphas = [1.0 if n in chosen else 0.45 for n in names]
        for xi, value, alpha in zip(x, values, alphas, strict=True):
            ax.bar(xi + offset, value, 0.4, color=colour, alpha=alpha)
            ax.text(xi + offset, value + 0.01, f"{100 * value:.0f}", ha="center", fontsize=7)
        ax.bar(0, 0, color=colour, label=metric.replace("_", " "))
    ax.set_xticks(x, [SHORT.get(n, n) for n in names])
    ax.set_ylim(0, 1.22)
    ax.set_ylabel("on the test part" if "test" in title else "score")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper center", ncol=2, fontsize=8, frameon=False)
    ax.grid(axis="y", alpha=0.3)
    return save_figure(fig, path)


def plot_confusions(result: Mapping, path: Path, title: str) -> Path:
    """Confusion matrices of the three chosen classifiers and the hard vote (the paper's Fig. 6)."""
    from sklearn.metrics import ConfusionMatrixDisplay

    plt = pyplot()
    panels = [(name, result["models"][name]) for name in result["selected"]]
    panels.append(("vote", result["vote"]))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.0 * len(panels), 3.2), dpi=110)
    for ax, (name, figures) in zip(np.atleast_1d(axes), panels, strict=True):
        display = ConfusionMatrixDisplay(
            np.asarray(figures["confusion"]), display_labels=["invalid", "valid"]
        )
        display.plot(ax=ax, colorbar=False, cmap="Blues", values_format="d")
        ax.set_title(f"{SHORT.get(name, name)}: acc {100 * figures['accuracy']:.1f}%", fontsize=9)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
