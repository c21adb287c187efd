"""Grasp samplers: seeded, collision-free (never through the table), antipodal beats uniform."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.cli import main
from graspsim.frames import pose7_to_matrix
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.trial import run_lift


@pytest.fixture(scope="module")
def can():
    record = get_object("coke_can")
    return record, TrialWorld.build(record)


def test_same_seed_same_grasps(can):
    record, world = can
    first = sample_grasps(record, 12, seed=7, world=world)
    again = sample_grasps(record, 12, seed=7, world=world)
    other = sample_grasps(record, 12, seed=8, world=world)
    assert np.array_equal(first.poses, again.poses)
    assert not np.array_equal(first.poses, other.poses)


@pytest.mark.parametrize("sampler", ["antipodal", "uniform"])
def test_grasps_are_unit_quaternions_and_transforms_agree(can, sampler):
    record, world = can
    grasps = sample_grasps(record, 10, sampler=sampler, world=world)
    assert grasps.poses.shape == (10, 7)
    assert np.linalg.norm(grasps.poses[:, 3:], axis=1) == pytest.approx(np.ones(10))
    transforms = grasps.transforms()
    assert np.allclose(transforms[:, :3, 3], grasps.poses[:, :3])
    assert np.allclose(transforms[3], pose7_to_matrix(grasps.poses[3]))


@pytest.mark.parametrize("name", ["coke_can", "bowl_cereal", "mug_classic"])
def test_no_grasp_reaches_through_the_table(name):
    """The open gripper never overlaps the table: no pad or palm point below the table top."""
    record = get_object(name)
    world = TrialWorld.build(record)
    grasps = sample_grasps(record, 30, seed=1, world=world)
    assert len(grasps) == 30
    # Pad boxes reach 55 mm along the approach axis either side of the grasp centre, 25 mm
    # across; the lowest point of a pad must stay above the table top (object frame z = 0).
    for transform in grasps.transforms():
        corners = np.array([[sx * 0.05, sy * 0.025, sz * 0.055] for sx in (-1, 1)
                            for sy in (-1, 1) for sz in (-1, 1)])  # fmt: skip
        world_corners = corners @ transform[:3, :3].T + transform[:3, 3]
        assert world_corners[:, 2].min() > -0.001


def test_antipodal_grasps_hold_far_more_often_than_uniform_ones(can):
    record, world = can
    antipodal = sample_grasps(record, 24, seed=0, world=world)
    uniform = sample_grasps(record, 24, seed=0, sampler="uniform", world=world)
    held = {
        name: sum(run_lift(world, pose).verdict.valid for pose in grasps.poses)
        for name, grasps in [("antipodal", antipodal), ("uniform", uniform)]
    }
    assert held["antipodal"] >= 0.8 * 24
    assert held["antipodal"] >= 2 * held["uniform"]


def test_a_lift_does_not_depend_on_the_lifts_before_it(can):
    """One world serves every grasp (datasets rely on it; ``generate`` with 1 and 2 workers is
    compared in tests/test_generate.py)."""
    record, world = can
    poses = sample_grasps(record, 6, seed=11, sampler="uniform", world=world).poses
    serial = [run_lift(world, pose).to_dict() for pose in poses]
    alone = run_lift(TrialWorld.build(record), poses[-1]).to_dict()
    assert json.dumps(serial[-1], sort_keys=True) == json.dumps(alone, sort_keys=True)


def test_sample_cli_json(capsys, tmp_path):
    assert main(["grasps", "sample", "coke_can", "-n", "5", "--seed", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["object"] == "coke_can" and data["sampler"] == "antipodal"
    assert len(data["grasps"]) == 5 and all(len(g) == 7 for g in data["grasps"])
    assert len(data["width_m"]) == 5 and all(0 < w < 0.09 for w in data["width_m"])
    out = tmp_path / "grasps.npz"
    assert main(["grasps", "sample", "coke_can", "-n", "5", "--seed", "3", "-o", str(out)]) == 0
    with np.load(out) as saved:
        assert np.allclose(saved["grasps"], data["grasps"], atol=1e-6)
