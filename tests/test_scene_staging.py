"""``graspsim.scene.staging``: an object stood at the table's edge overhangs it by what was asked,
still stands, and a staging that cannot stand or was never resolved is refused."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, StagingConfig
from graspsim.errors import InputError, ModelError
from graspsim.scene import TABLE_TOP_Z
from graspsim.scene.hand_world import TrialWorld
from graspsim.scene.staging import (
    NEAR_EDGE_X,
    spawn_position_world,
    staged_config,
    staging_record,
)


def edge(overhang_m: float) -> StagingConfig:
    return StagingConfig(spot="edge", overhang_m=overhang_m)


@pytest.mark.parametrize("name", ["plate_side", "plate_dinner"])
def test_a_plate_at_the_edge_overhangs_by_what_was_asked_and_lies_flat(name):
    record = get_object(name)
    world = TrialWorld.build(record, replace(DEFAULT, staging=edge(0.05)), contents=False)
    pose = world.start_object_pose_world()  # settled
    hull = record.outline_vertices @ pose[:3, :3].T + pose[:3, 3]
    assert hull[:, 0].min() == pytest.approx(NEAR_EDGE_X - 0.05, abs=1e-3)
    assert hull[:, 2].min() == pytest.approx(TABLE_TOP_Z, abs=1e-3)
    assert pose[2, 2] > math.cos(math.radians(1))  # upright: it did not tip off the edge
    assert abs(pose[1, 3]) < 1e-3


def test_the_centre_is_where_it_always_was():
    record = get_object("coke_can")
    assert np.allclose(spawn_position_world(record, StagingConfig()), [0, 0, TABLE_TOP_Z])
    assert staging_record(record, StagingConfig()) == {
        "spot": "centre",
        "overhang_m": None,
        "position_m": [0.0, 0.0, TABLE_TOP_Z],
    }


def test_an_overhang_that_would_tip_it_off_is_refused_naming_the_flag():
    with pytest.raises(InputError, match=r"off the table's edge: use --overhang below 0\.09"):
        spawn_position_world(get_object("plate_side"), edge(0.095))


def test_auto_must_be_resolved_before_a_world_is_built():
    config = replace(DEFAULT, staging=StagingConfig(spot="auto"))
    with pytest.raises(ModelError, match="resolve_staging"):
        TrialWorld.build(get_object("plate_side"), config)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"spot": "shelf"}, "unknown staging 'shelf'"),
        ({"overhang_m": 0.0}, "overhang"),
        ({"overhang_m": math.nan}, "overhang"),
        ({"overhang_m": 1.5}, "overhang"),
        ({"probe_candidates": 0}, "probe_candidates"),
    ],
)
def test_bad_staging_settings_are_refused(changes, message):
    with pytest.raises(InputError, match=message):
        StagingConfig(**changes)


def test_a_recorded_staging_rebuilds_the_same_config():
    record = get_object("plate_side")
    stored = staging_record(record, edge(0.07))
    assert stored["spot"] == "edge" and stored["overhang_m"] == 0.07
    config = staged_config(DEFAULT, stored)
    assert config.staging == edge(0.07)
    assert staged_config(config, None).staging.spot == "centre"  # a file made before staging
