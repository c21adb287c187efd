"""Model directories: round trip, the card, and every refusal (changed file, untrusted types,
foreign schema, unencodable objects, an existing directory)."""

from __future__ import annotations

import json
import shutil
import zipfile

import numpy as np
import pytest

from graspsim.errors import InputError
from graspsim.learn.persist import (
    CARD_FILE,
    MODEL_FILE,
    _sha256,
    check_rows,
    load_model,
    save_model,
)
from graspsim.learn.synthetic import make_dataset
from graspsim.learn.table import LabelledTable
from graspsim.learn.train import train


class Payload:
    """A type no allow-list names: loading a file that holds one must be refused."""

    def __init__(self):
        self.command = "echo owned"


@pytest.fixture(scope="module")
def table() -> LabelledTable:
    return LabelledTable.from_dataset(make_dataset(grasps_per_object=20, seed=2))


@pytest.fixture(scope="module")
def saved(table, tmp_path_factory):
    model, _ = train(table, "paper", "random", seed=0)
    folder = tmp_path_factory.mktemp("models") / "paper"
    save_model(model, folder)
    return model, folder


def _copy(folder, tmp_path):
    target = tmp_path / "copy"
    shutil.copytree(folder, target)
    return target


def _edit_card(folder, change):
    card = json.loads((folder / CARD_FILE).read_text())
    change(card)
    (folder / CARD_FILE).write_text(json.dumps(card))


def test_round_trip(saved, table):
    model, folder = saved
    loaded = load_model(folder)
    probe = table.rows[model.schema.columns]
    for name, pipeline in model.models.items():
        assert np.array_equal(pipeline.predict(probe), loaded.models[name].predict(probe))
    assert np.array_equal(model.vote.predict(probe), loaded.vote.predict(probe))
    assert np.allclose(model.soft_vote.predict_proba(probe), loaded.soft_vote.predict_proba(probe))
    card = json.loads((folder / CARD_FILE).read_text())
    assert card["dataset"]["sha256"] == table.sha256
    assert card["features"]["id"] == "paper" and len(card["features"]["hash"]) == 64
    assert card["split"]["kind"] == "random" and card["seed"] == 0
    assert card["selected"] == loaded.selected
    assert {"scikit-learn", "skops", "numpy", "graspsim"} <= set(card["versions"])
    assert card["model_sha256"] == _sha256(folder / MODEL_FILE)
    assert card["metrics"]["vote"]["accuracy"] == model.card["metrics"]["vote"]["accuracy"]
    # The hands it learnt from, with their figures, survive the round trip.
    (hand,) = card["grippers"]
    assert hand["name"] == "tiago" and hand["max_opening_m"] == 0.09
    assert {"finger_force_n", "pad_size_m", "finger_length_m", "grasps"} <= set(hand)
    assert [h.to_dict() for h in loaded.known_hands] == [
        {k: v for k, v in hand.items() if k != "grasps"}
    ]


def test_existing_directory(saved, tmp_path):
    model, folder = saved
    with pytest.raises(InputError, match="--overwrite"):
        save_model(model, folder)
    target = _copy(folder, tmp_path)
    (target / "stale.txt").write_text("old")
    save_model(model, target, overwrite=True)
    assert not (target / "stale.txt").exists() and (target / MODEL_FILE).is_file()
    other = tmp_path / "notes"
    other.mkdir()
    (other / "thesis.tex").write_text("precious")
    with pytest.raises(InputError, match="not a model directory"):
        save_model(model, other, overwrite=True)
    assert (other / "thesis.tex").read_text() == "precious"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


def test_changed_model_file_is_refused(saved, tmp_path):
    _, folder = saved
    target = _copy(folder, tmp_path)
    data = bytearray((target / MODEL_FILE).read_bytes())
    data[len(data) // 2] ^= 0xFF
    (target / MODEL_FILE).write_bytes(bytes(data))
    with pytest.raises(InputError, match="sha256"):
        load_model(target)


def test_untrusted_types_are_refused_even_with_a_matching_card(saved, tmp_path):
    import skops.io as sio

    _, folder = saved
    target = _copy(folder, tmp_path)
    sio.dump(
        {"models": {}, "extra": Payload()}, target / MODEL_FILE, compression=zipfile.ZIP_DEFLATED
    )
    _edit_card(target, lambda card: card.update(model_sha256=_sha256(target / MODEL_FILE)))
    with pytest.raises(InputError, match="does not trust: .*Payload"):
        load_model(target)


def test_foreign_schema_is_refused(saved, tmp_path):
    from graspsim.learn.features import SCHEMAS

    _, folder = saved
    target = _copy(folder, tmp_path)
    _edit_card(target, lambda card: card["features"].update(hash="0" * 64, version=99))
    with pytest.raises(InputError, match="differ from this graspsim"):
        load_model(target)
    # A card claiming the other schema (with its true hash): the fitted columns give it away.
    geometric = SCHEMAS["geometric"]
    _edit_card(
        target, lambda card: card.update(features={**geometric.to_dict(), "hash": geometric.hash})
    )
    with pytest.raises(InputError, match="columns"):
        load_model(target)


def test_unreadable_model_directories(tmp_path):
    with pytest.raises(InputError, match="not a model directory"):
        load_model(tmp_path / "nowhere")
    (tmp_path / CARD_FILE).write_text("{not json")
    with pytest.raises(InputError, match="not readable JSON"):
        load_model(tmp_path)
    (tmp_path / CARD_FILE).write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(InputError, match="not a graspsim model card"):
        load_model(tmp_path)


def test_rows_a_model_cannot_score(saved, table):
    model, _ = saved
    rows, not_trained = check_rows(model, table.rows)
    assert len(rows) == len(table.rows) and not_trained == []
    unseen = table.rows.copy()
    unseen["object"] = "a_new_mug"
    with pytest.raises(InputError, match="--features geometric"):
        check_rows(model, unseen)
    other = table.rows.copy()
    other["action"] = "serve"
    with pytest.raises(InputError, match="trained for"):
        check_rows(model, other)
    extra = table.rows.copy()
    extra.loc[extra["action"] == "push", "action"] = "serve"
    rows, not_trained = check_rows(model, extra)
    assert not_trained == ["serve"] and set(rows["action"]) == {"lift", "pour"}
