"""`graspsim objects generate`: jittered instances of a family, deterministic per seed."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from graspsim.assets import families
from graspsim.assets.generated import GenerateRequest, generate_user_objects, generated_specs
from graspsim.assets.objects import get_object, list_objects
from graspsim.cli import main
from graspsim.config import DEFAULT
from graspsim.errors import InputError

# CoACD with fewer MCTS iterations: the default takes 10-30 s a generated object.
FAST = replace(
    DEFAULT,
    decomposition=replace(
        DEFAULT.decomposition, threshold=0.08, max_convex_hull=24, resolution=500,
        mcts_nodes=10, mcts_iterations=40, mcts_max_depth=2,
    ),
)  # fmt: skip


def _points(vertices: np.ndarray) -> set[tuple[float, ...]]:
    return {tuple(row) for row in np.round(np.asarray(vertices, dtype=float), 6)}


def _exit_code(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exit_:  # argparse refuses a malformed flag by exiting
        return int(exit_.code)


def _meshes(request: GenerateRequest) -> list[np.ndarray]:
    return [np.asarray(families.generate(s).mesh.vertices) for s in generated_specs(request)]


def test_instances_are_deterministic_per_seed():
    request = GenerateRequest("glass", count=3, jitter=0.15, seed=7)
    first, again = _meshes(request), _meshes(request)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    # Instance i has its own seed: the first two are the same whatever the count.
    longer = _meshes(replace(request, count=5))
    assert all(np.array_equal(a, b) for a, b in zip(first, longer[:3], strict=True))
    other = _meshes(replace(request, seed=8))
    assert not any(np.array_equal(a, b) for a, b in zip(first, other, strict=False))
    assert [s.name for s in generated_specs(request)] == [
        "gen_glass_000",
        "gen_glass_001",
        "gen_glass_002",
    ]


def test_jitter_changes_the_shape():
    default = families.generate(families.ObjectSpec("glass", "glass", {})).mesh.extents
    still = [
        families.generate(s).mesh.extents for s in generated_specs(GenerateRequest("glass", 3, 0.0))
    ]
    assert all(np.allclose(e, default) for e in still)
    varied = [
        families.generate(s).mesh.extents
        for s in generated_specs(GenerateRequest("glass", 3, families.MAX_JITTER, seed=1))
    ]
    assert not any(np.allclose(e, default, atol=1e-4) for e in varied)
    assert not np.allclose(varied[0], varied[1], atol=1e-4)
    # Within the jitter: each size at most 20 % from the default (the wall is never jittered).
    assert all(np.all(np.abs(e / default - 1) <= families.MAX_JITTER + 1e-9) for e in varied)


def test_generated_objects_are_decomposed_and_listed():
    seen = []
    request = GenerateRequest("glass", count=2, jitter=0.1, seed=3, name_prefix="test_")
    records = generate_user_objects(request, FAST, on_progress=lambda *step: seen.append(step))
    assert seen == [
        ("generated", "test_glass_000"), ("generated", "test_glass_001"),
        ("added", "test_glass_000"), ("added", "test_glass_001"),
    ]  # fmt: skip
    names = {r.name for r in list_objects() if r.source == "user"}
    assert {"test_glass_000", "test_glass_001"} <= names
    for record in records:
        assert record.family == "glass" and record.watertight and record.opening is not None
        assert record.n_hulls == len(record.hulls) >= 1
        assert record.mass_kg == pytest.approx(record.density_kg_m3 * record.mesh.volume, rel=1e-4)
        provenance = record.provenance
        assert provenance["jitter"] == 0.1 and provenance["batch"]["seed"] == 3
        spec = families.ObjectSpec(record.name, "glass", {"jitter": 0.1}, provenance["seed"])
        made = families.generate(spec).mesh
        assert _points(record.mesh.vertices) == _points(made.vertices)  # STL keeps float32
    assert records[0].extents_m != records[1].extents_m


def test_the_cli_generates_with_progress_and_json(capfd):
    # Jitter 0: each instance is the family default, glass_tumbler, whose shipped hulls are used.
    argv = ["objects", "generate", "glass", "--count", "2", "--jitter", "0", "--json"]
    assert main(argv) == 0
    out, err = capfd.readouterr()
    rows = json.loads(out)
    assert [row["name"] for row in rows] == ["gen_glass_000", "gen_glass_001"]
    assert rows[0]["n_hulls"] == get_object("glass_tumbler").n_hulls
    assert "100%" in err  # the progress bar, on stderr
    assert main(["objects", "generate", "glass", "--count", "1", "--jitter", "0"]) == 2
    _, err = capfd.readouterr()
    assert err.strip() == (
        "error: object 'gen_glass_000' exists (use --overwrite to replace, or another "
        "--name-prefix)"
    )
    assert main([*argv, "--overwrite"]) == 0


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["spaceship", "--count", "2"], "unknown family 'spaceship'"),
        (["other", "--count", "2"], "unknown family 'other'"),
        (["mug", "--count", "2", "--jitter", "0.5"], "--jitter must be in [0, 0.2]"),
        (["mug", "--count", "2", "--jitter", "-0.1"], "--jitter must be in [0, 0.2]"),
        (["mug", "--count", "2", "--jitter", "nan"], "--jitter"),
        (["mug", "--count", "0"], "--count"),
        (["mug", "--count", "2000"], "--count must be 1 to 1000"),
        (["mug", "--count", "2", "--seed", "-1"], "--seed"),
        (["mug", "--count", "2", "--name-prefix", "My Mugs "], "invalid --name-prefix"),
    ],
)
def test_bad_requests_are_refused_and_nothing_is_written(capfd, graspsim_home, extra, match):
    assert _exit_code(["objects", "generate", *extra]) == 2
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and match in lines[0], err
    objects = graspsim_home / "objects"
    assert not objects.is_dir() or not list(objects.iterdir())


def test_an_existing_batch_is_kept_unless_overwritten(graspsim_home):
    request = GenerateRequest("glass", count=2, jitter=0.0)
    generate_user_objects(request)
    before = (graspsim_home / "objects" / "gen_glass_001" / "object.json").read_text()
    with pytest.raises(InputError, match="objects 'gen_glass_000' and 1 more exist"):
        generate_user_objects(replace(request, count=3))
    assert not (graspsim_home / "objects" / "gen_glass_002").exists()
    assert (graspsim_home / "objects" / "gen_glass_001" / "object.json").read_text() == before
