"""The command line as a whole: usage errors, the gripper's measured figures."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from graspsim.cli import main


def test_gripper_json_is_measured_in_simulation(capsys):
    assert main(["gripper", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert 0.085 <= figures["max_opening_m"] <= 0.095
    assert 14.0 <= figures["finger_force_n"] <= 16.5
    assert figures["pad_size_m"] == pytest.approx([0.01, 0.05, 0.11])


@pytest.mark.parametrize(
    "argv", [["fly"], ["objects"], ["objects", "list", "--colour"], ["grasps", "sample"]]
)
def test_usage_errors_are_one_line_and_exit_2(capfd, argv):
    with pytest.raises(SystemExit) as raised:
        main(argv)
    assert raised.value.code == 2
    err = capfd.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: "), err


def test_console_script_runs_from_any_folder(tmp_path):
    """The installed entry point works outside the repository (assets travel with the package)."""
    result = subprocess.run(
        [sys.executable, "-m", "graspsim", "objects", "list", "--json"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "coke_can" in {row["name"] for row in json.loads(result.stdout)}
