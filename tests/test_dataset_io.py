"""graspsim.dataset without physics: the schema, unit files, the merge, the reader, refusals."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest

import graspsim.dataset as gd
from graspsim.assets.objects import get_object
from graspsim.dataset import schema
from graspsim.dataset.objects import StoredObject, mesh_sha256
from graspsim.dataset.shards import ShardStore, UnitResult
from graspsim.dataset.writer import write_dataset
from graspsim.errors import InputError
from graspsim.sim.judge import LIFT_REASONS

ACTIONS_HERE = ("lift", "pour")


def _outcome(valid: bool, reason: str, metrics: dict, pour: tuple[bool, str, dict]):
    return {
        "lift": {"valid": valid, "reason": reason, "metrics": metrics},
        "pour": {"valid": pour[0], "reason": pour[1], "metrics": pour[2]},
    }


def _units(store: ShardStore) -> list[tuple[int, Path]]:
    """Two hand-made units of two objects, with metric sets that differ between grasps."""
    first = UnitResult.from_outcomes(
        "coke_can-000000", "coke_can",
        poses=[[0, 0, 0.06, 0.5, 0.5, 0.5, 0.5], [0.01, 0, 0.05, 0, 0, 0, 1]],
        width_m=[0.066, np.nan], sampler=["antipodal", "uniform"], actions=ACTIONS_HERE,
        outcomes=[
            _outcome(True, "ok", {"slip_m": 0.001, "collision": False},
                     (True, "ok", {"direction": [1.0, 0.0, 0.0], "tilt_deg": 170.0})),
            _outcome(False, "missed", {"collision": False},
                     (False, "lift_failed", {})),
        ],
    )  # fmt: skip
    second = UnitResult.from_outcomes(
        "plate_side-000000", "plate_side",
        poses=[[0, 0, 0.01, 0, 0, 0, 1]], width_m=[0.01], sampler=["antipodal"],
        actions=ACTIONS_HERE,
        outcomes=[_outcome(False, "a_new_reason", {"slip_m": None}, (False, "no_opening", {}))],
    )  # fmt: skip
    empty = UnitResult.from_outcomes(
        "plate_side-000001", "plate_side", np.zeros((0, 7)), [], [], ACTIONS_HERE, []
    )
    return [(0, store.commit(first)), (1, store.commit(second)), (1, store.commit(empty))]


def _write(out: Path) -> Path:
    """The dataset of :func:`_units`, written to ``out`` from unit files of its own."""
    store = ShardStore(out)
    store.create({"config": {}})
    objects = [StoredObject.from_record(get_object(n)) for n in ("coke_can", "plate_side")]
    attrs = {"format_version": schema.FORMAT_VERSION, "graspsim_version": "test",
             "created_utc": "2000-01-01T00:00:00+00:00", "seed": 7,
             "config": json.dumps({"job": {"seed": 7}, "sim": {"fidelity": "fast"}})}  # fmt: skip
    n = write_dataset(out, attrs=attrs, actions=ACTIONS_HERE, objects=objects,
                      units=_units(store))  # fmt: skip
    assert n == 3
    store.remove()
    return out


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    return _write(tmp_path_factory.mktemp("io") / "data.h5")


def test_reason_table_covers_every_reason_the_code_names():
    import graspsim.sim.actions as actions_module

    documented = re.findall(r"``([a-z_]+)``", actions_module.__doc__.split("give:", 1)[1])
    assert set(LIFT_REASONS) <= set(schema.REASONS)
    assert set(documented) <= set(schema.REASONS), set(documented) - set(schema.REASONS)
    assert len(set(schema.REASONS)) == len(schema.REASONS) < 128  # codes fit int8
    assert schema.reason_table(["ok", "zz_new", "aa_new"])[-2:] == ("aa_new", "zz_new")


def test_flatten_metrics_spreads_lists_and_keeps_numbers():
    flat = schema.flatten_metrics({"a": 1, "b": True, "c": [0.5, 2], "d": None, "e": "text"})
    assert flat["a"] == 1.0 and flat["b"] == 1.0 and flat["c_0"] == 0.5 and flat["c_1"] == 2.0
    assert np.isnan(flat["d"]) and "e" not in flat


def test_reader_api(written):
    ds = gd.open(written)
    assert len(ds) == 3 and ds.actions == list(ACTIONS_HERE) and ds.seed == 7
    assert ds.poses.shape == (3, 7) and ds.poses.dtype == np.float64
    assert ds.object_index.tolist() == [0, 0, 1]
    assert ds.sampler.tolist() == ["antipodal", "uniform", "antipodal"]
    assert np.isnan(ds.width_m[1]) and ds.width_m[2] == pytest.approx(0.01)
    assert ds.labels["lift"].tolist() == [True, False, False]
    assert ds.reasons["lift"].tolist() == ["ok", "missed", "a_new_reason"]
    assert ds.reasons["pour"].tolist() == ["ok", "lift_failed", "no_opening"]
    # The union of metric names over units, NaN where a grasp had none; lists spread out.
    pour = ds.metrics["pour"]
    assert sorted(pour) == ["direction_0", "direction_1", "direction_2", "tilt_deg"]
    assert pour["tilt_deg"][0] == pytest.approx(170.0) and np.isnan(pour["tilt_deg"][1:]).all()
    assert pour["tilt_deg"].dtype == np.float32
    assert ds.metrics["lift"]["slip_m"][0] == pytest.approx(0.001)
    assert np.isnan(ds.metrics["lift"]["slip_m"][1:]).all()
    assert [o.name for o in ds.objects] == ["coke_can", "plate_side"]
    can = ds.objects[0]
    assert can.family == "can" and can.source == "builtin" and can.extents_m.shape == (3,)
    assert can.opening is not None and ds.objects[1].opening is None
    assert can.mesh_sha256 == mesh_sha256(get_object("coke_can").mesh.vertices,
                                          get_object("coke_can").mesh.faces)  # fmt: skip
    assert len(can.hulls) == get_object("coke_can").n_hulls
    assert ds.sha256 == hashlib.sha256(written.read_bytes()).hexdigest()


def test_sha256_names_the_content_whoever_wrote_it(written, tmp_path):
    """A model card records the sha256 of its training data, and ``evaluate`` compares it: the
    same units written again, independently, give the same sha256; one attribute changed in a
    copy gives another."""
    again = _write(tmp_path / "again.h5")
    assert gd.open(again).sha256 == gd.open(written).sha256
    changed = tmp_path / "changed.h5"
    changed.write_bytes(written.read_bytes())
    with h5py.File(changed, "a") as f:
        f.attrs["seed"] = 8
    assert gd.open(changed).sha256 != gd.open(written).sha256


def test_to_frame_has_one_row_per_grasp_and_action(written):
    frame = gd.open(written).to_frame()
    assert list(frame.columns) == list(gd.FRAME_COLUMNS)
    assert len(frame) == 3 * len(ACTIONS_HERE)
    row = frame[(frame.grasp_index == 2) & (frame.action == "pour")].iloc[0]
    assert (row.object, row.family, bool(row.label), row.reason) == (
        "plate_side", "plate", False, "no_opening",
    )  # fmt: skip
    assert frame.qw.iloc[0] == pytest.approx(0.5)


def test_plain_h5py_reads_it_as_docs_dataset_md_shows(written):
    with h5py.File(written, "r") as f:
        poses = f["grasps/pose"][:]
        objects = f["objects/name"].asstr()[:][f["grasps/object_index"][:]]
        valid = f["labels/pour"][:]
        why = f["reasons/pour"].attrs["codes"][f["reasons/pour"][:]]
        assert f.attrs["format_version"] == schema.FORMAT_VERSION
        assert list(f.attrs["actions"]) == list(ACTIONS_HERE)
        assert json.loads(f.attrs["config"])["job"]["seed"] == 7
        assert f["grasps/pose"].compression == "gzip" and f["grasps/pose"].chunks is not None
    assert poses.shape == (3, 7) and objects.tolist() == ["coke_can", "coke_can", "plate_side"]
    assert valid.dtype == bool and why.tolist() == ["ok", "lift_failed", "no_opening"]


def test_record_rebuilds_the_object_from_the_file_alone(written, tmp_path):
    ds = gd.open(written)
    record = ds.object_of("coke_can").materialize(tmp_path)
    library = get_object("coke_can")
    assert record.folder.parent == tmp_path
    for field in ("mass_kg", "com_m", "inertia_kg_m2", "extents_m", "n_hulls", "opening"):
        assert getattr(record, field) == getattr(library, field), field
    assert np.array_equal(record.mesh.vertices, library.mesh.vertices)
    assert all(np.array_equal(a, b) for a, b in zip(record.hulls, library.hulls, strict=True))
    assert ds.record(0).name == "coke_can"  # into the graspsim cache
    with pytest.raises(InputError, match="not in"):
        ds.record("mug_classic")


def test_materialized_world_equals_the_library_world(written, tmp_path):
    from graspsim.scene.hand_world import TrialWorld

    rebuilt = TrialWorld.build(gd.open(written).record("coke_can")).model
    library = TrialWorld.build(get_object("coke_can")).model
    for name in ("mesh_vert", "body_mass", "body_inertia", "body_ipos", "geom_size"):
        assert np.array_equal(getattr(rebuilt, name), getattr(library, name)), name


def test_truncated_foreign_and_newer_files_are_refused(written, tmp_path):
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(written.read_bytes()[: written.stat().st_size // 2])
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["grasps/pose"] = np.zeros((1, 7))
    newer = tmp_path / "newer.h5"
    newer.write_bytes(written.read_bytes())
    with h5py.File(newer, "a") as f:
        f.attrs["format_version"] = schema.FORMAT_VERSION + 1
    text = tmp_path / "text.h5"
    text.write_text("not hdf5")
    cases = [
        (truncated, "truncated"),
        (foreign, "not a graspsim dataset"),
        (newer, "newer"),
        (text, "not an HDF5 file"),
        (tmp_path / "none.h5", "no such"),
    ]
    for path, match in cases:  # fmt: skip
        with pytest.raises(InputError, match=match):
            gd.open(path)


def test_unit_files_are_committed_atomically(tmp_path):
    store = ShardStore(tmp_path / "x.h5")
    store.create({"config": {"job": {}}})
    assert store.manifest() == {"config": {"job": {}}}
    (store.dir / ".tmp-left-over-1.npz").write_bytes(b"half")
    result = UnitResult.from_outcomes(
        "coke_can-000003", "coke_can", np.zeros((0, 7)), [], [], ACTIONS_HERE, []
    )
    store.commit(result)
    assert store.done() == {"coke_can-000003"}
    store.clean_temporaries()
    assert sorted(p.name for p in store.dir.iterdir()) == [".lock", "coke_can-000003.npz",
                                                           "job.json"]  # fmt: skip
    second = ShardStore(tmp_path / "x.h5")
    with store.locked(), pytest.raises(InputError, match="another graspsim"), second.locked():
        pass
    assert len(UnitResult.load(store.path("coke_can-000003"))) == 0
