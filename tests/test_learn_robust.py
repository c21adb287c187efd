"""F trained on robust labels (``train --target robust``), the target in the model, ``evaluate``
against a model's own target, and ``label --verify --perturb K``.

Training runs on the synthetic rule dataset with robust labels (milliseconds of "physics"); the
command-line tests (slow) label two coke can grasps in 2 perturbed worlds and run ``label``."""

from __future__ import annotations

import json
import shutil

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.cli import main
from graspsim.dataset import schema
from graspsim.errors import InputError
from graspsim.learn.features import get_schema
from graspsim.learn.persist import CARD_FILE, load_model, save_model
from graspsim.learn.synthetic import OBJECTS, make_dataset
from graspsim.learn.table import LabelledTable
from graspsim.learn.train import _fit, label_confidence, robust_weights, train


def _refused(capfd, argv, match):
    capfd.readouterr()
    assert main(argv) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert err and err[-1].startswith("error: ") and match in err[-1], err


@pytest.fixture(scope="module")
def synthetic():
    """Rule labels on six primitives, judged again in 3 perturbed worlds (the grasp's miss)."""
    return make_dataset(grasps_per_object=12, seed=0, objects=OBJECTS[:6], perturb=3)


@pytest.fixture(scope="module")
def robust_model(synthetic, tmp_path_factory):
    table = LabelledTable.from_dataset(synthetic, target="robust")
    model, result = train(table, "geometric", "random", seed=0)
    folder = tmp_path_factory.mktemp("robust_model") / "model"
    save_model(model, folder)
    return model, result, folder


@pytest.fixture(scope="module")
def perturbed_file(tmp_path_factory, session_home):
    """Two physics-labelled coke can grasps, lift only, each in 2 perturbed worlds."""
    out = tmp_path_factory.mktemp("robust_data") / "data.h5"
    argv = ["generate", "--objects", "coke_can", "--grasps-per-object", "2", "--actions",
            "lift", "--chunk-size", "1", "--seed", "1", "--perturb", "2", "--workers", "1",
            "--out", str(out)]  # fmt: skip
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        assert main(argv) == 0
    return out


def test_confidence_is_the_distance_to_the_threshold_on_its_side():
    c = label_confidence(np.array([0, 4, 6, 7, 8, 2, 0]), np.array([8, 8, 8, 8, 8, 2, 0]), 0.8)
    # 0/8 and 8/8 (and an adaptive 2/2) are certain; 6/8 and 7/8 sit by the 0.8 threshold.
    assert np.allclose(c, [1.0, 0.375, 0.0625, 0.375, 1.0, 1.0, 0.0])
    # At a threshold of one half it is |2 r - 1|.
    assert np.allclose(label_confidence(np.arange(5), np.full(5, 4), 0.5), [1, 0.5, 0, 0.5, 1])


def test_weights_keep_each_class_at_its_row_count(synthetic):
    rows = LabelledTable.from_dataset(synthetic, target="robust").rows
    weights = robust_weights(rows, 0.8)
    valid = rows["valid"].to_numpy(dtype=bool)
    assert np.isclose(weights[valid].mean(), 1) and np.isclose(weights[~valid].mean(), 1)
    borderline = rows["robust_successes"].between(1, 2).to_numpy()  # 1 or 2 of 3 worlds
    assert borderline.any() and weights[borderline].max() < weights[~borderline].max()


def test_the_robust_table_learns_the_robust_label(synthetic):
    nominal = LabelledTable.from_dataset(synthetic)
    robust = LabelledTable.from_dataset(synthetic, target="robust")
    assert nominal.target == "nominal" and robust.target == "robust"
    lift = robust.rows[robust.rows["action"] == "lift"]
    ids = lift["grasp"].to_numpy()
    assert np.array_equal(lift["valid"], synthetic.robust["lift"]["valid"][ids])
    assert np.array_equal(lift["nominal_valid"], synthetic.labels["lift"][ids])
    # The perturbed worlds flip some labels: the two targets are different questions.
    assert (robust.rows["valid"] != nominal.rows["valid"]).any()
    with pytest.raises(InputError, match="generate --perturb"):
        LabelledTable.from_dataset(make_dataset(grasps_per_object=4, seed=0), target="robust")


def test_sample_weights_reach_the_classifiers_that_take_them(synthetic):
    table = LabelledTable.from_dataset(synthetic, target="robust")
    schema_ = get_schema("geometric")
    X, y = table.rows[schema_.columns], table.labels.copy()
    w = np.ones(len(y))
    w[0] = 0.0
    flipped = y.copy()
    flipped[0] = 1 - flipped[0]

    def coef(name, labels, weights):
        return _fit(name, schema_, 0, X, labels, weights).named_steps["classifier"].coef_

    # A row of weight 0 plays no part in a weighted fit: flipping its label changes nothing...
    assert np.allclose(coef("LogisticRegression", y, w), coef("LogisticRegression", flipped, w))
    # ... while unweighted, or for LDA, which takes no weights, it does.
    assert not np.allclose(
        coef("LogisticRegression", y, None), coef("LogisticRegression", flipped, None)
    )
    lda = "LinearDiscriminantAnalysis"
    assert np.allclose(coef(lda, y, w), coef(lda, y, None))


def test_the_target_round_trips_through_the_model_directory(robust_model, tmp_path):
    model, result, folder = robust_model
    assert result["target"] == "robust" and model.target == "robust"
    weighting = result["weighting"]
    assert weighting["scheme"] == "confidence" and weighting["valid_threshold"] == 0.8
    assert set(weighting["unweighted"]) == {"LinearDiscriminantAnalysis", "KNeighborsClassifier"}
    loaded = load_model(folder)
    assert loaded.target == "robust" and loaded.card["weighting"] == weighting
    # A card from before targets is a nominal model; an unknown target is refused.
    card = json.loads((folder / CARD_FILE).read_text())
    for target, expected in ((None, "nominal"), ("hunches", None)):
        copy = tmp_path / f"copy_{target}"
        shutil.copytree(folder, copy)
        edited = {k: v for k, v in card.items() if k != "target"}
        if target is not None:
            edited["target"] = target
        (copy / CARD_FILE).write_text(json.dumps(edited))
        if expected is None:
            with pytest.raises(InputError, match="unknown target"):
                load_model(copy)
        else:
            assert load_model(copy).target == expected


@pytest.mark.slow
def test_the_reader_frame_carries_the_robust_columns(perturbed_file):
    ds = gd.open(perturbed_file)
    frame = ds.to_frame()
    assert list(frame.columns) == [*gd.FRAME_COLUMNS, *gd.ROBUST_FRAME_COLUMNS]
    robust = ds.robust["lift"]
    assert np.array_equal(frame["robust_valid"], robust["valid"])
    assert np.allclose(frame["robust_rate"], robust["successes"] / robust["trials"])


@pytest.mark.slow
def test_train_and_evaluate_targets_on_the_command_line(
    perturbed_file, robust_model, tmp_path, capfd
):
    _, _, folder = robust_model
    bare = tmp_path / "nominal_only.h5"
    shutil.copy(perturbed_file, bare)
    with h5py.File(bare, "a") as f:
        del f["robust"]
    _refused(capfd, ["train", str(bare), "--out", str(tmp_path / "m"), "--target", "robust"],
             "generate --perturb")  # fmt: skip
    assert not (tmp_path / "m").exists()
    _refused(capfd, ["evaluate", str(folder), str(bare)], "--target nominal")
    capfd.readouterr()
    assert main(["evaluate", str(folder), str(bare), "--target", "nominal", "--json"]) == 0
    assert json.loads(capfd.readouterr().out)["target"] == "nominal"

    # Robust labels made the opposite of the nominal ones: which one is scored is visible.
    flipped = tmp_path / "flipped.h5"
    shutil.copy(perturbed_file, flipped)
    with h5py.File(flipped, "a") as f:
        nominal = f[schema.label_path("lift")][:]
        f[schema.robust_path("lift", "valid")][...] = ~nominal

    def evaluate(*extra):
        capfd.readouterr()
        assert main(["evaluate", str(folder), str(flipped), "--json", *extra]) == 0
        return json.loads(capfd.readouterr().out)

    own, other = evaluate(), evaluate("--target", "nominal")
    assert own["model_target"] == "robust" and own["target"] == "robust"
    assert other["target"] == "nominal"
    assert own["vote"]["valid_rows"] == int((~nominal).sum())
    assert other["vote"]["valid_rows"] == int(nominal.sum())
    # Every row's label flipped, so what was right against one target is wrong against the other.
    assert np.isclose(own["vote"]["accuracy"] + other["vote"]["accuracy"], 1.0)


@pytest.mark.slow
def test_label_verify_perturb_prints_robust_rates(robust_model, capfd):
    _, _, folder = robust_model
    base = ["label", str(folder), "--object", "coke_can", "--action", "lift", "-n", "20",
            "--top", "1", "--verify"]  # fmt: skip
    capfd.readouterr()
    assert main([*base, "--perturb", "2", "--perturb-seed", "1", "--json"]) == 0
    result = json.loads(capfd.readouterr().out)
    assert len(result["grasps"]) == 1, result
    robust = result["grasps"][0]["physics"]["robust"]
    assert robust["trials"] in (1, 2) and 0 <= robust["successes"] <= robust["trials"]
    assert np.isclose(robust["rate"], robust["successes"] / robust["trials"], atol=1e-4)
    lo, hi = robust["interval"]
    assert 0 <= lo <= robust["rate"] <= hi <= 1
    assert robust["valid"] == (robust["rate"] >= 0.8)
    summary = result["verified"]["robust"]
    assert summary["trials"] == 2 and summary["robust_valid"] == int(robust["valid"])

    assert main([*base, "--perturb", "2", "--perturb-seed", "1"]) == 0
    text = capfd.readouterr().out
    assert f"robust {robust['successes']}/{robust['trials']} = " in text
    worlds = "up to 2" if summary["adaptive"] else "2"
    assert f"robustly valid (rate >= 0.8 over {worlds} perturbed worlds)" in text


@pytest.mark.slow
def test_label_perturb_refusals(robust_model, capfd):
    _, _, folder = robust_model
    base = ["label", str(folder), "--object", "coke_can", "--action", "lift", "-n", "5"]
    _refused(capfd, [*base, "--perturb", "2"], "--verify")
    _refused(capfd, [*base, "--verify", "--perturb", "0"], "at least 1")
    _refused(capfd, [*base, "--verify", "--perturb", "9", "--perturb-max", "8"], "--perturb-max")
