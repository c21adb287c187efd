"""The lift trial: the paper's coke can, held and missed, judged by physics."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.config import LiftCriteria
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.judge import judge_lift
from graspsim.sim.results import LiftMetrics
from graspsim.sim.trial import run_lift

# Side grasp on the can's axis, 6 cm up: approach +x, closing +y (the pads on the can's sides).
SIDE_GRASP = np.array([0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5])


@pytest.fixture(scope="module")
def can_world():
    return TrialWorld.build(get_object("coke_can"))


def test_centred_side_grasp_holds(can_world):
    result = run_lift(can_world, SIDE_GRASP)
    metrics = result.metrics
    assert result.verdict.valid, result.to_dict()
    assert metrics.object_in_gripper
    assert metrics.slip_m < 0.002
    assert metrics.rotation_deg < 2.0
    assert metrics.final_width_m == pytest.approx(0.066, abs=0.003)
    assert metrics.left_pad_contacts > 0 and metrics.right_pad_contacts > 0
    assert result.lifted_state is not None  # the snapshot actions branch from


def test_same_grasp_8cm_off_the_object_fails(can_world):
    along_closing = SIDE_GRASP + [0.0, 0.08, 0.0, 0, 0, 0, 0]
    result = run_lift(can_world, along_closing)
    assert not result.verdict.valid
    assert result.verdict.reason == "collision"  # the open pad stands inside the can
    beside = SIDE_GRASP + [0.0, 0.10, 0.0, 0, 0, 0, 0]
    result = run_lift(can_world, beside)
    assert not result.verdict.valid and result.verdict.reason == "missed"
    assert result.metrics.stopped_early


def test_grasp_through_the_table_is_a_collision(can_world):
    below = SIDE_GRASP.copy()
    below[2] = -0.02
    result = run_lift(can_world, below)
    assert result.verdict.reason == "collision"
    assert result.metrics.simulated_steps == 0


def test_mug_grasp_whose_palm_meets_the_handle_is_not_held():
    """Too deep across the body: the palm reaches the handle (on +x) before the pads close."""
    world = TrialWorld.build(get_object("mug_classic"))
    rotation = frame_from_axes(closing=np.array([0.0, 1.0, 0.0]), approach=np.array([-1.0, 0, 0]))
    quat = Rotation.from_matrix(rotation).as_quat()
    pose = np.concatenate([[-0.03, 0.0, world.record.extents_m[2] / 2], quat])
    result = run_lift(world, pose)
    assert not result.verdict.valid
    assert result.verdict.reason in ("approach_collision", "collision")


def test_judge_refuses_a_grasp_that_shoved_the_object_first():
    metrics = LiftMetrics(
        approach_shift_m=0.06, approach_rotation_deg=2.0, closed_width_m=0.05,
        object_in_gripper=True, slip_m=0.0, rotation_deg=0.0,
    )  # fmt: skip
    assert judge_lift(metrics, LiftCriteria()).reason == "approach_collision"
    metrics.approach_shift_m = 0.001
    assert judge_lift(metrics, LiftCriteria()).valid
    metrics.slip_m = 0.02
    assert judge_lift(metrics, LiftCriteria()).reason == "slipped"
    metrics.object_in_gripper = False
    assert judge_lift(metrics, LiftCriteria()).reason == "dropped"


def test_result_does_not_depend_on_what_ran_before(can_world):
    rng = np.random.default_rng(3)
    others = [SIDE_GRASP + np.r_[rng.normal(0, 0.01, 3), 0, 0, 0, 0] for _ in range(3)]
    fresh = run_lift(TrialWorld.build(get_object("coke_can")), others[-1]).to_dict()
    for pose in others[:-1]:
        run_lift(can_world, pose)
    after_batch = run_lift(can_world, others[-1]).to_dict()
    assert json.dumps(after_batch) == json.dumps(fresh)  # NaN-safe, bit for bit
