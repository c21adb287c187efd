"""``--gripper NAME`` through the pipeline: sampling, trial, generate (one hand or several in one
file), inspect, replay from the file alone, resume; an old file reads as TIAGo's; bad names.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.assets.grippers import GRIPPERS, PANDA, TIAGO
from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.config import SamplerConfig
from graspsim.dataset import schema
from graspsim.dataset.grippers import StoredGripper
from graspsim.generate import RunOptions, job_from_settings, run
from graspsim.learn.apply import rank_grasps
from graspsim.sampling import sample_grasps
from graspsim.sampling.antipodal import contact_depth_range
from graspsim.sampling.width import closing_width
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.trial import run_lift

SIDE_GRASP = [0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5]  # the can from the side (tests/test_trial.py)
TWO_HANDS = ["--objects", "coke_can", "--grasps-per-object", "2", "--gripper", "tiago,panda",
             "--actions", "lift", "--chunk-size", "1", "--workers", "1"]  # fmt: skip


def _refused(capfd, argv: list[str], match: str) -> None:
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and match in err, err


# ------------------------------------------------------------------------------------ sampling


def test_the_depth_margin_fits_every_hand_and_leaves_the_tiago_as_it_was():
    config = SamplerConfig()
    assert contact_depth_range(config, TIAGO) == TIAGO.pad_half_length_m - config.depth_margin_m
    for spec in GRIPPERS.values():
        assert 0 < contact_depth_range(config, spec) < spec.pad_half_length_m


@pytest.mark.parametrize("name", list(GRIPPERS))
def test_sampled_grasps_fit_each_hands_opening(name):
    spec = GRIPPERS[name]
    record = get_object("mug_classic")
    grasps = sample_grasps(record, 6, seed=1, gripper=spec)
    assert len(grasps) == 6 and grasps.gripper == name
    assert np.all(grasps.widths_m <= spec.max_opening_m - SamplerConfig().width_clearance_m)
    for pose in grasps.poses:
        assert not closing_width(record.mesh, pose, spec.max_opening_m)[1]  # not too wide


def test_grasps_sample_cli_names_the_hand(capsys):
    assert main(["grasps", "sample", "coke_can", "-n", "3", "--gripper", "panda", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gripper"] == "panda" and len(out["grasps"]) == 3


# --------------------------------------------------------------------------------------- trial


def test_panda_trial_holds_the_can_and_says_which_hand(capsys):
    argv = ["trial", "coke_can", "--pose", *map(str, SIDE_GRASP), "--gripper", "panda", "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["gripper"] == "panda"
    assert result["results"]["lift"]["valid"], result["results"]["lift"]


# ------------------------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    ("flags", "match"),
    [
        (["--gripper", "shadow_hand"], "unknown gripper 'shadow_hand'"),
        (["--gripper", ""], "empty gripper name"),
        (["--gripper", "tiago,"], "empty gripper name"),
        (["--gripper", "tiago", "--gripper", "tiago"], "--gripper given 2 times"),
    ],
)
@pytest.mark.parametrize("command", ["sample", "trial", "generate"])
def test_bad_gripper_names_exit_2(tmp_path, capfd, command, flags, match):
    argv = {
        "sample": ["grasps", "sample", "coke_can", "-n", "1"],
        "trial": ["trial", "coke_can", "--pose", *map(str, SIDE_GRASP)],
        "generate": ["generate", "--objects", "coke_can", "--out", str(tmp_path / "x.h5")],
    }[command]
    _refused(capfd, argv + flags, match)
    assert not list(tmp_path.iterdir())


def test_generate_refuses_a_hand_named_twice(tmp_path, capfd):
    out = str(tmp_path / "x.h5")
    _refused(capfd, ["generate", "--objects", "coke_can", "--gripper", "panda,tiago,panda",
                     "--out", out], "'panda' twice")  # fmt: skip
    _refused(capfd, ["trial", "coke_can", "--pose", *map(str, SIDE_GRASP),
                     "--gripper", "tiago,panda"], "takes one hand")  # fmt: skip
    assert not list(tmp_path.iterdir())


# ------------------------------------------------------------------- several hands, one file


@pytest.fixture(scope="module")
def two_hands(tmp_path_factory, session_home) -> Path:
    out = tmp_path_factory.mktemp("hands") / "two.h5"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        assert main(["generate", *TWO_HANDS, "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_two_hands_write_gripper_index_and_the_table(two_hands):
    with h5py.File(two_hands, "r") as f:
        assert f.attrs["format_version"] == 2
        assert f["grasps/gripper_index"][:].tolist() == [0, 0, 1, 1]
        assert f["grippers/name"].asstr()[:].tolist() == ["tiago", "panda"]
        assert f["grippers/max_opening_m"][:] == pytest.approx([0.09, 0.08], abs=1e-4)
        assert f["grippers/finger_force_n"][:] == pytest.approx([16.0, 70.0], rel=0.03)
        spec = json.loads(f["grippers/spec"].asstr()[1])
        assert spec["name"] == "panda" and spec["mjcf_file"] == "gripper.xml"
        assert "gripper.xml" in f["grippers/model/1"]
    ds = gd.open(two_hands)
    assert ds.gripper_names == ["tiago", "panda"] and ds.job["grippers"] == ["tiago", "panda"]
    assert ds.gripper(1) is PANDA  # the stored built-in is the package's own


@pytest.mark.slow
def test_inspect_json_lists_both_hands(two_hands, capsys):
    assert main(["inspect", str(two_hands), "--json"]) == 0
    hands = json.loads(capsys.readouterr().out)["gripper"]
    assert [h["name"] for h in hands] == ["tiago", "panda"]
    assert [h["n_grasps"] for h in hands] == [2, 2]
    assert hands[1]["finger_force_n"] == pytest.approx(70.0, rel=0.03)
    assert main(["inspect", str(two_hands)]) == 0
    assert "valid grasps per gripper and action" in capsys.readouterr().out


@pytest.mark.slow
def test_replay_of_a_panda_grasp_reproduces_its_label(two_hands, capsys):
    assert main(["replay", str(two_hands), "--index", "2", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["gripper"] == "panda"
    assert result["match"] is True and result["metrics_match"] is True


@pytest.mark.slow
def test_a_hand_rebuilds_from_the_file_alone(two_hands, tmp_path):
    """A hand the package does not know (the stored panda renamed) is written out of the file
    and simulated: the can from the side is held, as by the package's panda."""
    stored = gd.open(two_hands).grippers[1]
    copy = StoredGripper({**stored.spec, "name": "my_panda"}, stored.figures, stored.files)
    spec = copy.materialize(tmp_path)
    assert spec.mjcf_path.parent.parent == tmp_path and spec == replace(
        PANDA, name="my_panda", mjcf_path=spec.mjcf_path
    )
    world = TrialWorld.build(get_object("coke_can"), gripper=spec)
    assert run_lift(world, np.array(SIDE_GRASP)).verdict.valid


@pytest.mark.slow
def test_resume_of_two_hands_equals_one_run(two_hands, tmp_path, monkeypatch):
    """A run whose merge never happened (killed after its units) is finished by --resume with
    one unit of each hand lost: the same file as one run."""
    import graspsim.generate as generate

    out = tmp_path / "resumed.h5"
    settings = {"objects": "coke_can", "grasps_per_object": 2, "gripper": "tiago,panda",
                "actions": "lift", "chunk_size": 1}  # fmt: skip
    job = job_from_settings(settings)

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    with monkeypatch.context() as patch:
        patch.setattr(generate, "write_dataset", killed)
        with pytest.raises(KeyboardInterrupt):
            run(job, RunOptions(out=out, workers=1), progress=False)
    parts = out.with_name(out.name + ".parts")
    assert sorted(p.name for p in parts.glob("*.npz")) == [
        "coke_can-000000.npz", "coke_can-000001.npz",
        "coke_can@panda-000000.npz", "coke_can@panda-000001.npz",
    ]  # fmt: skip
    (parts / "coke_can-000001.npz").unlink()
    (parts / "coke_can@panda-000000.npz").unlink()
    summary = run(job, RunOptions(out=out, workers=2, resume=True), progress=False)
    assert summary["units_run"] == 2 and summary["grippers"] == ["tiago", "panda"]
    assert gd.differences(gd.open(two_hands), gd.open(out)) == []


# --------------------------------------------------------------------------- one hand, old files


@pytest.mark.slow
def test_one_panda_file(tmp_path, capsys):
    out = tmp_path / "panda.h5"
    argv = ["generate", "--objects", "coke_can", "--grasps-per-object", "1", "--gripper",
            "panda", "--actions", "lift", "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["inspect", str(out), "--json"]) == 0
    hand = json.loads(capsys.readouterr().out)["gripper"]
    assert hand["name"] == "panda" and hand["n_grasps"] == 1
    assert gd.open(out).gripper_index.tolist() == [0]


def _old_style(source: Path, out: Path) -> Path:
    """``source`` as a file made before hands were stored: no gripper_index, no grippers, no
    ``job.grippers``, format version 1."""
    with h5py.File(source, "r") as f, h5py.File(out, "w") as g:
        for key, value in f.attrs.items():
            g.attrs[key] = value
        config = json.loads(f.attrs["config"])
        del config["job"]["grippers"]
        g.attrs["config"] = json.dumps(config, sort_keys=True)
        g.attrs["format_version"] = 1
        for name in f:
            if name != schema.GRIPPERS:
                f.copy(f[name], g, name)
        del g[schema.GRIPPER_INDEX]
    return out


@pytest.mark.slow
def test_an_old_file_reads_and_replays_as_tiago(two_hands, tmp_path, capsys):
    # The TIAGo's rows of the two-hand file, as an old file (its panda rows dropped).
    old = tmp_path / "old.h5"
    with h5py.File(two_hands, "r") as f, h5py.File(tmp_path / "tiago_rows.h5", "w") as g:
        for key, value in f.attrs.items():
            g.attrs[key] = value
        rows = f["grasps/gripper_index"][:] == 0

        def copy(name, item):
            if isinstance(item, h5py.Dataset) and name.split("/")[0] not in (
                schema.OBJECTS, schema.GRIPPERS,
            ):  # fmt: skip
                g.create_dataset(name, data=item[:][rows])
                for key, value in item.attrs.items():
                    g[name].attrs[key] = value

        f.visititems(copy)
        f.copy(f[schema.OBJECTS], g, schema.OBJECTS)
        f.copy(f[schema.GRIPPERS], g, schema.GRIPPERS)
    _old_style(tmp_path / "tiago_rows.h5", old)
    ds = gd.open(old)
    assert ds.gripper_names == ["tiago"] and ds.gripper_index.tolist() == [0, 0]
    assert ds.gripper(0) is TIAGO
    assert main(["inspect", str(old), "--json"]) == 0
    hand = json.loads(capsys.readouterr().out)["gripper"]
    assert hand["name"] == "tiago" and hand["max_opening_m"] == pytest.approx(0.09)
    assert main(["replay", str(old), "--index", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["gripper"] == "tiago" and result["match"] and result["metrics_match"]


# ---------------------------------------------------------------------------- job file, bench


def test_a_job_file_names_the_hands(tmp_path):
    from graspsim.errors import InputError
    from graspsim.generate import settings_from

    toml = tmp_path / "job.toml"
    toml.write_text('objects = ["coke_can"]\ngripper = ["panda", "tiago"]\nout = "x.h5"\n')
    job = job_from_settings(settings_from(toml, {}))
    assert job.grippers == ("panda", "tiago") and job.to_dict()["job"]["grippers"] == [
        "panda", "tiago",
    ]  # fmt: skip
    units = job.units()
    assert [u.gripper for u in units[:2]] == ["panda", "panda"] and units[-1].gripper == "tiago"
    assert units[0].key.startswith("coke_can@panda-") and units[-1].key == "coke_can-000012"
    assert job_from_settings({"objects": "coke_can"}).grippers == ("tiago",)
    with pytest.raises(InputError, match="unknown gripper 'franka'"):
        job_from_settings({"objects": "coke_can", "gripper": "tiago,franka"})


def test_bench_times_each_hand_on_the_same_grasps(capsys):
    argv = ["bench", "--gripper", "panda", "--object", "coke_can", "--trials", "2", "--json"]
    assert main(argv) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["gripper_lift_trials"] == 2
    assert set(figures["gripper_lift_trials_per_s"]) == {"tiago", "panda"}
    assert figures["gripper_lift_rate_vs_tiago"]["tiago"] == 1.0
    assert all(0 <= n <= 2 for n in figures["gripper_lift_valid"].values())
    assert set(figures["bench_section_wall_s"]) == {"grippers"}


def test_label_samples_and_verifies_with_the_asked_hand():
    """``label --gripper panda``: the picks are the panda's grasps, verified by the panda."""
    from test_learn_apply import _model  # a model of fixed rules (pytest puts tests/ on the path)

    record = get_object("coke_can")
    result = rank_grasps(_model(lift=1.0), record, "lift", n=6, top=1, seed=0, verify=True,
                         gripper=PANDA)  # fmt: skip
    assert result["gripper"] == "panda" and len(result["grasps"]) == 1
    assert result["grasps"][0]["physics"]["reason"] != "" and result["verified"]["checked"] == 1
    expected = sample_grasps(record, 6, seed=0, gripper=PANDA).poses
    assert any(np.allclose(result["grasps"][0]["pose"], p, atol=1e-6) for p in expected)
