"""Perturbed worlds (graspsim.sim.perturb): seeded draws, exact restore, robust rates."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, Config, PerturbationConfig
from graspsim.errors import InputError
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.label import label_in_world
from graspsim.sim.perturb import (
    Perturbation,
    RobustRate,
    draw,
    perturbed,
    perturbed_labels,
    robust_labels,
    wilson_interval,
)

# The can (66 x 122 mm) from the side, closing across its body at mid-height.
CENTRED = np.array([0.0, 0.0, 0.06, 0.5, 0.5, 0.5, 0.5])
# The same grasp raised until the 50 mm pads overlap the can's top by about 2 mm: the nominal
# lift holds (slip 0.1 mm), but a 2 mm miss upwards leaves too little to hold (measured: 5 of 8
# perturbed worlds lift; 6 of 8 at 0.145, 1 of 8 at 0.146 where the nominal lift drops it).
EDGE = np.array([0.0, 0.0, 0.1455, 0.5, 0.5, 0.5, 0.5])
IDENTITY = PerturbationConfig(
    trials=2, translation_sigma_m=0.0, rotation_sigma_deg=0.0, friction_scale=(1.0, 1.0),
    mass_scale=(1.0, 1.0), finger_force_scale=(1.0, 1.0), vary_contents=False,
)  # fmt: skip
MODEL_FIELDS = ("geom_friction", "body_mass", "body_inertia", "actuator_forcerange", "qpos0")


@pytest.fixture(scope="module")
def can_world() -> TrialWorld:
    return TrialWorld.build(get_object("coke_can"))


def _model_arrays(world: TrialWorld) -> list[dict[str, np.ndarray]]:
    return [{n: getattr(s.model, n).copy() for n in MODEL_FIELDS} for s in world.scenes()]


def test_world_k_is_drawn_from_the_seed_and_k_alone():
    config = PerturbationConfig(trials=8, seed=3)
    assert draw(config, 5) == draw(replace(config, trials=64), 5)  # K plays no part
    assert draw(config, 5) != draw(config, 6)
    assert draw(config, 5) != draw(replace(config, seed=4), 5)
    worlds = [draw(config, k) for k in range(64)]
    for p in worlds:
        assert 0.7 <= p.friction_scale <= 1.3 and 0.8 <= p.mass_scale <= 1.2
        assert 0.9 <= p.finger_force_scale <= 1.1 and p.contents_seed is not None
    # sigma 2 mm per axis: 192 draws have a standard deviation within 20 % of it.
    offsets = np.array([p.translation_grasp_m for p in worlds])
    assert 0.0016 < offsets.std() < 0.0024
    turns = np.degrees(np.array([p.rotation_grasp_rad for p in worlds]))
    assert 1.6 < turns.std() < 2.4
    # Scaling sigma rescales world k and changes nothing else.
    wider = draw(replace(config, translation_sigma_m=0.004), 5)
    assert np.allclose(wider.translation_grasp_m, 2 * np.array(draw(config, 5).translation_grasp_m))
    assert wider.friction_scale == draw(config, 5).friction_scale


def test_the_executed_pose_is_the_asked_one_offset_in_the_grasp_frame():
    p = Perturbation(0, translation_grasp_m=(0.0, 0.0, 0.002))  # 2 mm further along approach
    executed = p.executed_pose(CENTRED)
    # CENTRED's approach axis (grasp +z) is the object's +x.
    assert executed[:3] == pytest.approx([0.002, 0.0, 0.06], abs=1e-12)
    assert Perturbation(0).executed_pose(CENTRED) == pytest.approx(CENTRED)


def test_wilson_interval():
    lo, hi = wilson_interval(7, 8)
    assert (lo, hi) == pytest.approx((0.5291, 0.9776), abs=1e-4)
    assert wilson_interval(8, 8)[1] == 1.0 and wilson_interval(8, 8)[0] == pytest.approx(
        0.6756, 1e-3
    )
    assert wilson_interval(0, 8)[0] == 0.0
    rate = RobustRate(8, 7, 0.8)
    assert rate.valid and not RobustRate(8, 6, 0.8).valid
    assert rate.to_dict()["interval"] == [0.5291, 0.9776]


def test_bad_settings_are_refused_and_the_config_round_trips():
    for bad in (
        {"translation_sigma_m": -0.001},
        {"rotation_sigma_deg": math.nan},
        {"friction_scale": (1.3, 0.7)},
        {"mass_scale": (0.0, 1.0)},
        {"valid_threshold": 1.5},
        {"trials": -1},
    ):
        with pytest.raises(InputError, match="perturbation"):
            PerturbationConfig(**bad)
    config = replace(DEFAULT, perturbation=PerturbationConfig(trials=8, seed=2))
    assert Config.from_dict(config.to_dict()) == config
    with pytest.raises(InputError, match="translation_sigma_m"):
        Config.from_dict({"perturbation": {"translation_sigma_m": -1.0}})


def test_no_perturbation_reproduces_the_nominal_label_exactly(can_world):
    nominal = label_in_world(can_world, CENTRED, ["lift"]).to_dict()
    assert nominal["lift"]["reason"] == "ok"
    for _, labels in perturbed_labels(can_world, CENTRED, ["lift"], IDENTITY):
        assert labels.to_dict() == nominal  # metric for metric


def test_a_perturbed_world_is_restored_exactly(can_world):
    assert can_world.contents_separate  # fast: a rigid model and a contents model
    nominal = label_in_world(can_world, CENTRED, ["lift"]).to_dict()
    arrays, start, fill = _model_arrays(can_world), can_world.start(), can_world.fill
    p = draw(PerturbationConfig(trials=1, seed=1), 0)
    with perturbed(can_world, p):
        changed = _model_arrays(can_world)
        assert not np.array_equal(changed[0]["body_mass"], arrays[0]["body_mass"])
        assert not np.array_equal(changed[1]["geom_friction"], arrays[1]["geom_friction"])
        assert can_world.fill is not fill  # the particles are placed anew
        label_in_world(can_world, p.executed_pose(CENTRED), ["lift"])
    for restored, saved in zip(_model_arrays(can_world), arrays, strict=True):
        for name in MODEL_FIELDS:
            assert np.array_equal(restored[name], saved[name]), name
    assert can_world.fill is fill
    assert np.array_equal(can_world.start()[0], start[0])
    assert label_in_world(can_world, CENTRED, ["lift"]).to_dict() == nominal


def test_the_scales_reach_the_physics(can_world):
    """Friction, mass and finger force scale what MuJoCo simulates (both models alike)."""
    p = Perturbation(0, friction_scale=0.5, mass_scale=1.2, finger_force_scale=0.9)
    before, resting = _model_arrays(can_world), can_world.start_object_pose_world()
    body, pad = can_world.object_body, can_world.left_pad
    with perturbed(can_world, p):
        for scene, saved in zip(_model_arrays(can_world), before, strict=True):
            assert scene["body_mass"][body] == pytest.approx(1.2 * saved["body_mass"][body])
            assert scene["geom_friction"][pad] == pytest.approx(0.5 * saved["geom_friction"][pad])
            fingers = can_world.finger_actuators
            assert np.allclose(scene["actuator_forcerange"][fingers], [[-14.4, 14.4]] * 2)
        # Settled again, the can rests where it stood (its inertial frame did not move).
        moved = can_world.start_object_pose_world()[:3, 3] - resting[:3, 3]
        assert np.linalg.norm(moved) < 1e-4


def test_a_centred_side_grasp_of_the_can_survives_perturbation(can_world):
    rate = robust_labels(can_world, CENTRED, ["lift"], PerturbationConfig(trials=8)).rate("lift")
    assert rate.trials == 8 and rate.successes >= 7, rate  # measured 8 of 8
    assert rate.valid


def test_a_grasp_at_the_edge_of_holding_survives_less_often(can_world):
    nominal = label_in_world(can_world, EDGE, ["lift"])
    assert nominal.lift.verdict.valid  # the nominal label says valid...
    tally = robust_labels(can_world, EDGE, ["lift"], PerturbationConfig(trials=8))
    rate = tally.rate("lift")
    assert 1 <= rate.successes <= 6, rate  # ...but a 2 mm miss drops it (measured 5 of 8)
    assert not rate.valid and set(rate.reasons) <= {"ok", "dropped", "slipped", "missed"}


def test_an_action_of_a_world_whose_lift_failed_is_lift_failed(can_world):
    tally = robust_labels(can_world, EDGE, ["lift", "clean"], PerturbationConfig(trials=8))
    lift, clean = tally.rate("lift"), tally.rate("clean")
    assert clean.trials == 8 and clean.successes <= lift.successes
    # Every world that did not hold the can cannot clean it, and says why.
    not_held = sum(n for reason, n in lift.reasons.items() if reason in ("dropped", "missed"))
    assert not_held >= 2 and clean.reasons.get("lift_failed", 0) == not_held


def test_a_reference_world_refills_its_particles_and_restores_them():
    """At reference fidelity the particles live in the one model: a perturbed world moves
    where they start (qpos0) and settles them there; the nominal start comes back exactly."""
    config = replace(DEFAULT, fidelity="reference")
    world = TrialWorld.build(get_object("coke_can"), config)
    assert not world.contents_separate and world.n_particles
    arrays, start = _model_arrays(world), world.start()
    p = Perturbation(0, contents_seed=7)
    with perturbed(world, p):
        assert not np.array_equal(world.model.qpos0, arrays[0]["qpos0"])
        assert not np.array_equal(world.start()[0], start[0])
    assert np.array_equal(world.model.qpos0, arrays[0]["qpos0"])
    assert np.array_equal(world.start()[0], start[0])
