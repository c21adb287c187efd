"""``graspsim execute``: the four kitchen scenarios in physics, the vote's ranking, the refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.learn.features import SCHEMAS
from graspsim.learn.train import TrainedModel
from graspsim.learn.vote import MajorityVote
from graspsim.plan.execute import CandidateSource, execute
from graspsim.plan.scenarios import SCENARIOS
from graspsim.sim.judge import HELD_REASONS

REQUIRED = ("success", "grasp", "attempts", "ik_time_s", "planning_time_s", "path_length_rad",
            "reason")  # fmt: skip


def _refused(capfd, argv, match):
    capfd.readouterr()
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse refuses a bad flag value itself
        code = exit_.code
    assert code == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and match in err[0], err


def test_refusals(capfd, tmp_path):
    base = ["execute", "--object", "coke_can", "--action", "pour"]
    _refused(capfd, ["execute", "--object", "no_such_thing", "--action", "pour"], "unknown object")
    _refused(capfd, ["execute", "--object", "coke_can", "--action", "juggle"], "unknown action")
    (tmp_path / "model").mkdir()
    _refused(capfd, [*base, "--model", str(tmp_path / "model")], "not a model directory")
    (tmp_path / "model" / "card.json").write_text("{not json")
    _refused(capfd, [*base, "--model", str(tmp_path / "model")], "")
    _refused(capfd, [*base, "--object-yaw", "nan"], "finite")
    video = tmp_path / "v.mp4"
    _refused(capfd, [*base, "--model", str(tmp_path / "none"), "--video", str(video)], "model")
    assert not video.exists()


def _check_executed(result: dict, scenario) -> None:
    assert all(key in result for key in REQUIRED)
    assert result["success"], (result["reason"], result.get("execution"))
    assert result["reason"] == "ok" and result["execution"]["lift"]["reason"] in HELD_REASONS
    assert result["execution"]["arm_contacts"] == []
    assert len(result["grasp"]) == 7 and result["attempts"] >= 1
    assert result["path_length_rad"] > 0 and result["ik_time_s"] > 0
    executed = result["attempt_log"][-1]
    assert executed["reason"] == "ok" and executed["floating"]["valid"]  # physics confirmed it
    assert all(entry["reason"] != "ok" for entry in result["attempt_log"][:-1])
    if scenario.handle_beyond_x_m is not None:
        assert result["grasp"][0] > scenario.handle_beyond_x_m


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pour_coke_can", "serve_mug", "pull_pan"])
def test_scenario(name):
    scenario = SCENARIOS[name]
    report = execute(
        get_object(scenario.object_name), scenario.action, seed=0,
        object_yaw_rad=scenario.object_yaw_rad,
        candidates=CandidateSource(keep=scenario.grasp_filter()),
    )  # fmt: skip
    _check_executed(report.to_dict(), scenario)


@pytest.mark.slow
def test_the_coke_can_goes_in_the_bin_from_the_command_line(capsys):
    """The paper's second scenario, through the CLI, with its JSON."""
    assert main(["execute", "--object", "coke_can", "--action", "clean", "--seed", "0",
                 "--json"]) == 0  # fmt: skip
    result = json.loads(capsys.readouterr().out)
    _check_executed(result, SCENARIOS["bin_coke_can"])
    assert result["execution"]["action"]["metrics"]["in_bin"]


class _Height:
    """A stand-in classifier: P(valid) = the grasp's height in the object / 0.12 m."""

    classes_ = np.array([0, 1])

    def predict_proba(self, X):
        p = np.clip(X["z"].to_numpy() / 0.12, 0, 1)
        return np.column_stack([1 - p, p])

    def predict(self, X):
        return (self.predict_proba(X)[:, 1] >= 0.5).astype(int)


@pytest.mark.slow
def test_candidates_come_in_the_votes_order():
    three = [(name, _Height()) for name in ("a", "b", "c")]
    card = {"actions": ["clean"], "dataset": {"objects": ["coke_can"]}}
    model = TrainedModel(
        SCHEMAS["geometric"], {}, MajorityVote.of_fitted(three, "hard"),
        MajorityVote.of_fitted(three, "soft"), card,
    )  # fmt: skip
    source = CandidateSource(model=model, samples=24, max_attempts=6)
    log = execute(get_object("coke_can"), "clean", candidates=source).to_dict()["attempt_log"]
    assert log and all(entry["source"] == "model" for entry in log)
    scores = [entry["score"] for entry in log]
    assert scores == sorted(scores, reverse=True) and min(scores) >= 0.5
    assert "floating" not in log[-1]  # the vote is trusted: no physics verification


def test_bench_planning_section(capsys):
    argv = ["bench", "--section", "planning", "--object", "coke_can", "--trials", "6", "--json"]
    assert main(argv) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["planning_attempts"] == 6 and figures["planning_action"] == "clean"
    reasons = figures["planning_reasons"]
    assert sum(reasons.values()) == 6 and figures["planning_planned"] == reasons.get("ok", 0)
    # The timed attempts were made: some got past the reach bound, ran the IK, and took time.
    past = 6 - figures["planning_refused_by_reach_bound"]
    assert past > 0, reasons
    assert figures["planning_median_ik_plus_rrt_ms_past_reach_bound"] > 0
    assert figures["planning_median_qp_solves_past_reach_bound"] > 0
    per_attempt = figures["planning_median_ik_plus_rrt_ms_per_attempt"]
    if 2 * past > 6:  # the median attempt is one past the bound (refused ones take microseconds)
        assert per_attempt > 0
    # Per attempt, the time with the action's check is the IK and RRT time and more.
    assert figures["planning_median_with_action_check_ms_per_attempt"] >= per_attempt
    assert figures["planning_collision_check_us"] > 0 and figures["ik_iteration_ms"] > 0


def test_a_plate_has_nothing_to_pour():
    report = execute(get_object("plate_dinner"), "pour")
    assert (report.success, report.reason, report.attempts) == (False, "no_opening", [])
