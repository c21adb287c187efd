"""The arm in the kitchen: the four scenarios over seeds, their videos, and the arm's labels
against the floating gripper's.

    python experiments/arm_scenarios.py                  # all three parts, ~20 minutes
    python experiments/arm_scenarios.py --seeds 3 --agreement 12 --no-video   # a quick look
    python experiments/arm_scenarios.py --doc-only      # docs/arm.md from out/arm/results.json
    python experiments/arm_scenarios.py --agreement-only   # part 3 again, the rest from there

1. **Scenarios**: each of ``graspsim.plan.scenarios.SCENARIOS`` is run by ``execute`` (no
   model: sampled grasps, physics-verified) for seeds ``0 .. n-1``: success rate, attempts,
   IK + planning time per attempted grasp.
2. **Videos**: seed 0 of each scenario is filmed to ``out/arm/<scenario>.mp4`` (git-ignored:
   run this script to make them) and four stills of it go to ``docs/arm/<scenario>.png``.
3. **Agreement**: for several (object, action) pairs, sampled grasps that the arm can carry out
   (its planner passes them) are executed by the arm *and* labelled by the floating gripper,
   without verification; the two labels are compared grasp by grasp.

It writes ``docs/arm.md``: the placement, the frames, the settings, and the measured tables
(the measurements themselves to ``out/arm/results.json``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import Counter
from pathlib import Path

import numpy as np

import graspsim  # noqa: F401  (first: chooses the GL backend)
from graspsim.assets.objects import get_object
from graspsim.bench import cpu_model, machine
from graspsim.bench import planning as planning_bench
from graspsim.plan.choose import FloatingLabels, reach_order, sampled_candidates
from graspsim.plan.errors import PlanningError
from graspsim.plan.execute import ArmScene, CandidateSource, execute
from graspsim.plan.planner import ArmPlanner
from graspsim.plan.rollout import run_plan
from graspsim.plan.scenarios import SCENARIOS
from graspsim.sampling import rng_for
from graspsim.scene.arm_world import BASE_POSITION, ArmWorld

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "arm.md"
KEPT_SECTIONS = ("## Other hands on the wrist flange",)  # measured by hand, not by this script
STILLS = ROOT / "docs" / "arm"
VIDEOS = ROOT / "out" / "arm"
RESULTS = VIDEOS / "results.json"
# (object, action, yaw in degrees): a pour needs the can's mouth turned towards the glass, as in
# the pour scenario (docs/arm.md says why); its grasps come from a larger pool, being rarer.
AGREEMENT_PAIRS = (
    ("coke_can", "clean", 0.0), ("coke_can", "serve", 0.0), ("coke_can", "push", 0.0),
    ("coke_can", "pour", 90.0), ("mug_classic", "serve", 0.0), ("mug_classic", "pull", 0.0),
    ("mug_classic", "pour", 90.0), ("glass_tumbler", "clean", 0.0),
    ("glass_tumbler", "push", 0.0), ("pan_frying", "pull", 0.0), ("bowl_salad", "serve", 0.0),
)  # fmt: skip
POOL = {"pour": 192}  # sampled grasps per pair, where not 64


def run_scenarios(seeds: int) -> dict[str, dict]:
    rows = {}
    for name, scenario in SCENARIOS.items():
        record = get_object(scenario.object_name)
        scene = ArmScene.build(record, object_yaw_rad=scenario.object_yaw_rad)
        runs = []
        for seed in range(seeds):
            started = time.perf_counter()
            result = execute(
                record, scenario.action, seed=seed, object_yaw_rad=scenario.object_yaw_rad,
                candidates=CandidateSource(keep=scenario.grasp_filter()), scene=scene,
            ).to_dict()  # fmt: skip
            result["wall_s"] = time.perf_counter() - started
            runs.append(result)
            print(f"{name} seed {seed}: {result['reason']} after {result['attempts']} attempts")
        rows[name] = {"scenario": name, "runs": runs}
    return rows


def _per_attempt_ms(runs: list[dict]) -> list[float]:
    return [
        1e3 * (entry.get("ik_time_s", 0.0) + entry.get("planning_time_s", 0.0))
        for run in runs
        for entry in run["attempt_log"]
    ]


def film(name: str) -> Path | None:
    """Seed 0 of a scenario to out/arm/<name>.mp4, four stills of it to docs/arm/<name>.png."""
    import imageio.v2 as imageio

    scenario = SCENARIOS[name]
    video = VIDEOS / f"{name}.mp4"
    report = execute(
        get_object(scenario.object_name), scenario.action, seed=0,
        object_yaw_rad=scenario.object_yaw_rad,
        candidates=CandidateSource(keep=scenario.grasp_filter()), video=video,
    )  # fmt: skip
    if report.grasp is None or not video.exists():
        return None
    with imageio.get_reader(video) as reader:
        frames = [frame for frame in reader]
    picks = np.linspace(0, len(frames) - 1, 5).astype(int)[1:]  # 25, 50, 75, 100 %
    strip = np.concatenate([frames[i][::2, ::2] for i in picks], axis=1)
    STILLS.mkdir(parents=True, exist_ok=True)
    still = STILLS / f"{name}.png"
    imageio.imwrite(still, strip)
    return still


def agreement(per_pair: int, seed: int = 0) -> list[dict]:
    """Grasps the arm can carry out, executed by the arm and labelled by the floating gripper."""
    cases = []
    for object_name, action, yaw_deg in AGREEMENT_PAIRS:
        record = get_object(object_name)
        world = ArmWorld.build(record, object_yaw_rad=float(np.radians(yaw_deg)))
        labels = FloatingLabels(record)
        planner = ArmPlanner(world, rng_for(seed, record.name, 9))
        pool = reach_order(
            sampled_candidates(labels, POOL.get(action, 64), seed),
            world.start_object_pose_world(),
            BASE_POSITION[:2],
        )  # fmt: skip
        found = 0
        for candidate in pool:
            if found == per_pair:
                break
            try:
                plan = planner.plan(candidate.pose, action)
            except PlanningError:
                continue
            found += 1
            arm = run_plan(world, planner.ik, plan, action)
            floating = labels.label(candidate.pose, action).to_dict()[action]
            metrics = arm.action.to_dict()["metrics"] if arm.action is not None else {}
            cases.append({
                "object": object_name, "action": action, "yaw_deg": yaw_deg,
                "grasp": [round(float(v), 4) for v in candidate.pose],
                "arm_valid": arm.success, "arm_reason": arm.reason,
                "floating_valid": bool(floating["valid"]), "floating_reason": floating["reason"],
                "slowed": metrics.get("arm_slowed", 1), "lag_m": metrics.get("arm_lag_m"),
                "arm_contacts": arm.arm_contacts, "arm_metrics": metrics,
                "arm_lift": arm.lift.verdict.reason, "hand_contacts": arm.hand_contacts,
                "floating_metrics": floating["metrics"],
            })  # fmt: skip
            print(f"{object_name} {action}: arm {arm.reason}, floating {floating['reason']}")
    return cases


def _failure(run: dict) -> str:
    """One failed scenario run, in words, from its own result."""
    if run["grasp"] is None:
        return (
            f"`{run['reason']}`: none of the {run['attempts']} grasps tried could be carried out "
            "by the arm (or confirmed by the floating gripper)"
        )
    action = run["execution"]["action"] or {}
    metrics = action.get("metrics", {})
    keys = ("poured_fraction", "particles_spilled", "mirrored", "arm_slowed", "target_error_m")
    shown = ", ".join(f"{k} {metrics[k]}" for k in keys if k in metrics)
    return f"`{run['reason']}` after a planned grasp ({shown})"


def _explain(case: dict) -> str:
    """What differed, from the two rollouts' own numbers."""
    parts = []
    if case["arm_reason"] == "lift_failed":
        parts.append(f"the arm's own lift ended {case['arm_lift']}")
        if case["hand_contacts"]:
            parts.append("the hand touched " + ", ".join(case["hand_contacts"][:2]))
    if case["arm_contacts"]:
        parts.append("an arm link touched " + ", ".join(case["arm_contacts"][:2]))
    if case["slowed"] and case["slowed"] > 1:
        parts.append(f"the arm ran the motion {case['slowed']}x slower (velocity limits)")
    arm, floating = case["arm_metrics"], case["floating_metrics"]
    for key in ("poured_fraction", "target_error_m", "tilt_deg", "tracking_error_m",
                "object_travel_m", "drag_m", "particles_spilled"):  # fmt: skip
        if key in arm and key in floating and arm[key] != floating[key]:
            parts.append(f"{key} {arm[key]} (arm) vs {floating[key]} (floating)")
    if case["lag_m"]:
        parts.append(f"the hand lagged its targets by up to {100 * case['lag_m']:.1f} cm")
    return "; ".join(parts[:4]) or "see metrics"


def write_doc(scenarios: dict, videos: dict, cases: list[dict], bench: dict) -> None:
    lines = [HEADER, "## Scenarios (measured)", ""]
    lines += [
        "`execute` without a model (sampled grasps, physics-verified), seeds "
        f"0..{len(next(iter(scenarios.values()))['runs']) - 1}, on {cpu_model()} "
        f"({time.strftime('%Y-%m-%d')}).", "",
        "| scenario | object, action, placement | success | median attempts | "
        "median IK + planning per attempted grasp | failures |",
        "|---|---|---|---|---|---|",
    ]  # fmt: skip
    for name, row in scenarios.items():
        scenario, runs = SCENARIOS[name], row["runs"]
        wins = sum(r["success"] for r in runs)
        failures = Counter(r["reason"] for r in runs if not r["success"])
        lines.append(
            f"| `{name}` | {scenario.object_name}, {scenario.action}, turned "
            f"{scenario.object_yaw_deg:g} deg | {wins}/{len(runs)} | "
            f"{statistics.median(r['attempts'] for r in runs):g} | "
            f"{statistics.median(_per_attempt_ms(runs)):.1f} ms | "
            f"{', '.join(f'{k} x{v}' for k, v in failures.items()) or '-'} |"
        )
    stories = "; ".join(f"`{name}`: {SCENARIOS[name].story}" for name in scenarios)
    lines += ["", f"Stories: {stories}.", ""]
    failed = [(n, seed, run) for n, row in scenarios.items()
              for seed, run in enumerate(row["runs"]) if not run["success"]]  # fmt: skip
    if failed:
        lines += ["The failed runs:", ""]
        lines += [f"- `{name}` seed {seed}: {_failure(run)}" for name, seed, run in failed]
        lines.append("")
    if videos:
        lines += ["### Videos", "",
                  "Made by this script into `out/arm/<scenario>.mp4` (not committed: run it). "
                  "Stills at 25, 50, 75 and 100 % of each video:", ""]  # fmt: skip
        for name, still in videos.items():
            lines += [f"- `{name}` (`out/arm/{name}.mp4`): ![{name}](arm/{Path(still).name})"]
        lines.append("")
    lines += ["## IK and planning time (`graspsim bench`, section `planning`)", "",
              "| figure | value |", "|---|---|"]  # fmt: skip
    lines += [f"| `{key}` | {value} |" for key, value in {**machine(), **bench}.items()]
    lines += ["", AGREEMENT_INTRO, ""]
    if cases:
        agree = [c for c in cases if c["arm_valid"] == c["floating_valid"]]
        lines += [
            f"**{len(agree)} of {len(cases)} grasps agree "
            f"({100 * len(agree) / len(cases):.0f} %).**",
            "", "| object | action | turned | grasps | agree | arm valid | floating valid |",
            "|---|---|---|---|---|---|---|",
        ]  # fmt: skip
        for object_name, action, yaw_deg in AGREEMENT_PAIRS:
            group = [c for c in cases if (c["object"], c["action"]) == (object_name, action)]
            if not group:
                lines.append(f"| {object_name} | {action} | {yaw_deg:g} deg | 0 | - | - | - |")
                continue
            lines.append(
                f"| {object_name} | {action} | {yaw_deg:g} deg | {len(group)} | "
                f"{sum(c['arm_valid'] == c['floating_valid'] for c in group)} | "
                f"{sum(c['arm_valid'] for c in group)} | "
                f"{sum(c['floating_valid'] for c in group)} |"
            )
        disagreements = [c for c in cases if c["arm_valid"] != c["floating_valid"]]
        lines += ["", "### Disagreements", ""]
        if not disagreements:
            lines.append("None.")
        for c in disagreements:
            pose = " ".join(f"{v:g}" for v in c["grasp"])
            lines.append(
                f"- {c['object']} {c['action']}, grasp `{pose}`: arm **{c['arm_reason']}**, "
                f"floating **{c['floating_reason']}**: {_explain(c)}."
            )
        lines += ["", DISAGREEMENT_NOTES]
    # Sections written by hand after the generated ones stay as they are.
    old = DOC.read_text() if DOC.exists() else ""
    kept = [old[old.index(h) :].split("\n## ", 1)[0].rstrip() for h in KEPT_SECTIONS if h in old]
    DOC.write_text("\n\n".join(["\n".join(lines).rstrip(), *kept]) + "\n")
    print(f"wrote {DOC}")


HEADER = """# The arm: TIAGo in the kitchen (issue 8)

`graspsim execute --object NAME --action A [--model MODEL_DIR] [--seed S] [--video out.mp4]
[--json]` grasps an object with the TIAGo's arm and carries out the action: grasp candidates,
best first, go through mink IK and OMPL RRTConnect; the first the arm can carry out is executed
in physics and judged by the floating gripper's own criteria. This page is written by
`experiments/arm_scenarios.py`.

## Where the robot stands, and why

The robot (`assets/tiago/tiago_arm.xml`: torso lift, 7-DoF arm, PAL gripper) is attached to the
kitchen at `base_link` = (-0.75, 0, 0), facing +x (`graspsim.scene.arm_world.BASE_POSITION`),
on the table's -x side, the side the push convention calls the robot's: the table edge is
0.15 m ahead of the base centre.

- *Not closer.* The torso's shoulder box (under arm_1) reaches 0.143 m ahead of the base
  centre at 0.63 to 0.70 m + torso height: from x > -0.743 it overlaps the table top as the
  torso passes through 0.01 to 0.12 m. And the grasp of a can at the table centre, its
  pre-grasp 10 cm back, leaves the wrist only 0.30 m from the shoulder: closer still, the arm
  cannot fold for it.
- *Not farther.* The serve target is 30 cm beyond the object spot (x = 0.3); a side grasp
  there puts the wrist at x = 0.04 to 0.06, about 0.7 m from the shoulder at x = -0.66,
  against the arm's 0.76 m reach (shoulder to wrist, summed link offsets). From -0.85 the
  serve target is out of reach.
- *y = 0*: between the target glass (y = +0.30) and the bin (y = -0.33). Moving the base
  towards the glass (y = 0.1 to 0.2) did not make more pours feasible (measured: 3, 0, 0 of 60
  sampled grasps).
- The base cylinder (radius 0.265 m, 0.30 m tall) stands 0.115 m under the table (its
  underside at 0.71 m), clear of the legs at y = +-0.42.
- *The ready pose.* At this distance the tucked home pose puts the forearm into the table
  top's edge (from -0.80 it clears it by 3 mm, in a pocket RRTConnect found no way out of in
  seconds); the arm world starts from `READY_QPOS` instead: torso 0.30 m, the upper arm out
  to the right, elbow up, gripper 25 cm over the table's near edge, fingers down and open
  (from there RRTConnect plans in milliseconds).

## Frames, beside the paper's Eq. 2

The paper computes the gripper pose in the world as
`T_h^w = T_o^w (T_o^h)^-1` (Eq. 2), `T_o^h` being the object in the hand's frame. graspsim
writes `T_a_b` for the pose of frame `b` in frame `a` (`T_a_b @ [p_b, 1] = [p_a, 1]`) and
stores the grasp as `T_object_grasp` (the paper's `(T_o^h)^-1`), so Eq. 2 reads

    T_world_grasp = T_world_object @ T_object_grasp        (graspsim.plan.goals.grasp_world)

with `T_world_object` the object's settled pose in the arm world (turned by the scenario's
yaw, if any) and the grasp frame graspsim's: origin midway between the pads, +z approach, +x
closing. The site `tiago/gripper/grasp` is that frame on the robot. The pre-grasp is the
grasp moved `pregrasp_distance_m` = 0.10 m back along its own +z, same orientation.

## How a grasp is planned (graspsim.plan)

- **IK** (mink 1.3, solver daqp) on the kinematic model (kitchen + robot, no free bodies): a
  FrameTask on the grasp site (position and orientation cost 1, Levenberg-Marquardt damping
  0.1), a PostureTask towards the start (cost 1e-3), ConfigurationLimit, VelocityLimit
  (torso 0.07 m/s, arm 1.5 rad/s, wrist 2.0 rad/s, graspsim's own choice) and a
  CollisionAvoidanceLimit keeping the arm links 8 mm off the table and the bin; step 0.5 s,
  tolerance 1 mm and 1 deg, at most 60 iterations per start (fewer when the error stalls),
  13 starts: the ready pose and the last pre-grasps planned, then seeded random ones. A link
  bound refuses goals whose wrist would be farther than 0.76 m from the shoulder at once.
- **Goals**: the pre-grasp is solved; the approach, close, lift (10 cm) and hold of the lift
  trial are then followed from it by differential IK, so the grasp configuration is where the
  straight approach ends (within 5 mm, 3 deg). A configuration is rejected when MuJoCo's
  collision check of the arm world finds contact: any penetration, an arm link within 5 mm of
  the scene, and the object counting as an obstacle except for the pads' contact with it at
  the grasp; away from the grasp (transit, pre-grasp) the whole robot keeps off the
  object (5 mm). The approach and the lift are checked every 0.002 rad, arm links 2 mm off.
- **The action**: its own planner runs on the predicted lifted state and the arm follows its
  schedule kinematically; the hand may lag its targets by at most 1 cm while moving, must be
  back within 3 mm at the end of every hold of 0.2 s or more, and no arm link may touch
  anything; if the arm cannot keep up, the motion is slowed 2x, then 3x (the same path).
  At most 3 pre-grasp solutions are tried per grasp.
- **RRTConnect** (ompl 2.0.1) from the ready pose to the pre-grasp over torso + 7 arm joints,
  at most 20,000 validity checks per attempt (about 0.5 s), 3 attempts, validity = the
  collision check above, simplified (`PathSimplifier.simplifyMax`), re-checked every
  0.005 rad and timed as minimum-jerk segments at the velocity limits. Nothing in planning is
  bounded by time, so a loaded machine plans what a quiet one does.
- **Execution**: position servos track the joint targets with velocity feed-forward; the lift
  is judged by `judge_lift` (same reasons), the action by its own judge; `arm_collision` when
  an arm link touched anything (spilt contents excepted), `unreachable` / `no_path` /
  `arm_collision` for a candidate the planner refused (the next is tried).
- **Candidates**: without a model, 192 antipodal grasps, in reach order (approach axis along
  the line from the base to the grasp first), at most 96 attempted; a grasp the arm can carry
  out is executed only if the floating gripper's label for the action is valid (else
  `not_verified`, next). With `--model`, the vote's ranking (`graspsim.learn.apply
  .rank_grasps`: valid by 2 of 3, best mean P(valid) first), trusted as it is.

Why the coke can is turned 90 degrees for the pour: the pour (graspsim.sim.actions.pour)
tips the can 180 degrees about the horizontal axis across its off-centre mouth, after turning
that axis onto world x. With the mouth towards the glass (+y), that axis already is world x and
a side grasp from the robot (approach +x) tips the can by rolling the wrist about its own
axis (arm_5 and arm_7 share the half turn). Standing as in the dataset (mouth at +x) the tip
becomes a pitch of the hand, which the arm follows only from rare grasps: with the same
settings `execute` found a pour for 1 of 5 seeds (96 attempts each). Even turned, only a few
per cent of sampled grasps allow the pour (2 of 60), all side grasps from the robot: hence 192
samples, taken in reach order. The small pan's handle points to the robot's right front
(turned -135 degrees): held by the handle as the dataset stands it (handle at +x, away from the
robot), the wrist would be 0.97 m from the shoulder.
"""

AGREEMENT_INTRO = """## Agreement with the floating gripper (item 9)

For each (object, action) pair, antipodal grasps (seed 0; 64 of them, 192 for a pour) are taken
in reach order; the first ones the arm planner passes are executed by the arm, and the same
grasp is labelled by the floating gripper (`label_in_world`), neither verified by the other. A
grasp agrees when both call it valid or both invalid. For a pour the object stands turned 90
degrees, its mouth towards the glass, as in the pour scenario; the floating gripper labels
the grasp as a dataset does, the object unturned (its pour turns the tilt axis itself)."""

DISAGREEMENT_NOTES = """Why they can differ, by construction: the arm carries the object through the
action at its own pace (slowed 2x or 3x where its joint velocities would not keep up: a slower
pour tips the particles out along a different stream), its hand lags the scripted targets by up
to 1 cm, the tracker may take the other pour sense first where the planned one is out of the
arm's reach, and the wrist turns within its joint limits (a 180 degree tip is a roll shared by
arm_5 and arm_7, +-120 deg each), while the floating gripper's six servos follow any
target within a millimetre. Grasps the arm cannot carry out at all are not in the table: they
are refused before physics (`unreachable`, `arm_collision`, `no_path`)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--agreement", type=int, default=40, help="grasps in all, roughly")
    parser.add_argument("--no-video", action="store_true")
    parser.add_argument("--doc-only", action="store_true", help=f"rewrite the doc from {RESULTS}")
    parser.add_argument(
        "--agreement-only", action="store_true",
        help=f"measure the agreement again; the scenarios and videos from {RESULTS}",
    )  # fmt: skip
    args = parser.parse_args()
    if args.doc_only or args.agreement_only:
        saved = json.loads(RESULTS.read_text())
        if args.agreement_only:
            saved["cases"] = agreement(max(1, round(args.agreement / len(AGREEMENT_PAIRS))))
            RESULTS.write_text(json.dumps(saved, default=str))
        write_doc(saved["scenarios"], saved["videos"], saved["cases"], saved["bench"])
        return
    scenarios = run_scenarios(args.seeds)
    videos = {}
    if not args.no_video:
        for name in SCENARIOS:
            still = film(name)
            if still is not None:
                videos[name] = still
    per_pair = max(1, round(args.agreement / len(AGREEMENT_PAIRS)))
    cases = agreement(per_pair)
    bench = planning_bench.run("coke_can", trials=24, seed=0)
    VIDEOS.mkdir(parents=True, exist_ok=True)
    videos = {name: str(still) for name, still in videos.items()}
    RESULTS.write_text(json.dumps(
        {"scenarios": scenarios, "videos": videos, "cases": cases, "bench": bench}, default=str
    ))  # fmt: skip
    write_doc(scenarios, videos, cases, bench)


if __name__ == "__main__":
    main()
