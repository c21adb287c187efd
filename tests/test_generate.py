"""`graspsim generate`, `inspect` and `replay`: real physics, small jobs, one reference file.

The reference job (2 objects x 4 grasps, one in four uniform, lift + clean, one grasp per work
unit) is generated once; every other run of the same job, whatever its workers, backend or
interruptions, must write the same labels and metrics.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.cli import build_parser, main
from graspsim.sim.label import label_grasp

JOB = [
    "--objects", "coke_can,glass_tumbler", "--grasps-per-object", "4", "--sampler", "mixed",
    "--actions", "lift,clean", "--chunk-size", "1", "--seed", "3",
]  # fmt: skip
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def reference(tmp_path_factory, session_home) -> Path:
    out = tmp_path_factory.mktemp("generate") / "reference.h5"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        assert main(["generate", *JOB, "--workers", "1", "--out", str(out)]) == 0
    return out


def _same(a: Path, b: Path) -> None:
    assert gd.differences(gd.open(a), gd.open(b)) == []


def _listing(folder: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}


def _refused(capfd, argv: list[str], match: str) -> str:
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and match in err, err
    return err


def test_reference_holds_the_job(reference):
    ds = gd.open(reference)
    assert len(ds) == 8 and ds.object_names == ["coke_can", "glass_tumbler"]
    assert ds.actions == ["lift", "clean"]
    assert ds.sampler.tolist().count("uniform") == 2  # one in four, spread evenly
    assert ds.object_index.tolist() == [0] * 4 + [1] * 4
    assert ds.labels["lift"].any() and not ds.labels["lift"].all()  # valid and invalid
    assert ds.config["job"]["chunk_size"] == 1 and ds.config["sim"]["fidelity"] == "fast"
    assert ds.seed == 3


def test_two_workers_write_the_same_file(reference, tmp_path):
    out = tmp_path / "two.h5"
    assert main(["generate", *JOB, "--workers", "2", "--out", str(out)]) == 0
    _same(reference, out)


def test_ray_backend_writes_the_same_file(reference, tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        out = tmp_path / "ray.h5"
        assert main(["generate", *JOB, "--backend", "ray", "--out", str(out)]) == 0
        assert ray.is_initialized()  # a Ray the caller started is left running
    finally:
        ray.shutdown()
    _same(reference, out)


def test_ray_backend_starts_its_own_ray_and_stops_it(reference, tmp_path):
    # Its own even where a Ray cluster runs on this machine, which a plain ray.init() would join.
    ray = pytest.importorskip("ray")
    out = tmp_path / "own_ray.h5"
    assert main(["generate", *JOB, "--backend", "ray", "--workers", "2", "--out", str(out)]) == 0
    assert not ray.is_initialized()
    _same(reference, out)


def test_sigkill_at_a_random_moment_then_resume_equals_one_run(reference, tmp_path, capfd):
    out = tmp_path / "killed.h5"
    parts = tmp_path / "killed.h5.parts"
    command = [sys.executable, "-m", "graspsim", "generate", *JOB, "--workers", "2",
               "--out", str(out)]  # fmt: skip
    log = tmp_path / "stderr.txt"
    # A random moment after the first commit: after a random number of committed units (the
    # last two units are still to come), plus a random fraction of a unit.
    target, jitter = random.randint(1, 6), random.uniform(0.0, 0.1)
    with open(log, "w") as stderr:
        process = subprocess.Popen(command, start_new_session=True, stderr=stderr)
    try:
        deadline = time.monotonic() + 120
        while len(list(parts.glob("*.npz"))) < target and time.monotonic() < deadline:
            assert process.poll() is None, log.read_text()[-2000:]
            time.sleep(0.01)
        time.sleep(jitter)
        process.send_signal(signal.SIGKILL)
        process.wait()
        committed = len(list(parts.glob("*.npz")))
        assert not out.exists() and target <= committed <= 8, (target, jitter, committed)
        # The orphaned pool workers notice and exit.
        for _ in range(50):
            try:
                os.killpg(process.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            pytest.fail("pool workers outlived the killed generate")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    capfd.readouterr()
    before = _listing(parts)
    _refused(capfd, ["generate", *JOB, "--out", str(out)], "unfinished run")
    _refused(
        capfd,
        ["generate", *JOB[:-1], "4", "--out", str(out), "--resume"],
        "the job differs from the interrupted run's: job.seed is 3 in the file, 4 asked",
    )
    assert _listing(parts) == before
    assert main(["generate", *JOB, "--workers", "1", "--out", str(out), "--resume"]) == 0
    err = capfd.readouterr().err
    assert "generate: 8/8 grasps" in err and "labels/s" in err  # the plain log line
    assert not parts.exists()
    _same(reference, out)


def test_inspect_json_counts(reference, capsys):
    assert main(["inspect", str(reference), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    ds = gd.open(reference)
    assert summary["n_grasps"] == 8 and list(summary["objects"]) == ds.object_names
    for action in ds.actions:
        assert summary["actions"][action]["n_valid"] == int(ds.labels[action].sum())
        assert sum(summary["actions"][action]["reasons"].values()) == 8
    assert summary["objects"]["coke_can"]["n_grasps"] == 4
    assert main(["inspect", str(reference)]) == 0
    assert "valid grasps per object and action" in capsys.readouterr().out


def test_replay_matches_a_valid_and_an_invalid_label(reference, capsys):
    ds = gd.open(reference)
    valid = int(np.flatnonzero(ds.labels["clean"])[0])
    steps = np.where(ds.labels["lift"], np.inf, ds.metrics["lift"]["simulated_steps"])
    invalid = int(np.argmin(steps))  # the shortest invalid lift
    for index, action in ((valid, "clean"), (invalid, "lift")):
        argv = ["replay", str(reference), "--index", str(index), "--action", action, "--json"]
        assert main(argv) == 0
        result = json.loads(capsys.readouterr().out)
        assert {k: result[k] for k in ("index", "action", "stored", "match")} == {
            "index": index, "action": action, "stored": action == "clean", "match": True,
        }  # fmt: skip
        assert result["replayed"] is result["stored"] and result["metrics_match"] is True


def test_all_actions(tmp_path, capsys):
    out = tmp_path / "all.h5"
    argv = ["generate", "--objects", "coke_can", "--grasps-per-object", "2", "--workers", "1",
            "--out", str(out), "--json"]  # fmt: skip
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["actions"] == ["lift", "clean", "serve", "pour", "push", "pull"]
    ds = gd.open(out)
    assert len(ds) == 2 and set(ds.sampler) == {"antipodal"}
    frame = ds.to_frame()
    assert len(frame) == 12 and set(frame.action) == set(ds.actions)
    for action in ds.actions:
        assert set(ds.reasons[action]) <= set(gd.REASONS)
        assert (ds.reasons[action] == "ok").tolist() == ds.labels[action].tolist()
    rolled_out = ds.reasons["pour"] != "lift_failed"
    assert rolled_out.any()  # antipodal grasps of the can: at least one is held
    steps = ds.metrics["pour"]["simulated_steps"]  # numbers where it rolled out, else NaN
    assert np.isfinite(steps[rolled_out]).all() and np.isnan(steps[~rolled_out]).all()
    index = int(np.flatnonzero(rolled_out)[0])
    assert main(["replay", str(out), "--index", str(index), "--action", "pour", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["match"] is True and result["metrics_match"] is True


def test_users_grasps_from_json_and_npz(tmp_path, capsys):
    grasps = tmp_path / "mine.json"
    side, away = [0, 0, 0.06, 1, 1, 1, 1], [0.2, 0, 0.06, 0.5, 0.5, 0.5, 0.5]
    below = [0, 0, -0.05, 0.5, 0.5, 0.5, 0.5]  # in the table: judged before any physics
    grasps.write_text(json.dumps({"coke_can": [side, away, below]}))  # q normalised on the way in
    out = tmp_path / "mine.h5"
    base = ["generate", "--actions", "lift", "--workers", "1"]
    assert main([*base, "--grasps", str(grasps), "--out", str(out)]) == 0
    ds = gd.open(out)
    assert ds.sampler.tolist() == ["given"] * 3
    assert ds.poses[0, 3:] == pytest.approx([0.5] * 4)
    for pose, reason in zip(ds.poses, ds.reasons["lift"], strict=True):  # as `graspsim trial`
        assert reason == label_grasp("coke_can", pose)["results"]["lift"]["reason"]
    assert ds.labels["lift"].tolist() == [True, False, False]
    assert ds.reasons["lift"][2] == "collision"
    capsys.readouterr()
    video = tmp_path / "collision.mp4"
    assert main(["replay", str(out), "--index", "2", "-o", str(video), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["match"] is True
    assert video.stat().st_size > 1000
    npz = tmp_path / "sampled.npz"
    assert main(["grasps", "sample", "coke_can", "-n", "2", "-o", str(npz)]) == 0
    capsys.readouterr()
    out2 = tmp_path / "sampled.h5"
    assert main([*base, "--grasps", str(npz), "--out", str(out2)]) == 0
    ds2 = gd.open(out2)
    with np.load(npz) as sampled:
        assert np.allclose(ds2.poses, sampled["grasps"], rtol=0, atol=1e-12)
        assert np.array_equal(ds2.width_m, sampled["width_m"])
    assert ds2.sampler.tolist() == ["antipodal"] * 2


def test_config_file_and_flags(tmp_path):
    from graspsim.generate import job_from_settings, run_options_from_settings, settings_from

    toml = tmp_path / "job.toml"
    toml.write_text(
        'objects = ["mug", "coke_can"]\ngrasps_per_object = 6\nsampler = "mixed"\n'
        'uniform_share = 0.5\nseed = 2\nout = "x.h5"\nworkers = 3\n'
        "[config.contents]\ncount = 16\n"
    )
    settings = settings_from(toml, {"seed": 5, "fidelity": "reference", "objects": None})
    job, options = job_from_settings(settings), run_options_from_settings(settings)
    assert job.objects == ("mug_classic", "mug_tall", "mug_wide", "coke_can")  # a family
    assert job.seed == 5 and job.config.fidelity == "reference"  # flags win
    assert job.config.contents.count == 16 and options.workers == 3
    units = job.units()
    assert len(units) == 4 * 2 and [u.size for u in units[:2]] == [4, 2]
    assert units[0].samplers == ("antipodal", "uniform") * 2
    assert job.to_dict()["sim"]["contents"]["count"] == 16


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--objects", "coke_cann"], "unknown object or family 'coke_cann' (did you mean"),
        (["--objects", "coke_can", "--actions", "lift,juggle"], "unknown action 'juggle'"),
        (["--objects", "coke_can", "--resume", "--overwrite"], "contradict"),
        (["--objects", "coke_can", "--ray-address", "auto"], "--ray-address needs"),
    ],
)
def test_bad_jobs_are_refused_and_write_nothing(tmp_path, capfd, argv, match):
    before = _listing(tmp_path)
    _refused(capfd, ["generate", *argv, "--out", str(tmp_path / "d.h5")], match)
    assert _listing(tmp_path) == before


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ({"coke_can": [[0, 0, 0.06, 0, 0, 1]]}, "7-number poses"),
        ({"coke_can": [[0, 0, "x", 0, 0, 0, 1]]}, "7 numbers"),
        ({"coke_can": [[0, 0, float("nan"), 0, 0, 0, 1]]}, "grasp 0: pose contains NaN"),
        ({"coke_can": [[0, 0, 0.06, 0, 0, 0, 0]]}, "quaternion is zero"),
        ({"no_such_thing": [[0, 0, 0.06, 0, 0, 0, 1]]}, "unknown object"),
        ([1, 2], "mapping object names"),
    ],
)
def test_malformed_grasp_files_are_refused(tmp_path, capfd, content, match):
    grasps = tmp_path / "g.json"
    grasps.write_text(json.dumps(content))
    before = _listing(tmp_path)
    _refused(capfd, ["generate", "--grasps", str(grasps), "--out", str(tmp_path / "d.h5")], match)
    assert _listing(tmp_path) == before


def test_existing_and_damaged_outputs_are_refused(reference, tmp_path, capfd):
    out = tmp_path / "data.h5"
    shutil.copy(reference, out)
    truncated, foreign, newer = tmp_path / "t.h5", tmp_path / "f.h5", tmp_path / "n.h5"
    truncated.write_bytes(reference.read_bytes()[:4096])
    with h5py.File(foreign, "w") as f:
        f["something"] = np.arange(3)
    shutil.copy(reference, newer)
    with h5py.File(newer, "a") as f:
        f.attrs["format_version"] = 99
    before = _listing(tmp_path)
    _refused(capfd, ["generate", *JOB, "--out", str(out)], "exists")
    _refused(capfd, ["generate", *JOB, "--seed", "4", "--out", str(out), "--resume"],
             "job.seed is 3 in the file, 4 asked")  # fmt: skip
    for path, match in ((truncated, "truncated"), (foreign, "not a graspsim dataset"),
                        (newer, "newer")):  # fmt: skip
        _refused(capfd, ["inspect", str(path)], match)
        _refused(capfd, ["replay", str(path), "--index", "0"], match)
        _refused(capfd, ["generate", *JOB, "--out", str(path), "--resume"], match)
    _refused(capfd, ["replay", str(out), "--index", "8"], "out of range")
    _refused(capfd, ["replay", str(out), "--index", "0", "--action", "pour"], "not in the dataset")
    assert _listing(tmp_path) == before
    # The same job resumed on its complete file has nothing to do.
    assert main(["generate", *JOB, "--out", str(out), "--resume"]) == 0
    assert "nothing to do" in capfd.readouterr().out


def test_ray_backend_without_ray_gives_the_install_hint(tmp_path, capfd, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    _refused(capfd, ["generate", "--objects", "coke_can", "--backend", "ray",
                     "--out", str(tmp_path / "d.h5")],
             "the ray backend needs Ray: pip install 'graspsim[ray]'")  # fmt: skip
    assert list(tmp_path.iterdir()) == []


def test_help_lists_the_workflow_and_every_command_has_an_example():
    parser = build_parser()
    text = parser.format_help()
    order = [text.index(f"    {name} ") for name in ("objects", "grasps", "trial", "generate",
                                                       "inspect", "replay")]  # fmt: skip
    assert order == sorted(order) and "generates physics-validated" in text
    commands = next(a for a in parser._actions if a.dest == "command")
    for name, sub in commands.choices.items():
        assert "example:\n  graspsim " in sub.format_help(), name
