"""``graspsim grasps sample`` and ``graspsim trial``: grasp candidates and one simulated grasp."""

from __future__ import annotations

import argparse
import sys

from graspsim.cli.common import (
    Parser,
    add_command,
    add_gripper_argument,
    add_staging_arguments,
    finite_float,
    gripper_spec,
    positive_int,
    print_json,
    staging_config,
    stderr_console,
)


def cmd_grasps_sample(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.sampling import sample_grasps
    from graspsim.sampling.staging import resolve_staging

    gripper = gripper_spec(args.gripper)
    record = get_object(args.object)
    with stderr_console().status(f"sampling {args.n} {args.sampler} grasps of {record.name}"):
        config = resolve_staging(record, staging_config(args), (gripper,))
        grasps = sample_grasps(
            record, args.n, seed=args.seed, sampler=args.sampler, gripper=gripper, config=config
        )
    if config.staging.spot == "edge":
        sys.stderr.write(
            f"staged at the table's edge, {config.staging.overhang_m:g} m overhanging: the "
            "grasps are those clear of the table there\n"
        )
    if len(grasps) < args.n:
        sys.stderr.write(
            f"warning: only {len(grasps)} of {args.n} collision-free grasps of {record.name}\n"
        )
    if args.output:
        grasps.save_npz(args.output)
    if args.json or not args.output:
        print_json(grasps.to_json())
    else:
        print(f"wrote {len(grasps)} grasps to {args.output}")
    return 0


# The most perturbed worlds a trial runs unless --perturb-max raises it: 64 lifts and actions
# take minutes per grasp.
PERTURB_MAX = 64


def perturbation_config(trials: int | None, seed: int, most: int, full: bool = False):
    """The default :class:`~graspsim.config.Config` with ``trials`` perturbed worlds of ``seed``
    (``None``: none; ``full``: every action in all of them, not adaptive); a count below 1 or
    above ``most`` is refused."""
    from dataclasses import replace

    from graspsim.config import DEFAULT
    from graspsim.errors import InputError

    if trials is None:
        return DEFAULT
    if trials < 1:
        raise InputError(f"--perturb must be at least 1, got {trials}")
    if trials > most:
        raise InputError(
            f"--perturb {trials} is more than {most} perturbed worlds a grasp; "
            "raise the limit with --perturb-max N"
        )
    if seed < 0:
        raise InputError(f"--perturb-seed must be >= 0, got {seed}")
    perturbation = replace(DEFAULT.perturbation, trials=trials, seed=seed, adaptive=not full)
    return replace(DEFAULT, perturbation=perturbation)


def robust_text(robust: dict) -> str:
    """``robust 7/8 = 0.88 [0.53, 0.98] valid``."""
    lo, hi = robust["interval"]
    verdict = "valid" if robust["valid"] else "invalid"
    return (
        f"robust {robust['successes']}/{robust['trials']} = {robust['rate']:.2f} "
        f"[{lo:.2f}, {hi:.2f}] {verdict}"
    )


def cmd_trial(args: argparse.Namespace) -> int:
    from graspsim.errors import InputError
    from graspsim.sim.label import label_grasp

    if args.perturb_full and args.perturb is None:
        raise InputError("--perturb-full needs --perturb K")
    config = perturbation_config(
        args.perturb, args.perturb_seed, args.perturb_max, args.perturb_full
    )
    config = staging_config(args, config)
    gripper = gripper_spec(args.gripper)
    result = label_grasp(
        args.object, args.pose, args.action, video=args.video, config=config, gripper=gripper
    )
    if args.json:
        print_json(result)
        return 0
    for action, outcome in result["results"].items():
        state = "valid" if outcome["valid"] else "invalid"
        line = f"{action}: {state} ({outcome['reason']})"
        if "robust" in outcome:
            line += " · " + robust_text(outcome["robust"])
        print(line)
    if result["staging"]["spot"] == "edge":
        print(f"(staged at the table's edge, {result['staging']['overhang_m']:g} m overhanging)")
    if args.video:
        print(f"wrote {args.video}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    grasps = add_command(
        commands, "grasps", "grasp candidates for the parallel gripper",
        "graspsim grasps sample coke_can -n 20 -o grasps.npz",
    )  # fmt: skip
    grasp_verbs = grasps.add_subparsers(dest="verb", required=True, parser_class=Parser)
    sample = add_command(
        grasp_verbs, "sample", "sample collision-free grasps of an object",
        "graspsim grasps sample mug_classic -n 50 --sampler antipodal -o mug_grasps.npz",
    )  # fmt: skip
    sample.add_argument("object")
    sample.add_argument("-n", type=positive_int, default=20)
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--sampler", choices=["antipodal", "uniform"], default="antipodal")
    sample.add_argument("-o", "--output", default=None, help="write grasps.npz")
    add_gripper_argument(sample)
    add_staging_arguments(sample)
    sample.add_argument("--json", action="store_true")
    sample.set_defaults(run=cmd_grasps_sample)

    trial = add_command(
        commands, "trial", "simulate one grasp and label it for lift and the actions",
        "graspsim trial coke_can --pose 0 0 0.06 0.5 0.5 0.5 0.5 --action pour --video pour.mp4",
    )  # fmt: skip
    trial.add_argument("object")
    trial.add_argument(
        "--pose", nargs=7, type=finite_float, required=True,
        metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"), help="grasp in the object frame",
    )  # fmt: skip
    trial.add_argument(
        "--action", default="lift",
        help="lift, clean, serve, pour, push, pull, a comma list, or all (the five)",
    )  # fmt: skip
    trial.add_argument("--video", default=None, help="write the rollout to this mp4")
    trial.add_argument(
        "--perturb", type=int, default=None, metavar="K",
        help="also label the grasp in K perturbed worlds (pose noise, friction, mass, finger "
        "force, contents: graspsim.config.PerturbationConfig) and report each action's robust "
        "success rate; the nominal label stays the label",
    )  # fmt: skip
    trial.add_argument(
        "--perturb-seed", type=int, default=0, metavar="S",
        help="world k is drawn from (S, k) alone (default 0)",
    )  # fmt: skip
    trial.add_argument(
        "--perturb-max", type=positive_int, default=PERTURB_MAX, metavar="N",
        help=f"refuse --perturb above N (default {PERTURB_MAX})",
    )  # fmt: skip
    trial.add_argument(
        "--perturb-full", action="store_true",
        help="every action in all K worlds (default: each stops once its robust verdict is "
        "decided); with --video, films them all, a borderline grasp's picture",
    )  # fmt: skip
    add_gripper_argument(trial)
    add_staging_arguments(trial)
    trial.add_argument("--json", action="store_true")
    trial.set_defaults(run=cmd_trial)
