"""`graspsim trial` and `graspsim bench` from the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspsim.cli import main

SIDE = ["0", "0", "0.06", "0.5", "0.5", "0.5", "0.5"]


def _refused(capfd, argv, match):
    with pytest.raises(SystemExit) as raised:
        raise SystemExit(main(argv))
    err = capfd.readouterr().err.strip()
    assert raised.value.code == 2
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and match in err, err


def test_trial_json_reports_lift_with_metrics(capsys):
    assert main(["trial", "coke_can", "--pose", *SIDE, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["object"] == "coke_can"
    assert data["pose"] == pytest.approx([0, 0, 0.06, 0.5, 0.5, 0.5, 0.5])
    lift = data["results"]["lift"]
    assert lift["valid"] is True and lift["reason"] == "ok"
    for key in ("object_in_gripper", "slip_m", "rotation_deg", "max_penetration_m",
                "final_width_m", "left_pad_contacts", "right_pad_contacts"):  # fmt: skip
        assert key in lift["metrics"]


def test_negative_values_and_a_non_unit_quaternion_are_accepted(capsys):
    # The paper's style of pose: negative numbers are values, not flags; q is normalised.
    argv = ["trial", "coke_can", "--pose", "-0.02", "0", "0.06", "1", "-1", "-1", "1", "--json"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["pose"][3:] == pytest.approx([0.5, -0.5, -0.5, 0.5])
    assert "lift" in data["results"]


@pytest.mark.parametrize(
    ("pose", "match"),
    [
        (["0", "0", "nan", "0", "0", "0", "1"], "finite"),
        (["0", "0", "0.06", "0", "0", "0", "0"], "quaternion is zero"),
        (["0", "0", "0.06", "0", "0", "0"], "--pose"),
    ],
)
def test_bad_poses_are_refused(capfd, pose, match):
    _refused(capfd, ["trial", "coke_can", "--pose", *pose], match)


def test_wider_than_the_gripper_is_refused(capfd):
    # Closing along x through the floor of the 270 mm plate: wider than the 90 mm opening.
    _refused(capfd, ["trial", "plate_dinner", "--pose", "0", "0", "0.002", "0", "0", "0", "1"],
             "wider than the gripper")  # fmt: skip


def test_unknown_object_and_action_are_refused(capfd):
    _refused(capfd, ["trial", "teapot", "--pose", *SIDE], "unknown object")
    _refused(capfd, ["trial", "coke_can", "--pose", *SIDE, "--action", "juggle"], "unknown action")


@pytest.mark.slow
def test_video_is_an_h264_mp4_of_the_rollout(tmp_path, capsys):
    import imageio.v2 as imageio

    out = tmp_path / "lift.mp4"
    assert main(["trial", "coke_can", "--pose", *SIDE, "--video", str(out)]) == 0
    reader = imageio.get_reader(out)
    meta = reader.get_meta_data()
    frames = [frame for frame in reader]
    assert meta["codec"] == "h264"
    assert 25 <= meta["fps"] <= 35
    assert frames[0].shape[0] >= 240 and frames[0].shape[1] >= 320
    assert len(frames) >= 0.9 * meta["fps"] * 2.5  # the whole ~2.7 s rollout
    assert abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 1  # it moves


def test_bench_reports_both_fidelities_and_their_ratios(capsys):
    argv = ["bench", "--section", "labelling", "--object", "coke_can", "--trials", "1", "--json"]
    assert main(argv) == 0
    figures = json.loads(capsys.readouterr().out)
    for key in ("lift_trials_per_s", "lift_trials_per_s_reference", "lift_speedup",
                "overhead_ratio", "labelled_grasps_per_s", "labelled_grasps_per_s_reference",
                "labelled_speedup", "workers_2_speedup"):  # fmt: skip
        assert figures[key] > 0, key
    assert figures["lift_trials"] == 1 and figures["labels_compared"] == 6
    assert 0 <= figures["label_agreement"] <= 1


def test_bench_refuses_an_unknown_section(capsys):
    assert main(["bench", "--section", "juggling"]) == 2
    assert capsys.readouterr().err.startswith("error: unknown bench section")


def test_trial_perturb_reports_robust_rates_beside_the_nominal_label(capsys):
    argv = ["trial", "coke_can", "--pose", *SIDE, "--perturb", "3", "--perturb-seed", "1"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    lift = data["results"]["lift"]
    assert lift["valid"] is True and lift["reason"] == "ok"  # the nominal label, as ever
    robust = lift["robust"]
    # Adaptive K: up to 3 worlds, fewer once the verdict is decided.
    assert robust["max_trials"] == 3 and 1 <= robust["trials"] <= 3
    assert 0 <= robust["successes"] <= robust["trials"]
    assert robust["valid"] == (robust["rate"] >= 0.8)
    lo, hi = robust["interval"]
    assert 0.0 <= lo <= robust["rate"] <= hi <= 1.0
    assert main(argv) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("lift: valid (ok) · robust ") and f"/{robust['trials']} = " in line


@pytest.mark.parametrize(
    ("flags", "match"),
    [
        (["--perturb", "0"], "at least 1"),
        (["--perturb", "65"], "--perturb-max"),
        (["--perturb", "2", "--perturb-max", "1"], "--perturb-max"),
        (["--perturb", "2", "--perturb-seed", "-1"], "--perturb-seed"),
        (["--perturb-full"], "needs --perturb"),
    ],
)
def test_bad_perturbation_counts_are_refused(capfd, flags, match):
    _refused(capfd, ["trial", "coke_can", "--pose", *SIDE, *flags], match)


@pytest.mark.slow
def test_perturb_full_films_every_world_one_after_another_captioned(tmp_path, capsys):
    """``--perturb K --perturb-full --video``: the nominal lift and all K perturbed ones, each
    world's frames captioned with its outcome (the text box darkens the top-left corner)."""
    import imageio.v2 as imageio

    nominal, robust = tmp_path / "nominal.mp4", tmp_path / "robust.mp4"
    assert main(["trial", "coke_can", "--pose", *SIDE, "--video", str(nominal)]) == 0
    capsys.readouterr()
    argv = ["trial", "coke_can", "--pose", *SIDE, "--perturb", "2", "--perturb-full"]
    assert main([*argv, "--video", str(robust), "--json"]) == 0
    lift = json.loads(capsys.readouterr().out)["results"]["lift"]
    assert lift["robust"]["trials"] == 2  # not adaptive: every world rolled out
    one = [frame for frame in imageio.get_reader(nominal)]
    three = [frame for frame in imageio.get_reader(robust)]
    assert 2.5 * len(one) < len(three) < 3.5 * len(one)
    corner = np.mean([frame[8:22, 10:120].mean() for frame in three])
    plain = np.mean([frame[8:22, 10:120].mean() for frame in one])
    assert corner < plain - 30
