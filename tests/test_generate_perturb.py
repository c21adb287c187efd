"""`graspsim generate --perturb K`: robust labels beside the nominal ones, resumable, replayable."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.cli import main
from graspsim.config import PerturbationConfig
from graspsim.dataset import schema

BASE = [
    "--objects", "coke_can", "--grasps-per-object", "2", "--actions", "lift,clean",
    "--chunk-size", "1", "--seed", "3",
]  # fmt: skip
JOB = [*BASE, "--perturb", "3", "--perturb-seed", "2"]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def perturbed(tmp_path_factory, session_home) -> Path:
    out = tmp_path_factory.mktemp("perturb") / "perturbed.h5"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(session_home))
        assert main(["generate", *JOB, "--workers", "1", "--out", str(out)]) == 0
    return out


def _refused(capfd, argv: list[str], match: str) -> None:
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and match in err, err


def test_robust_columns_sit_beside_the_nominal_labels(perturbed, tmp_path):
    with h5py.File(perturbed) as f:
        for action in ("lift", "clean"):
            trials = f[schema.robust_path(action, "trials")][:]
            successes = f[schema.robust_path(action, "successes")][:]
            valid = f[schema.robust_path(action, "valid")][:]
            outcomes = f[schema.robust_path(action, "outcomes")][:]
            rolled = f[schema.robust_path(action, "rolled")][:]
            assert trials.dtype == np.int16 and successes.dtype == np.int16
            assert valid.dtype == bool and outcomes.shape == (2, 3) and outcomes.dtype == bool
            assert rolled.shape == (2, 3) and rolled.dtype == bool
            # Adaptive K: each action's worlds are the first `trials`, and only they count.
            assert ((trials >= 1) & (trials <= 3)).all()
            assert np.array_equal(rolled, np.arange(3) < trials[:, None])
            assert not (outcomes & ~rolled).any()
            assert np.array_equal(successes, outcomes.sum(axis=1))
            assert np.array_equal(valid, successes / trials >= 0.8)
    # The nominal labels are those of the same job without perturbed worlds.
    plain = tmp_path / "plain.h5"
    assert main(["generate", *BASE, "--workers", "1", "--out", str(plain)]) == 0
    a, b = gd.open(perturbed), gd.open(plain)
    assert not b.robust and sorted(a.robust) == ["clean", "lift"]
    for action in ("lift", "clean"):
        assert np.array_equal(a.labels[action], b.labels[action])
        assert np.array_equal(a.reasons[action], b.reasons[action])
    # --perturb-full rolls every action out in all K worlds, the adaptive run's among them.
    full = tmp_path / "full.h5"
    assert main(["generate", *JOB, "--perturb-full", "--workers", "1", "--out", str(full)]) == 0
    c = gd.open(full)
    assert not c.sim_config.perturbation.adaptive
    for action in ("lift", "clean"):
        rolled = a.robust[action]["rolled"]
        assert c.robust[action]["rolled"].all() and (c.robust[action]["trials"] == 3).all()
        assert np.array_equal(
            a.robust[action]["outcomes"][rolled], c.robust[action]["outcomes"][rolled]
        )


def test_the_perturbation_settings_are_recorded_and_round_trip(perturbed, capsys):
    dataset = gd.open(perturbed)
    assert dataset.sim_config.perturbation == PerturbationConfig(trials=3, seed=2)
    assert main(["inspect", str(perturbed), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    robust = summary["actions"]["lift"]["robust"]
    assert robust["trials"] == 3 and 0 <= robust["valid_fraction"] <= 1
    assert "robust_valid_fraction" in summary["objects"]["coke_can"]
    assert main(["inspect", str(perturbed)]) == 0
    assert "robust" in capsys.readouterr().out


def test_replay_re_simulates_each_perturbed_world_from_the_file(perturbed, capfd):
    robust = gd.open(perturbed).robust["lift"]
    outcomes, rolled = robust["outcomes"], robust["rolled"]
    argv = ["replay", str(perturbed), "--index", "0", "--action", "lift"]
    for k in np.flatnonzero(rolled[0]).tolist():
        assert main([*argv, "--perturbation", str(k), "--json"]) == 0
        result = json.loads(capfd.readouterr().out)
        assert result["stored"] is bool(outcomes[0, k]) and result["match"] is True, result
        assert result["perturbation"]["index"] == k
    # A world adaptive K did not roll out has no stored outcome to compare with: refused.
    for k in np.flatnonzero(~rolled[0]).tolist():
        _refused(capfd, [*argv, "--perturbation", str(k)], "was not rolled out")
    _refused(capfd, [*argv, "--perturbation", "3"], "out of range")


def test_sigkill_then_resume_equals_one_run(perturbed, tmp_path, capfd):
    out = tmp_path / "killed.h5"
    parts = tmp_path / "killed.h5.parts"
    command = [sys.executable, "-m", "graspsim", "generate", *JOB, "--workers", "1",
               "--out", str(out)]  # fmt: skip
    process = subprocess.Popen(command, start_new_session=True, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not list(parts.glob("*.npz")) and time.monotonic() < deadline:
            assert process.poll() is None
            time.sleep(0.01)
        process.send_signal(signal.SIGKILL)
        process.wait()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    assert not out.exists() and len(list(parts.glob("*.npz"))) == 1
    _refused(
        capfd,
        ["generate", *JOB[:-1], "5", "--out", str(out), "--resume"],
        "perturbation.seed is 2 in the file, 5 asked",
    )
    assert main(["generate", *JOB, "--workers", "1", "--out", str(out), "--resume"]) == 0
    assert gd.differences(gd.open(perturbed), gd.open(out)) == []


@pytest.mark.parametrize(
    ("flags", "match"),
    [
        (["--perturb", "0"], "at least 1"),
        (["--perturb", "65"], "--perturb-max"),
        (["--perturb", "2", "--perturb-seed", "-1"], "perturb_seed"),
    ],
)
def test_bad_perturbation_counts_are_refused(tmp_path, capfd, flags, match):
    out = tmp_path / "bad.h5"
    _refused(capfd, ["generate", *BASE, *flags, "--out", str(out)], match)
    assert not out.exists()


def test_a_negative_sigma_in_the_job_file_is_refused(tmp_path, capfd):
    job = tmp_path / "job.toml"
    job.write_text('objects = "coke_can"\n[config.perturbation]\ntranslation_sigma_m = -0.002\n')
    out = tmp_path / "bad.h5"
    _refused(capfd, ["generate", "--config", str(job), "--out", str(out)], "translation_sigma_m")
    assert not out.exists()
