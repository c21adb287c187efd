"""`graspsim objects add`: import, repair, hollowing and every refusal path, through the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from graspsim.cli import main


def _cup_mesh() -> trimesh.Trimesh:
    """A thin-walled cup (open cavity), 80 mm wide, 90 mm tall, in metres."""
    profile = np.array(
        [[0, 0], [0.04, 0], [0.04, 0.09], [0.036, 0.09], [0.036, 0.004], [0, 0.004]], dtype=float
    )
    return trimesh.creation.revolve(profile, sections=24)


def _run(capfd, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capfd.readouterr()
    return code, out, err


def _add_json(capfd, *argv: str) -> dict:
    code, out, err = _run(capfd, "objects", "add", *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def _assert_refused(capfd, graspsim_home, argv: list[str], match: str) -> None:
    with pytest.raises(SystemExit) as raised:
        code = main(argv)
        raise SystemExit(code)
    out, err = capfd.readouterr()
    assert raised.value.code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    assert match in lines[0], lines[0]
    objects = graspsim_home / "objects"
    leftovers = [p.name for p in objects.iterdir()] if objects.is_dir() else []
    assert not [n for n in leftovers if n.startswith(".") or "refused" in n], leftovers


def test_cup_with_cavity_keeps_its_opening(tmp_path, capfd):
    path = tmp_path / "cup.obj"
    _cup_mesh().export(path)
    row = _add_json(capfd, str(path), "--name", "my_cup", "--family", "cup")
    assert row["source"] == "user" and row["family"] == "cup"
    assert row["watertight"] is True and row["n_hulls"] >= 2
    assert row["import"]["opening"] == "cavity"
    opening = row["opening"]
    assert opening["center_m"] == pytest.approx([0.0, 0.0, 0.09], abs=0.003)
    assert opening["inner_radius_m"] == pytest.approx(0.036, rel=0.15)
    assert opening["outer_radius_m"] > opening["inner_radius_m"]
    code, out, _ = _run(capfd, "objects", "list", "--json")
    assert "my_cup" in [r["name"] for r in json.loads(out)]


def test_solid_can_is_hollowed_with_the_opening_cut(tmp_path, capfd):
    solid = trimesh.creation.cylinder(radius=0.033, height=0.122, sections=32)
    path = tmp_path / "solid_can.stl"
    solid.export(path)
    row = _add_json(capfd, str(path), "--name", "scanned_can", "--family", "can", "--wall", "0.004")
    assert row["import"]["opening"] == "hollowed"
    assert row["import"]["wall_m"] == 0.004
    opening = row["opening"]
    assert opening["center_m"][2] == pytest.approx(0.122, abs=1e-3)
    assert opening["inner_radius_m"] <= 0.033 - 0.004 + 1e-6
    assert row["extents_m"] == pytest.approx([0.066, 0.066, 0.122], abs=1e-3)
    # Hollow: far lighter than the solid at the same density.
    solid_mass = solid.volume * row["density_kg_m3"]
    assert row["mass_kg"] < 0.5 * solid_mass


def test_open_box_is_repaired_and_the_volume_change_reported(tmp_path, capfd):
    box = trimesh.creation.box([0.06, 0.05, 0.04])
    box.update_faces(np.arange(len(box.faces))[2:])  # a missing face: not watertight
    path = tmp_path / "open_box.ply"
    box.export(path)
    row = _add_json(capfd, str(path), "--name", "open_box", "--family", "other")
    repair = row["import"]["repair"]
    assert repair["method"] in ("pymeshfix", "voxel")
    assert repair["volume_after_m3"] == pytest.approx(0.06 * 0.05 * 0.04, rel=0.05)
    assert repair["volume_change"] is not None
    assert row["watertight"] is True and row["opening"] is None


def test_glb_in_millimetres_with_y_up(tmp_path, capfd):
    bottle_like = trimesh.creation.cylinder(radius=30.0, height=200.0, sections=24)
    bottle_like.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    path = tmp_path / "tall.glb"
    trimesh.Scene(bottle_like).export(path)
    row = _add_json(
        capfd, str(path), "--name", "tall", "--family", "other", "--scale", "0.001", "--up", "y"
    )
    assert row["extents_m"] == pytest.approx([0.06, 0.06, 0.2], abs=1e-3)
    assert row["import"]["translation_m"][2] == pytest.approx(0.1, abs=1e-3)


def test_existing_name_needs_overwrite(tmp_path, capfd, graspsim_home):
    path = tmp_path / "box.stl"
    trimesh.creation.box([0.05, 0.05, 0.05]).export(path)
    _add_json(capfd, str(path), "--name", "dup", "--family", "other")
    argv = ["objects", "add", str(path), "--name", "dup", "--family", "other"]
    _assert_refused(capfd, graspsim_home, argv, "exists")
    trimesh.creation.box([0.05, 0.05, 0.08]).export(path)
    row = _add_json(capfd, str(path), "--name", "dup", "--family", "other", "--overwrite")
    assert row["extents_m"][2] == pytest.approx(0.08, abs=1e-4)


def _write(tmp_path, name: str, content: bytes) -> str:
    path = tmp_path / name
    path.write_bytes(content)
    return str(path)


@pytest.mark.parametrize(
    ("filename", "content", "extra", "match"),
    [
        ("empty.obj", b"", [], "empty"),
        ("notes.obj", b"just some words\nnothing here\n", [], ""),
        (
            "nan.obj",
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 2 3 4\n",
            [],
            "NaN",
        ),
        ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", [], "zero volume"),
    ],
)
def test_bad_files_are_refused(tmp_path, capfd, graspsim_home, filename, content, extra, match):
    path = _write(tmp_path, filename, content)
    argv = ["objects", "add", path, "--name", "refused", "--family", "other", *extra]
    _assert_refused(capfd, graspsim_home, argv, match)


def test_unrepairable_soup_is_refused(tmp_path, capfd, graspsim_home):
    rng = np.random.default_rng(0)
    soup = trimesh.Trimesh(
        rng.uniform(0, 0.1, (60, 3)), np.arange(60).reshape(20, 3), process=False
    )
    path = tmp_path / "soup.stl"
    soup.export(path)
    argv = ["objects", "add", str(path), "--name", "refused", "--family", "other"]
    _assert_refused(capfd, graspsim_home, argv, "watertight")


@pytest.mark.parametrize(
    ("size", "scale", "match"), [(3.0, "1", "larger than"), (0.05, "0.1", "smaller than")]
)
def test_size_limits_after_scaling(tmp_path, capfd, graspsim_home, size, scale, match):
    path = tmp_path / "box.stl"
    trimesh.creation.box([size] * 3).export(path)
    argv = ["objects", "add", str(path), "--name", "refused", "--family", "other", "--scale", scale]
    _assert_refused(capfd, graspsim_home, argv, match)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--family", "spaceship"], "unknown family"),
        (["--family", "cup", "--opening", "1,2,3"], "--opening"),
        (["--family", "cup", "--opening", "0.5,0.5,0.9,0.01"], "cannot be placed"),
        (["--family", "other", "--scale", "-1"], "--scale"),
        (["--family", "other", "--up", "w"], "--up"),
        (["--family", "other", "--bogus"], "unrecognized"),
    ],
)
def test_bad_arguments_are_refused(tmp_path, capfd, graspsim_home, extra, match):
    path = tmp_path / "box.stl"
    trimesh.creation.box([0.05, 0.05, 0.05]).export(path)
    argv = ["objects", "add", str(path), "--name", "refused", *extra]
    _assert_refused(capfd, graspsim_home, argv, match)


def test_missing_file_and_builtin_name_are_refused(tmp_path, capfd, graspsim_home):
    missing = ["objects", "add", str(tmp_path / "nope.obj"), "--name", "refused", "--family", "cup"]
    _assert_refused(capfd, graspsim_home, missing, "not found")
    path = tmp_path / "box.stl"
    trimesh.creation.box([0.05, 0.05, 0.05]).export(path)
    builtin = ["objects", "add", str(path), "--name", "coke_can", "--family", "can"]
    _assert_refused(capfd, graspsim_home, builtin, "built-in")
