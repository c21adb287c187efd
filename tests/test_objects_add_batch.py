"""``graspsim objects add DIR|GLOB... [--manifest FILE.csv] [--workers N] [--json]``: a folder of
meshes in one call; a refused file does not stop the batch, a second call skips what the first
imported, and a doubtful import says which option fixes it."""

from __future__ import annotations

import json

import pytest
import trimesh

from graspsim.cli import main

BOX = (0.06, 0.04, 0.1)


@pytest.fixture
def scans(tmp_path):
    folder = tmp_path / "scans"
    (folder / "sub").mkdir(parents=True)
    trimesh.creation.box(BOX).export(folder / "Box A.stl")
    trimesh.creation.box(BOX).export(folder / "sub" / "carton.obj")
    trimesh.creation.box((0.1, 0.1, 0.2)).export(folder / "heavy.stl")
    (folder / "broken.stl").write_text("solid x\nendsolid x\n")
    (folder / "notes.txt").write_text("not a mesh")
    manifest = tmp_path / "scans.csv"
    manifest.write_text(
        "file,name,family,scale,up,opening,wall,density\n"
        "scans/sub/carton.obj,milk_carton,other,,,,,\n"
        "scans/heavy.stl,,can,,,none,,\n"
    )
    return folder, manifest


def run_json(capsys, *argv) -> tuple[int, list[dict], str]:
    capsys.readouterr()
    code = main(["objects", "add", *argv, "--json"])
    captured = capsys.readouterr()
    return code, json.loads(captured.out), captured.err


def test_a_folder_imports_in_one_call_and_a_second_call_skips_it(scans, capsys):
    folder, manifest = scans
    code, entries, err = run_json(
        capsys, str(folder), "--manifest", str(manifest), "--workers", "2"
    )
    assert code == 2  # broken.stl was refused; every good file is imported all the same
    by_name = {e["name"]: e for e in entries}
    assert {e["status"] for e in entries} == {"imported", "refused"}
    assert set(by_name) == {"box_a", "milk_carton", "heavy", "broken"}
    assert all(by_name[n]["status"] == "imported" for n in ("box_a", "milk_carton", "heavy"))
    assert by_name["milk_carton"]["family"] == "other" and by_name["box_a"]["family"] == "other"
    (refused,) = [e for e in entries if e["status"] == "refused"]
    assert refused["file"].endswith("broken.stl") and refused["error"]
    assert all(e["seconds"] >= 0 for e in entries)
    assert [line for line in err.splitlines() if line.startswith("error: ")] == [
        f"error: {refused['file']}: {refused['error']}"
    ]
    capsys.readouterr()
    assert main(["objects", "list", "--json"]) == 0
    listed = {row["name"] for row in json.loads(capsys.readouterr().out)}
    assert {"box_a", "milk_carton", "heavy"} <= listed

    code, again, _ = run_json(capsys, str(folder), "--manifest", str(manifest))
    assert code == 2
    assert sorted(e["status"] for e in again) == ["refused", "skipped", "skipped", "skipped"]


def test_a_doubtful_import_warns_naming_the_fix(scans, capsys):
    folder, manifest = scans
    code, entries, _ = run_json(capsys, str(folder / "heavy.stl"), "--manifest", str(manifest))
    assert code == 0
    (entry,) = entries
    warnings = " ".join(entry["warnings"])
    # A solid 10 x 10 x 20 cm "can" of 1.4 kg, and no mouth: both are named with their fix.
    assert "--wall" in warnings and "--density" in warnings and "--opening" in warnings


def test_a_glob_of_good_files_exits_0(scans, capsys):
    folder, _ = scans
    code, entries, _ = run_json(capsys, str(folder / "sub" / "*.obj"), "--family", "other")
    assert code == 0 and [e["status"] for e in entries] == ["imported"]
    assert entries[0]["name"] == "carton"


@pytest.mark.parametrize(
    ("manifest_text", "message"),
    [
        ("file,name,colour\nx.stl,a,red\n", "unknown manifest column(s) colour"),
        ("name,family\na,cup\n", "no 'file' column"),
    ],
)
def test_a_bad_manifest_is_refused_before_any_import(
    scans, tmp_path, capsys, manifest_text, message
):
    folder, _ = scans
    bad = tmp_path / "bad.csv"
    bad.write_text(manifest_text)
    capsys.readouterr()
    assert main(["objects", "add", str(folder), "--manifest", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0]


def test_a_source_matching_nothing_is_refused(tmp_path, capsys):
    capsys.readouterr()
    assert main(["objects", "add", str(tmp_path / "*.stl")]) == 2
    assert "matches no file" in capsys.readouterr().err
    assert main(["objects", "add", str(tmp_path / "missing_dir")]) == 2
    assert "no such file" in capsys.readouterr().err
