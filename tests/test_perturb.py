"""Perturbed worlds (graspsim.sim.perturb): seeded draws, exact restore, robust rates."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, Config, PerturbationConfig
from graspsim.errors import InputError
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim import perturb
from graspsim.sim.label import label_in_world
from graspsim.sim.perturb import (
    Perturbation,
    RobustRate,
    StoppingRule,
    draw,
    perturbed,
    perturbed_labels,
    robust_labels,
    wilson_interval,
)
from graspsim.sim.results import ActionResult, LabelResult, LiftMetrics, LiftResult, Verdict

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
FULL = PerturbationConfig(trials=8, adaptive=False)  # every label in all 8 worlds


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


def _adaptive_agrees_with_full_k(
    world, pose, full, min_trials=2, nominal=None
) -> perturb.RobustTally:
    """The adaptive tally of ``pose`` (lift alone), checked against the ``full`` K one: the
    same verdict, its worlds the first of full K's with the same outcomes, fewer steps."""
    settings = PerturbationConfig(trials=8, min_trials=min_trials)
    adaptive = robust_labels(world, pose, ["lift"], settings, nominal=nominal)
    rate, whole = adaptive.rate("lift"), full.rate("lift")
    assert rate.valid == whole.valid and rate.max_trials == 8
    n = rate.trials
    assert adaptive.worlds["lift"] == list(range(n)) and len(adaptive.perturbations) == n
    assert (
        adaptive.outcomes["lift"] == full.outcomes["lift"][:n]
    )  # the same physics, world by world
    assert adaptive.simulated_steps < full.simulated_steps
    return adaptive


def test_a_centred_side_grasp_of_the_can_survives_perturbation(can_world):
    full = robust_labels(can_world, CENTRED, ["lift"], FULL)
    rate = full.rate("lift")
    assert rate.trials == 8 and rate.successes >= 7, rate  # measured 8 of 8
    assert rate.valid
    # Clear-cut: adaptive K stops once two worlds agree: two perturbed ones, at a quarter of
    # the steps, or the nominal one and the first perturbed one, at an eighth.
    adaptive = _adaptive_agrees_with_full_k(can_world, CENTRED, full)
    assert adaptive.rate("lift").trials == 2 and adaptive.rate("lift").valid
    assert adaptive.simulated_steps < 0.3 * full.simulated_steps
    nominal = label_in_world(can_world, CENTRED, ["lift"])
    voted = _adaptive_agrees_with_full_k(can_world, CENTRED, full, nominal=nominal)
    assert voted.rate("lift").trials == 1 and voted.simulated_steps < 0.15 * full.simulated_steps


def test_a_grasp_at_the_edge_of_holding_survives_less_often(can_world):
    nominal = label_in_world(can_world, EDGE, ["lift"])
    assert nominal.lift.verdict.valid  # the nominal label says valid...
    tally = robust_labels(can_world, EDGE, ["lift"], FULL)
    rate = tally.rate("lift")
    assert 1 <= rate.successes <= 6, rate  # ...but a 2 mm miss drops it (measured 5 of 8)
    assert not rate.valid and set(rate.reasons) <= {"ok", "dropped", "slipped", "missed"}
    # The exact rule alone stops at the second failure, which decides it (7 of 8 are needed).
    exact = _adaptive_agrees_with_full_k(can_world, EDGE, tally, min_trials=9).rate("lift")
    assert exact.trials - exact.successes == 2 and exact.trials < 8
    # Agreement is the rule's documented risk: this grasp, 5 of 8 over all K, lifts nominally
    # and in its first two worlds, and adaptive K calls it valid (StoppingRule, rule 2).
    assert tally.outcomes["lift"][:2] == [True, True]
    wrong = robust_labels(can_world, EDGE, ["lift"], PerturbationConfig(trials=8), nominal)
    assert wrong.rate("lift").valid and wrong.rate("lift").trials == 1


def test_an_action_of_a_world_whose_lift_failed_is_lift_failed(can_world):
    tally = robust_labels(can_world, EDGE, ["lift", "clean"], FULL)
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


# --------------------------------------------------------------------------- the stopping rule


def _full_verdict(outcomes, threshold: float) -> bool:
    return sum(outcomes) / len(outcomes) >= threshold


@pytest.mark.parametrize("k, threshold", [(8, 0.8), (5, 0.5), (6, 1.0), (7, 0.3)])
def test_the_exact_rule_decides_as_soon_as_no_world_left_can_change_the_verdict(k, threshold):
    exact = StoppingRule(k, threshold, min_trials=k + 1)  # rule 1 alone
    for outcomes in itertools.product((False, True), repeat=k):
        for n in range(1, k + 1):
            s = sum(outcomes[:n])
            finals = {
                _full_verdict(outcomes[:n] + rest, threshold)
                for rest in itertools.product((False, True), repeat=k - n)
            }
            decided = exact.verdict(s, n, nominal=bool(n % 2))  # the nominal plays no part
            # Decided exactly when every completion of the first n worlds ends the same way...
            assert (decided is not None) == (len(finals) == 1), (outcomes[:n], finals)
            if decided is not None:
                # ...and then that verdict, which is the rate's over the n worlds too.
                assert finals == {decided} and RobustRate(n, s, threshold).valid == decided


def test_agreement_decides_after_min_trials_worlds_that_all_agree():
    rule = StoppingRule(8, 0.8, min_trials=2)
    assert rule.need == 7
    assert rule.verdict(1, 1) is None and rule.verdict(0, 1) is None  # one world: too few
    assert rule.verdict(2, 2) is True and rule.verdict(0, 2) is False  # two that agree
    assert rule.verdict(1, 2) is None  # they disagree: the exact rule alone goes on...
    assert rule.verdict(1, 3) is False  # ...a second failure rules out 7 of 8
    assert rule.verdict(6, 7) is None and rule.verdict(7, 8) is True  # borderline: all K
    assert StoppingRule(8, 0.8, min_trials=3).verdict(2, 2) is None
    # The nominal world is a vote: one perturbed world that agrees with it decides...
    assert rule.verdict(1, 1, nominal=True) is True and rule.verdict(0, 1, nominal=False) is False
    # ...one that does not leaves it to two perturbed worlds that agree, or to the exact rule.
    assert rule.verdict(0, 1, nominal=True) is None and rule.verdict(1, 1, nominal=False) is None
    assert rule.verdict(2, 2, nominal=False) is True and rule.verdict(1, 2, nominal=True) is None
    assert rule.rolled_out([False, True] + [True] * 6, nominal=True) == 8
    full = StoppingRule(8, 0.8, adaptive=False)
    assert [full.verdict(n, n) for n in range(1, 8)] == [None] * 7 and full.verdict(8, 8)
    assert rule.rolled_out([True] * 8) == 2 and rule.rolled_out([True, False] + [True] * 6) == 8
    assert rule.rolled_out([True, False, True, False, True]) == 4
    # Every decision is the rate's over the worlds rolled out.
    for n in range(1, 9):
        for s in range(n + 1):
            decided = rule.verdict(s, n)
            assert decided is None or decided == RobustRate(n, s, 0.8).valid


def _wrong(rule: StoppingRule, p: float, nominal: bool | None) -> float:
    """P(adaptive verdict != all K's) over every outcome sequence of an action of rate p."""
    wrong = 0.0
    for outcomes in itertools.product((False, True), repeat=rule.trials):
        n = rule.rolled_out(outcomes, nominal)
        if rule.verdict(sum(outcomes[:n]), n, nominal) != _full_verdict(outcomes, 0.8):
            wrong += p ** sum(outcomes) * (1 - p) ** (rule.trials - sum(outcomes))
    return wrong


@pytest.mark.parametrize(
    "p, with_nominal, without",
    [(0.99, 0.0020, 0.0014), (0.95, 0.042, 0.030), (0.9, 0.135, 0.093), (0.8, 0.34, 0.22)],
)
def test_agreement_errs_as_often_as_the_docstring_says(p, with_nominal, without):
    """K 8, need 7, min_trials 2: ``p^m P(Bin(8 - m, 1 - p) >= 2)``, m = 1 perturbed world
    beside a valid nominal one, m = 2 without it; the docstring's numbers."""
    rule, q = StoppingRule(8, 0.8, min_trials=2), 1 - p
    for m, documented, nominal in ((1, with_nominal, True), (2, without, None)):
        tail = 1 - sum(math.comb(8 - m, j) * q**j * p ** (8 - m - j) for j in (0, 1))
        assert _wrong(rule, p, nominal) == pytest.approx(p**m * tail, rel=1e-9)
        assert _wrong(rule, p, nominal) == pytest.approx(documented, rel=0.03)
    # Nominal invalid: world 0 fails and the other 7 all pass, (1 - p) p^7 (at most 0.049), or
    # worlds 0 and 1 pass and two of the rest fail, as without the nominal.
    assert _wrong(rule, p, False) == pytest.approx(q * p**7 + _wrong(rule, p, None), rel=1e-9)
    assert max(x / 80 * (1 - x / 80) ** 7 for x in range(81)) == pytest.approx(0.049, abs=5e-4)


def _scripted(world, pose, actions, config, indices, on_tick=None):
    """perturbed_labels of a made-up grasp: lift holds in every world, clean fails from world 1
    on, push succeeds in even worlds; records which actions each world was asked for."""
    (k,) = indices
    _asked.append((k, tuple(actions)))
    verdicts = {"clean": k == 0, "push": k % 2 == 0}
    lift = LiftResult(Verdict(True, "ok"), LiftMetrics(simulated_steps=100), np.eye(4))
    rollouts = {
        a: ActionResult(Verdict(verdicts[a], "ok" if verdicts[a] else "dropped"), None, 10)
        for a in actions
    }
    yield draw(config, k), LabelResult(lift, rollouts)


_asked: list[tuple[int, tuple[str, ...]]] = []


def test_a_world_is_rolled_out_only_for_the_labels_still_open(monkeypatch):
    _asked.clear()
    monkeypatch.setattr(perturb, "perturbed_labels", _scripted)
    monkeypatch.setattr(perturb, "settle_steps", lambda world: 7)
    tally = robust_labels(None, CENTRED, ["lift", "clean", "push"], PerturbationConfig(trials=8))
    # lift 2 of 2: decided; clean 1, 0, 0: two failures; push 1, 0, 1, 0: two failures.
    assert _asked == [
        (0, ("clean", "push")), (1, ("clean", "push")), (2, ("clean", "push")), (3, ("push",)),
    ]  # fmt: skip
    assert tally.count("lift") == (2, 2) and tally.count("clean") == (1, 3)
    assert tally.count("push") == (2, 4) and tally.worlds["push"] == [0, 1, 2, 3]
    assert not tally.rate("clean").valid and tally.rate("lift").valid
    # Steps: every world's settling and lift, and each rollout simulated in it.
    assert tally.simulated_steps == 4 * (7 + 100) + 10 * (3 + 4)
    _asked.clear()
    robust_labels(None, CENTRED, ["lift", "clean", "push"], replace(FULL, trials=3))
    assert _asked == [(k, ("clean", "push")) for k in range(3)]  # no adaptive stop: all K
    # The nominal labels vote: each world 0 outcome that agrees with them decides its label.
    _asked.clear()
    nominal = next(_scripted(None, CENTRED, ["clean", "push"], FULL, [0]))[1]
    assert all(v.valid for v in nominal.verdicts().values())
    tally = robust_labels(None, CENTRED, ["lift", "clean", "push"], replace(FULL, adaptive=True),
                          nominal)  # fmt: skip
    assert _asked[1:] == [(0, ("clean", "push"))]  # one perturbed world for all three
    assert tally.count("lift") == (1, 1) and tally.count("clean") == (1, 1)


def test_min_trials_below_one_is_refused():
    with pytest.raises(InputError, match="min_trials"):
        PerturbationConfig(min_trials=0)
