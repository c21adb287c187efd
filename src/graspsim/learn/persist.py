"""A trained model on disk: ``MODEL_DIR/model.skops`` and its card ``MODEL_DIR/card.json``.

``model.skops`` holds the nine fitted pipelines and the two votes in skops' format, which
rebuilds objects from a description instead of running pickled code: on load, every type that
skops does not trust by default must be in :data:`ALLOWED_TYPES` (the few scikit-learn internals
and graspsim's vote that these models contain), or the file is refused. The card is JSON anyone
can read: the training data's sha256, the label it learnt (``target``: ``nominal``, or
``robust`` with its ``weighting``; a card without one is ``nominal``), the feature schema and its
hash, the split, the seed, the chosen three, the metrics, the package versions, and the sha256
of ``model.skops`` itself, so that a file changed after training is refused too.

``grippers`` lists the hands whose rows trained the saved models (the train part's: a hand the
gripper split held out is not among them), each with the figures the geometric features read
(:class:`~graspsim.learn.features.HandFigures`: stroke, force, pads, finger length) and its
``grasps``; ``dataset.grippers`` names every hand of the data. A card without ``grippers``
(saved before hands) learnt TIAGo's alone. ``graspsim label --gripper NAME`` compares the
asked hand with them (:func:`graspsim.learn.apply.unseen_hand`).

A model directory is written under a temporary name beside its target and renamed into place,
so a crash leaves either the old directory or the new one, never half of one.
"""

from __future__ import annotations

import hashlib
import json
import platform
import zipfile
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import pandas as pd

from graspsim.errors import InputError
from graspsim.learn.features import SCHEMAS, FeatureSchema
from graspsim.learn.models import MODEL_NAMES
from graspsim.learn.table import TARGETS
from graspsim.learn.train import TrainedModel
from graspsim.learn.vote import MajorityVote
from graspsim.paths import staged_folder

MODEL_FILE = "model.skops"
CARD_FILE = "card.json"
CARD_FORMAT = "graspsim-model"
CARD_VERSION = 1

# Types outside skops' default trust that graspsim's models legitimately contain.
ALLOWED_TYPES = frozenset(
    {
        "graspsim.learn.vote.MajorityVote",
        "sklearn.tree._tree.Tree",
        "sklearn.neighbors._kd_tree.KDTree",
        "sklearn.neighbors._ball_tree.BallTree",
        "sklearn.metrics._dist_metrics.EuclideanDistance64",
    }
)
VERSIONED = ("graspsim", "scikit-learn", "skops", "numpy", "scipy", "pandas")


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "unknown"
    return versions


def save_model(model: TrainedModel, out_dir: Path, *, overwrite: bool = False) -> Path:
    """Write ``model`` to ``out_dir`` (refused if it exists, unless ``overwrite``)."""
    import skops.io as sio

    out_dir = Path(out_dir)
    if out_dir.exists() and not overwrite:
        raise InputError(f"{out_dir} exists (use --overwrite to replace it)")
    if out_dir.exists() and not (out_dir / CARD_FILE).is_file() and any(out_dir.iterdir()):
        # --overwrite replaces a model, never a folder of something else.
        raise InputError(f"{out_dir} exists and is not a model directory: refusing to replace it")
    with staged_folder(out_dir) as staging:
        bundle = {"models": model.models, "vote": model.vote, "soft_vote": model.soft_vote}
        sio.dump(bundle, staging / MODEL_FILE, compression=zipfile.ZIP_DEFLATED)
        card = {
            "format": CARD_FORMAT,
            "format_version": CARD_VERSION,
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            **model.card,
            "model_file": MODEL_FILE,
            "model_sha256": _sha256(staging / MODEL_FILE),
            "versions": package_versions(),
        }
        (staging / CARD_FILE).write_text(json.dumps(card, indent=2) + "\n")
    model.card = card
    return out_dir


def read_card(model_dir: Path) -> dict:
    """The model card of ``model_dir``; :class:`InputError` if it is missing or not one."""
    path = Path(model_dir) / CARD_FILE
    if not path.is_file():
        raise InputError(f"{model_dir} is not a model directory (no {CARD_FILE})")
    try:
        card = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path} is not readable JSON: {exc}") from None
    if not isinstance(card, dict) or card.get("format") != CARD_FORMAT:
        raise InputError(f"{path} is not a graspsim model card")
    if card.get("format_version", 0) > CARD_VERSION:
        raise InputError(
            f"{path} has format version {card['format_version']}; this graspsim reads up to "
            f"{CARD_VERSION} (upgrade graspsim)"
        )
    return card


def _schema_of(card: dict) -> FeatureSchema:
    """The card's feature schema, refused unless this graspsim computes exactly those columns."""
    features = card.get("features") or {}
    schema = SCHEMAS.get(str(features.get("id")))
    if schema is None:
        raise InputError(f"the model uses an unknown feature set {features.get('id')!r}")
    if features.get("hash") != schema.hash:
        raise InputError(
            f"the model's {schema.id!r} features (schema {str(features.get('hash'))[:12]}, "
            f"version {features.get('version')}) differ from this graspsim's "
            f"({schema.hash[:12]}, version {schema.version}): retrain it"
        )
    return schema


def load_model(model_dir: Path) -> TrainedModel:
    """Read a model directory back, refusing a changed file, untrusted types or a foreign schema."""
    import skops.io as sio

    model_dir = Path(model_dir)
    card = read_card(model_dir)
    schema = _schema_of(card)
    if card.get("target", "nominal") not in TARGETS:
        raise InputError(f"the model learnt an unknown target {card.get('target')!r}")
    path = model_dir / MODEL_FILE
    if not path.is_file():
        raise InputError(f"{model_dir} has no {MODEL_FILE}")
    if _sha256(path) != card.get("model_sha256"):
        raise InputError(f"{path} does not match its card's sha256: it changed after training")
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except Exception as exc:  # a corrupt zip or schema: skops raises many types
        raise InputError(f"{path} is not a readable skops file: {exc}") from None
    unexpected = sorted(set(untrusted) - ALLOWED_TYPES)
    if unexpected:
        raise InputError(f"{path} contains types graspsim does not trust: {', '.join(unexpected)}")
    try:
        bundle = sio.load(path, trusted=list(untrusted))
    except Exception as exc:
        raise InputError(f"{path} could not be loaded: {exc}") from None
    models = bundle.get("models", {}) if isinstance(bundle, dict) else {}
    if list(models) != list(MODEL_NAMES) or not all(
        isinstance(bundle.get(k), MajorityVote) for k in ("vote", "soft_vote")
    ):
        raise InputError(f"{path} does not hold the nine classifiers and their votes")
    for name, pipeline in models.items():
        columns = list(getattr(pipeline, "feature_names_in_", []))
        if columns != schema.columns:
            raise InputError(
                f"{name} in {path} was fitted on columns that are not the {schema.id!r} schema's"
            )
    return TrainedModel(schema, models, bundle["vote"], bundle["soft_vote"], card)


def check_rows(model: TrainedModel, rows: pd.DataFrame) -> tuple[pd.DataFrame, list[str]]:
    """The rows ``model`` can score, and the data's actions it was not trained for.

    Refused: data without any of the model's actions, and, for a ``paper`` model, objects it
    never saw (their names have no label code).
    """
    known = set(model.actions)
    actions = list(dict.fromkeys(rows["action"].tolist()))
    common = [a for a in actions if a in known]
    if not common:
        raise InputError(
            f"the model was trained for {', '.join(model.actions)}; "
            f"the data has {', '.join(actions)}"
        )
    if model.schema.encodes_object:
        unseen = sorted(set(rows["object"]) - set(model.known_objects))
        if unseen:
            raise InputError(
                f"a 'paper' model label-encodes the objects it was trained on and cannot encode "
                f"{', '.join(unseen)}: train with --features geometric for unseen objects"
            )
    rows = rows[rows["action"].isin(common)].reset_index(drop=True)
    return rows, [a for a in actions if a not in known]
