"""``graspsim gripper add``: the user's own hand (the Rethink gripper of tests/data/grippers,
adapted from robosuite 1.5.2) is checked, measured, stored under ``$GRASPSIM_HOME/grippers``
and then serves every ``--gripper`` flag; each broken spec is refused with one ``error:`` line,
exit 2, and nothing left behind."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from graspsim.assets.grippers import GRIPPERS, all_grippers, get_gripper
from graspsim.assets.grippers.user import (
    MIN_OPENING_M,
    SPEC_FILE,
    validate_gripper,
)
from graspsim.cli import main
from graspsim.errors import InputError

HAND = Path(__file__).parent / "data" / "grippers" / "rethink"
SPEC = HAND / "gripper.toml"
SIDE_GRASP = [0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5]  # the can from the side (tests/test_trial.py)


def _refused(capfd, argv: list[str], match: str) -> str:
    assert main(argv) == 2
    err = capfd.readouterr().err.strip()
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and match in err, err
    return err


@pytest.fixture(scope="module")
def added(tmp_path_factory) -> Path:
    """A home holding the Rethink hand, added through the CLI once for the module."""
    home = tmp_path_factory.mktemp("gripper_home")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GRASPSIM_HOME", str(home))
        assert main(["gripper", "add", str(SPEC)]) == 0
    return home


@pytest.fixture
def home(added, monkeypatch) -> Path:
    monkeypatch.setenv("GRASPSIM_HOME", str(added))
    return added


# ------------------------------------------------------------------------------ a user hand


def test_add_stores_the_model_and_the_measured_spec(home):
    folder = home / "grippers" / "rethink"
    assert sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()) == [
        SPEC_FILE,
        "model/gripper.xml",
        "model/meshes/electric_gripper_base.stl",
        "model/meshes/half_round_tip.stl",
        "model/meshes/standard_narrow.stl",
    ]
    record = json.loads((folder / SPEC_FILE).read_text())
    spec = get_gripper("rethink")
    assert spec.mjcf_path == folder / "model" / "gripper.xml"
    stored = record["spec"]["max_opening_m"]
    assert stored == spec.max_opening_m == record["figures"]["max_opening_m"]
    assert spec.max_opening_m == pytest.approx(0.0788, abs=1e-4)  # 2 x 39.4 mm
    assert spec.finger_force_n == pytest.approx(20.0, abs=0.5)  # robosuite's 20 N limit
    assert spec.pad_size_m == pytest.approx((0.008, 0.007, 0.033))
    assert spec.palm_behind_grasp_m == pytest.approx(0.0624, abs=1e-4)
    assert not [p for p in (home / "grippers").iterdir() if p.name.startswith(".")]


def test_gripper_measures_and_lists_the_user_hand(home, capsys):
    assert main(["gripper", "--gripper", "rethink", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["name"] == "rethink"
    assert figures["max_opening_m"] == pytest.approx(0.0788, abs=1e-4)
    assert figures["finger_force_n"] == pytest.approx(20.0, abs=0.5)
    assert figures["finger_length_m"] == pytest.approx(0.0499, abs=1e-4)
    assert main(["gripper", "--list", "--json"]) == 0
    hands = {h["name"]: h for h in json.loads(capsys.readouterr().out)}
    assert list(hands) == [*GRIPPERS, "rethink"]
    assert hands["rethink"]["source"] == "user" and hands["tiago"]["source"] == "builtin"
    assert list(GRIPPERS) == ["tiago", "panda", "robotiq_2f85"]  # the built-ins alone
    assert "rethink" in all_grippers()
    assert main(["gripper", "--list"]) == 0
    assert "rethink (user): opens 78.8 mm, 20 N a pad" in capsys.readouterr().out


def test_a_trial_with_the_user_hand_holds_the_can(home, capsys):
    argv = ["trial", "coke_can", "--pose", *map(str, SIDE_GRASP), "--gripper", "rethink", "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["gripper"] == "rethink"
    assert result["results"]["lift"]["valid"], result["results"]["lift"]


def test_generate_with_the_user_hand_and_replay_from_the_file(home, tmp_path, capsys, monkeypatch):
    out = tmp_path / "rethink.h5"
    argv = ["generate", "--objects", "coke_can", "--grasps-per-object", "2", "--gripper",
            "rethink", "--actions", "lift", "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["inspect", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["gripper"]["name"] == "rethink"
    # Replay on a machine that never had the hand: the file alone rebuilds it.
    monkeypatch.setenv("GRASPSIM_HOME", str(tmp_path / "elsewhere"))
    with pytest.raises(InputError, match="unknown gripper 'rethink'"):
        get_gripper("rethink")
    assert main(["replay", str(out), "--index", "0", "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert replayed["gripper"] == "rethink" and replayed["match"], replayed


def test_the_built_in_hands_and_a_users_generate_replay_and_train(home, tmp_path, capsys):
    """Issue 11's done-when: tiago, panda, robotiq_2f85 and the added Rethink hand label the same
    objects in one file, every hand's grasps replay to their labels, and F trains with the
    user's hand held out."""
    hands = ["tiago", "panda", "robotiq_2f85", "rethink"]
    out = tmp_path / "hands.h5"
    argv = ["generate", "--objects", "coke_can,mug_classic", "--grasps-per-object", "4",
            "--sampler", "mixed", "--actions", "lift", "--gripper", ",".join(hands), "--seed",
            "0", "--workers", "2", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["inspect", str(out), "--json"]) == 0
    assert [g["name"] for g in json.loads(capsys.readouterr().out)["gripper"]] == hands
    import graspsim.dataset as gd

    ds = gd.open(out)
    for index, name in enumerate(hands):
        grasp = int(np.flatnonzero(ds.gripper_index == index)[0])
        assert main(["replay", str(out), "--index", str(grasp), "--json"]) == 0
        replayed = json.loads(capsys.readouterr().out)
        assert replayed["gripper"] == name and replayed["match"], replayed
    model = tmp_path / "model"
    argv = ["train", str(out), "--out", str(model), "--features", "geometric", "--split",
            "gripper", "--hold-out", "rethink", "--json"]  # fmt: skip
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["grippers"]["test"] == ["rethink"]
    card = json.loads((model / "card.json").read_text())
    assert sorted(g["name"] for g in card["grippers"]) == sorted(hands[:3])


def test_built_in_hands_pass_the_checks():
    for spec in GRIPPERS.values():
        checked, figures = validate_gripper(spec)
        assert checked.max_opening_m == pytest.approx(spec.max_opening_m, abs=2e-4)
        assert checked.finger_force_n == pytest.approx(spec.finger_force_n, rel=0.02)
        assert checked.pad_size_m == pytest.approx(spec.pad_size_m)
        assert checked.palm_behind_grasp_m == pytest.approx(spec.palm_behind_grasp_m, abs=1e-4)


def test_overwrite_rename_claims_and_remove(tmp_path, monkeypatch, capfd):
    monkeypatch.setenv("GRASPSIM_HOME", str(tmp_path))
    spec = _copy(tmp_path / "src")
    text = spec.read_text() + "max_opening_m = 0.1\nfinger_force_n = 20.0\n"
    spec.write_text(text)
    assert main(["gripper", "add", str(spec), "--name", "my_hand", "--json"]) == 0
    captured = capfd.readouterr()
    assert json.loads(captured.out)["name"] == "my_hand"
    assert "warning: max_opening_m: the spec says 0.1" in captured.err
    assert "finger_force_n" not in captured.err  # within 10 %: no warning
    assert get_gripper("my_hand").max_opening_m == pytest.approx(0.0788, abs=1e-4)
    _refused(capfd, ["gripper", "add", str(spec), "--name", "my_hand"], "exists (use --overwrite")
    assert main(["gripper", "add", str(spec), "--name", "my_hand", "--overwrite"]) == 0
    assert main(["gripper", "remove", "my_hand"]) == 0
    assert not (tmp_path / "grippers" / "my_hand").exists()
    capfd.readouterr()
    _refused(capfd, ["gripper", "remove", "my_hand"], "no user gripper named 'my_hand'")
    _refused(capfd, ["gripper", "remove", "panda"], "built-in")


# ------------------------------------------------------------------------------ refusals


def _copy(folder: Path) -> Path:
    shutil.copytree(HAND, folder)
    return folder / "gripper.toml"


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new))


def _toml(old: str, new: str):
    return lambda spec: _edit(spec, old, new)


def _xml(old: str, new: str):
    return lambda spec: _edit(spec.parent / "gripper.xml", old, new)


def _remove_line(key: str):
    def edit(spec: Path) -> None:
        lines = spec.read_text().splitlines()
        spec.write_text("\n".join(line for line in lines if not line.startswith(key)) + "\n")

    return edit


CASES = {
    "malformed toml": (_toml('grasp_site = "grasp"', "grasp_site = "), "not valid TOML"),
    "missing key": (_remove_line("grasp_site"), "missing key 'grasp_site'"),
    "unknown key": (
        _toml('mount_site = "mount"', 'mount_site = "mount"\nmount = 1'),
        "unknown key 'mount'",
    ),  # fmt: skip
    "one pad": (
        _toml('pads = ["left_pad", "right_pad"]', 'pads = ["left_pad"]'),
        "'pads' must be a list of 2 names",
    ),  # fmt: skip
    "text for a number": (
        _toml("open_ctrl = 0.0394", 'open_ctrl = "open"'),
        "'open_ctrl' must be a finite number",
    ),  # fmt: skip
    "no mjcf": (_toml('mjcf = "gripper.xml"', 'mjcf = "hand.xml"'), "MJCF file is missing"),
    "mjcf not xml": (
        lambda s: (s.parent / "gripper.xml").write_text("<mujoco><worldbody>"),
        "does not parse",
    ),  # fmt: skip
    "not mujoco": (
        lambda s: (s.parent / "gripper.xml").write_text("<html></html>"),
        "does not parse",
    ),  # fmt: skip
    "bad attribute": (
        _xml('kv="0" forcerange', 'kv="0" bogus="1" forcerange'),
        "'bogus' is not a valid attribute",
    ),  # fmt: skip
    "mesh corrupt": (
        lambda s: (s.parent / "meshes" / "half_round_tip.stl").write_text("junk"),
        "does not compile",
    ),  # fmt: skip
    "mesh missing": (
        lambda s: (s.parent / "meshes" / "half_round_tip.stl").unlink(),
        "references a missing file",
    ),  # fmt: skip
    "no such joint": (
        _toml(
            'finger_joints = ["left_finger", "right_finger"]',
            'finger_joints = ["left_finger", "middle_finger"]',
        ),
        "no joint named 'middle_finger'",
    ),  # fmt: skip
    "no such actuator": (
        _toml(
            'finger_actuators = ["left_finger", "right_finger"]', 'finger_actuators = ["fingers"]'
        ),
        "no actuator named 'fingers'",
    ),  # fmt: skip
    "no such pad": (
        _toml('"left_pad", "right_pad"', '"left_pad", "right_tip"'),
        "no geom named 'right_tip'",
    ),  # fmt: skip
    "no such site": (
        _toml('grasp_site = "grasp"', 'grasp_site = "tcp"'),
        "no site named 'tcp'",
    ),  # fmt: skip
    "pad not a box": (
        _xml(
            '<geom size="0.004 0.0035 0.0165"', '<geom type="ellipsoid" size="0.004 0.0035 0.0165"'
        ),
        "pad 'left_pad' is not a box",
    ),  # fmt: skip
    "pads swapped": (
        _toml('"left_pad", "right_pad"', '"right_pad", "left_pad"'),
        "must sit on the grasp site's -x",
    ),  # fmt: skip
    "one finger stays": (
        _xml('joint="right_finger" kp', 'joint="left_finger" kp'),
        "do not close towards each other",
    ),  # fmt: skip
    "pad tilted": (
        _xml(
            '<geom name="right_pad" class="pad"',
            '<geom name="right_pad" class="pad" euler="0 0.2 0"',
        ),
        "the pads are not parallel",
    ),  # fmt: skip
    "opens too little": (
        _toml("open_ctrl = 0.0394", "open_ctrl = 0.005"),
        f"at least {1000 * MIN_OPENING_M:g} mm",
    ),  # fmt: skip
    "ctrl out of range": (
        _toml("closed_ctrl = -0.005", "closed_ctrl = -0.05"),
        "outside actuator 'left_finger'",
    ),  # fmt: skip
    "site off centre": (
        _xml('pos="0 0 -0.1024" quat', 'pos="0.01 0 -0.1024" quat'),
        "not midway between the pads",
    ),  # fmt: skip
    "no gravcomp": (
        _xml(
            '<body name="left_finger_link" pos="0.00855 0 -0.0444" gravcomp="1">',
            '<body name="left_finger_link" pos="0.00855 0 -0.0444">',
        ),
        "'left_finger_link' lacks gravcomp",
    ),  # fmt: skip
    "no collision class": (
        _xml('class="collision"', 'class="colliders"'),
        "no default class 'collision'",
    ),  # fmt: skip
    "a built-in's name": (_toml('name = "rethink"', 'name = "panda"'), "built-in hand's"),
    "a bad name": (_toml('name = "rethink"', 'name = "My Hand"'), "gripper name 'My Hand'"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_broken_spec_is_refused_and_leaves_nothing(case, tmp_path, monkeypatch, capfd):
    home = tmp_path / "home"
    monkeypatch.setenv("GRASPSIM_HOME", str(home))
    spec = _copy(tmp_path / "src")
    edit, match = CASES[case]
    edit(spec)
    _refused(capfd, ["gripper", "add", str(spec)], match)
    grippers = home / "grippers"
    assert not grippers.exists() or not list(grippers.iterdir())


def test_a_missing_spec_file_is_refused(tmp_path, monkeypatch, capfd):
    monkeypatch.setenv("GRASPSIM_HOME", str(tmp_path / "home"))
    _refused(capfd, ["gripper", "add", str(tmp_path / "none.toml")], "no such spec file")
    assert not (tmp_path / "home").exists()
