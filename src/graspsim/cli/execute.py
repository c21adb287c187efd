"""``graspsim execute``: the TIAGo arm to the chosen grasp, then the action (issue 8), with
any parallel gripper on its wrist flange (``--gripper``, issue 11)."""

from __future__ import annotations

import argparse
import math

from graspsim.cli.common import (
    add_command,
    add_gripper_argument,
    finite_float,
    gripper_spec,
    print_json,
    stderr_console,
)

SUMMARY_KEYS = ("attempts", "ik_time_s", "planning_time_s", "path_length_rad")


def cmd_execute(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.plan.choose import load_vote
    from graspsim.plan.execute import CandidateSource, execute
    from graspsim.sim.actions import check_action

    record = get_object(args.object)
    check_action(args.action)
    gripper = gripper_spec(args.gripper)
    model = load_vote(args.model) if args.model else None  # refused before any physics
    with stderr_console().status(f"planning and executing {args.action} of {record.name}"):
        report = execute(
            record, args.action, candidates=CandidateSource(model=model), seed=args.seed,
            video=args.video, object_yaw_rad=math.radians(args.object_yaw), gripper=gripper,
        )  # fmt: skip
    result = report.to_dict()
    if args.json:
        print_json(result)
        return 0
    verdict = "success" if result["success"] else "failed"
    print(f"{record.name}, {args.action}: {verdict} ({result['reason']})")
    print(f"gripper: {result['gripper']}")
    if result["grasp"] is not None:
        print("grasp: " + " ".join(f"{v:.4f}" for v in result["grasp"]))
    for key in SUMMARY_KEYS:
        print(f"{key}: {result[key]}")
    if result["video"] is not None:
        print(f"wrote {result['video']}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    parser = add_command(
        commands,
        "execute",
        "grasp an object with the TIAGo arm (mink IK, OMPL RRTConnect) and carry out an action",
        "graspsim execute --object coke_can --action clean --seed 0 --video out/clean.mp4 --json\n"
        "  graspsim execute --object coke_can --action clean --gripper robotiq_2f85 --json",
    )
    parser.add_argument("--object", required=True, help="object name (graspsim objects list)")
    parser.add_argument("--action", required=True, help="lift, clean, serve, pour, push or pull")
    parser.add_argument(
        "--model", metavar="MODEL_DIR", help="rank grasps with this trained model (graspsim "
        "train); without it, sampled grasps that physics confirms are used",
    )  # fmt: skip
    add_gripper_argument(parser)  # the hand on the TIAGo's wrist flange
    parser.add_argument("--seed", type=int, default=0, help="sampling and planning seed")
    parser.add_argument("--video", metavar="OUT.mp4", help="film the execution")
    parser.add_argument(
        "--object-yaw", type=finite_float, default=0.0, metavar="DEG",
        help="turn the object about the vertical at its spot (degrees, default 0)",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(run=cmd_execute)
