"""The fast fidelity: the same physics, simulated less, and labels that agree with the reference.

The full agreement study (504 labels) is ``experiments/fidelity_agreement.py``; here: its
fixture, the mechanisms of the fast mode, and agreement on a slice of the fixture and on the
whole sanity suite.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT
from graspsim.errors import InputError
from graspsim.sampling import sample_grasps
from graspsim.sampling.antipodal import frame_from_axes
from graspsim.scene.contents import place_contents, rigid_load
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions import ACTIONS as ROLLOUTS
from graspsim.sim.actions import LABELS
from graspsim.sim.actions.base import restore_lifted, roll_out
from graspsim.sim.label import label_in_world
from graspsim.sim.trial import run_lift

FIXTURE = Path(__file__).parent / "data" / "fidelity_grasps.json"
REFERENCE = dataclasses.replace(DEFAULT, fidelity="reference")
SIDE_GRASP = np.array([0, 0, 0.06, 0.5, 0.5, 0.5, 0.5])  # the can around its body from the side


@pytest.fixture(scope="module")
def can_worlds():
    record = get_object("coke_can")
    return TrialWorld.build(record, DEFAULT), TrialWorld.build(record, REFERENCE)


def test_the_fixture_covers_six_families_both_samplers_and_500_labels():
    grasps = json.loads(FIXTURE.read_text())["grasps"]
    families = {get_object(name).family for name in grasps}
    assert {"can", "mug", "glass", "bowl", "pan", "jug"} <= families
    n_grasps = sum(len(poses) for by in grasps.values() for poses in by.values())
    assert n_grasps * len(LABELS) >= 500
    assert all(set(by) == {"antipodal", "uniform"} for by in grasps.values())


def test_an_unknown_fidelity_is_refused():
    with pytest.raises(InputError, match="fidelity"):
        dataclasses.replace(DEFAULT, fidelity="quick")


def test_the_rigid_load_is_the_object_with_its_contents_frozen_in_place():
    record = get_object("mug_classic")
    contents = place_contents(record, DEFAULT.contents, DEFAULT.contents.count)
    mass, com, inertia = rigid_load(record, contents)
    added = contents.mass_kg * len(contents)
    assert mass == pytest.approx(record.mass_kg + added)
    expected_com = (record.mass_kg * np.asarray(record.com_m) + contents.mass_kg *
                    contents.positions.sum(axis=0)) / mass  # fmt: skip
    np.testing.assert_allclose(com, expected_com)
    assert np.allclose(inertia, inertia.T) and np.all(np.linalg.eigvalsh(inertia) > 0)
    # Adding mass anywhere can only raise the inertia about the new centre.
    assert np.all(np.linalg.eigvalsh(inertia - np.asarray(record.inertia_kg_m2)) > -1e-12)


def test_fast_lifts_without_particles_and_inserts_them_at_rest_inside(can_worlds):
    fast, _ = can_worlds
    assert fast.contents_separate and fast.n_particles == 0
    lift = run_lift(fast, SIDE_GRASP)
    assert lift.verdict.valid
    restore_lifted(fast, lift)
    before = fast.object_pose_world()
    fast.insert_contents()
    assert fast.n_particles == len(fast.fill) > 0
    np.testing.assert_allclose(fast.object_pose_world(), before)  # the state carried over
    assert fast.particles_in_object().all()
    start = fast.particle_positions().copy()
    mujoco.mj_step(fast.model, fast.data, nstep=25)  # 50 ms held still: they settle, no more
    assert np.linalg.norm(fast.particle_positions() - start, axis=1).max() < 0.01
    assert fast.particles_in_object().all()
    fast.remove_contents()
    assert fast.n_particles == 0


def test_both_fidelities_sample_the_same_grasps(can_worlds):
    fast, reference = can_worlds
    a = sample_grasps(fast.record, 6, seed=3, world=fast)
    b = sample_grasps(reference.record, 6, seed=3, world=reference)
    np.testing.assert_array_equal(a.poses, b.poses)


def test_a_blocked_pour_is_not_simulated_at_fast_fidelity(can_worlds):
    top = np.array([0, 0, 0.092, 1.0, 0.0, 0.0, 0.0])  # from above, fingers across the lid
    for world, simulated in zip(can_worlds, (False, True), strict=True):
        lift = run_lift(world, top)
        result = ROLLOUTS["pour"](world, lift)
        assert result.verdict.reason == "blocked_opening"
        assert result.metrics.simulated is simulated


@pytest.mark.slow
def test_fast_rollouts_end_once_decided():
    """The small pan clamped by its handle, poured: its shallow contents run over the rim as
    it tips. Its first variant spills at both fidelities (measured 2026-12-17; with the next
    variant it drops, test_pour); the fast rollout stops once that is decided, the reference
    runs on."""
    from graspsim.sim.actions import pour

    rise = np.radians(25)  # the handle rises 25 deg; fingers above and below it
    along = np.array([np.cos(rise), 0.0, np.sin(rise)])
    across_up = np.array([-np.sin(rise), 0.0, np.cos(rise)])
    rotation = frame_from_axes(across_up, -along)
    pose = np.concatenate([[0.143, 0.0, 0.080], Rotation.from_matrix(rotation).as_quat()])
    steps, reasons = {}, {}
    for config in (DEFAULT, REFERENCE):
        world = TrialWorld.build(get_object("pan_small"), config)
        lift = run_lift(world, pose)
        assert lift.held
        variant = pour.variant_order(world, lift)[0]  # the variant run_pour carries out first
        restore_lifted(world, lift)
        plan = pour.plan_pour(world, lift, variant)
        trace = roll_out(world, plan)
        reasons[config.fidelity] = pour.judge_pour(trace, plan, world).verdict.reason
        steps[config.fidelity] = trace.steps
    assert reasons["fast"] == reasons["reference"] and reasons["fast"] in ("spilled", "dropped")
    assert steps["fast"] < steps["reference"]


@pytest.mark.slow
def test_fast_agrees_with_reference_on_a_slice_of_the_fixture():
    """The first antipodal grasp of each fixture object, all six labels, both fidelities.

    Measured (AMD EPYC, 2026-12-17, the pour about the lip): 34 of 36 agree. The two that do
    not sit on a threshold: jug_milk's lift (slipped at fast, ok at reference) and coke_can's
    rim grasp (z 147 mm, above the lid) poured in its second variant, which drops the can at 52
    deg of tilt at fast and holds it at reference (26 of 32 in the glass); its first variant
    misses at both (7/16 and 13/32). The full agreement is graspsim bench's label_agreement."""
    grasps = json.loads(FIXTURE.read_text())["grasps"]
    agree = total = 0
    for name, by_sampler in grasps.items():
        record = get_object(name)
        pose = np.asarray(by_sampler["antipodal"][0])
        labels = [
            label_in_world(TrialWorld.build(record, config), pose, LABELS)
            for config in (DEFAULT, REFERENCE)
        ]
        for action in LABELS:
            agree += labels[0].verdict(action) == labels[1].verdict(action)
            total += 1
    assert agree >= total - 2, f"{agree} of {total}"


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["fast", "reference"])
def test_a_label_does_not_depend_on_the_grasps_simulated_before(fidelity):
    """One world serves every grasp of an object: relabelling a grasp after others gives the
    same labels and metrics as the first time, and as a fresh world."""
    config = dataclasses.replace(DEFAULT, fidelity=fidelity)
    record = get_object("mug_classic")
    world = TrialWorld.build(record, config)
    poses = sample_grasps(record, 3, seed=1, world=world).poses
    first = label_in_world(world, poses[0], LABELS)
    for pose, actions in zip(poses[1:], (["pour"], ["serve"]), strict=True):
        label_in_world(world, pose, actions)  # a rollout with contents last
    again = label_in_world(world, poses[0], LABELS)
    fresh = label_in_world(TrialWorld.build(record, config), poses[0], LABELS)
    as_text = [json.dumps(r.to_dict(), sort_keys=True) for r in (first, again, fresh)]
    assert as_text[0] == as_text[1] == as_text[2]
