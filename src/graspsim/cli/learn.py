"""``graspsim train``, ``evaluate`` and ``label``: learning F(grasp, action, object) (issue 7)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspsim.cli.common import (
    add_command,
    add_gripper_argument,
    gripper_spec,
    positive_int,
    print_json,
    stderr_console,
)
from graspsim.cli.simulate import PERTURB_MAX

METRIC_COLUMNS = ("accuracy", "balanced_accuracy", "precision", "recall", "f1")


def _table(path: str, target: str = "nominal", features: str = "paper"):
    """The learning table of a dataset: (grasp, view, action) rows for the observed features,
    (grasp, action) rows for the others."""
    from graspsim import dataset
    from graspsim.learn.table import LabelledTable

    if features == "observed":
        return LabelledTable.from_dataset_views(dataset.open(path), target=target)
    contact = features == "contact"
    return LabelledTable.from_dataset(dataset.open(path), target=target, contact=contact)


def _print_scores(result: dict) -> None:
    """The nine and the votes, one line each; the chosen three marked with '*'."""
    header = f"{'':2}{'classifier':28}" + "".join(f"{m[:12]:>13}" for m in METRIC_COLUMNS)
    print(header)
    rows = [*result["models"].items(), ("vote", result["vote"]), ("soft_vote", result["soft_vote"])]
    for name, figures in rows:
        mark = "* " if name in result["selected"] else "  "
        print(mark + f"{name:28}" + "".join(f"{figures[m]:>13.4f}" for m in METRIC_COLUMNS))
    print("* chosen on the validation part; vote = at least 2 of the 3, soft_vote = mean P(valid)")


def _report_skipped(skipped: dict[str, str], verb: str) -> None:
    for action, why in skipped.items():
        sys.stderr.write(f"warning: {action} {verb}: its label has a single class ({why})\n")


def _held_out(args: argparse.Namespace) -> list[str] | None:
    """The groups of ``--hold-out`` (None: not given), refused with the random split."""
    from graspsim.errors import InputError

    if args.hold_out is None:
        return None
    if args.split == "random":
        raise InputError("--hold-out names objects, families or hands: add --split object, "
                         "family or gripper")  # fmt: skip
    names = [name.strip() for name in args.hold_out.split(",")]
    if not all(names):
        raise InputError("--hold-out has an empty name")
    return names


def _check_held_out(table, split: str, held_out: list[str] | None) -> None:
    """Each ``--hold-out`` group is in the data (named with what the data has, if not)."""
    from graspsim.errors import InputError
    from graspsim.learn.splits import GROUP_COLUMN, PLURAL

    if held_out is None:
        return
    column = GROUP_COLUMN[split]
    present = list(dict.fromkeys(table.rows[column]))
    missing = [name for name in held_out if name not in present]
    if missing:
        raise InputError(
            f"--hold-out {', '.join(missing)}: not in the data (its {PLURAL[column]}: "
            f"{', '.join(map(str, present))})"
        )


def cmd_train(args: argparse.Namespace) -> int:
    from graspsim.assets.grippers import DEFAULT_GRIPPER
    from graspsim.errors import InputError
    from graspsim.learn.persist import save_model
    from graspsim.learn.train import train

    out = Path(args.out)
    if out.exists() and not args.overwrite:  # refuse before minutes of training
        raise InputError(f"{out} exists (use --overwrite to replace it)")
    held_out = _held_out(args)
    console = stderr_console()
    with console.status(f"reading {args.data} and computing features"):
        table = _table(args.data, args.target, args.features)
    _check_held_out(table, args.split, held_out)
    with console.status(
        f"training nine classifiers ({args.features} features, {args.split} split, "
        f"{args.target} labels)"
    ):
        model, result = train(
            table, args.features, args.split, args.seed, test_groups=held_out,
            folds=args.validation_folds,
        )  # fmt: skip
    _report_skipped(result["skipped_actions"], "was left out of training")
    for warning in result["warnings"]:
        sys.stderr.write(f"warning: {warning}\n")
    save_model(model, out, overwrite=args.overwrite)
    if args.json:
        print_json(result)
        return 0
    print(f"{args.split} split, {args.features} features, {args.target} labels, test part:")
    _print_scores(result)
    hands = result["grippers"]
    if hands["trained"] != [DEFAULT_GRIPPER.name] or hands["test"] != hands["trained"]:
        print(f"trained on {', '.join(hands['trained'])}; tested on {', '.join(hands['test'])}")
    unweighted = result["weighting"].get("unweighted")
    if unweighted:
        print(f"weighted by label confidence; trained unweighted: {', '.join(unweighted)}")
    print(f"wrote {out}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from graspsim.errors import InputError
    from graspsim.learn.evaluate import plot_accuracy, plot_confusions
    from graspsim.learn.persist import check_rows, load_model

    model = load_model(Path(args.model))
    target = args.target or model.target  # a model is scored against the label it learnt
    with stderr_console().status(f"reading {args.data} and computing features"):
        try:
            table = _table(args.data, target, model.schema.id)
        except InputError as exc:
            if args.target is None and target == "robust" and "--perturb" in str(exc):
                raise InputError(
                    f"{exc}; or score it against nominal labels: --target nominal"
                ) from None
            raise
    rows, not_trained = check_rows(model, table.rows)
    if not_trained:
        sys.stderr.write(
            f"warning: not evaluated (the model lacks them): {', '.join(not_trained)}\n"
        )
    result = {
        "features": model.schema.id,
        "model_target": model.target,
        "target": target,
        "dataset_sha256": table.sha256,
        "training_data": table.sha256 == model.card["dataset"]["sha256"],
        **model.evaluate(rows),
        "not_evaluated": not_trained,
    }
    if args.plots:
        plots, name = Path(args.plots), Path(args.data).name
        bars = plot_accuracy(result, plots / "accuracy.png", f"{name}: {model.schema.id} features")
        matrices = plot_confusions(result, plots / "confusion.png", f"{name}: the three, the vote")
        result["plots"] = [str(bars), str(matrices)]
    if args.json:
        print_json(result)
        return 0
    if result["training_data"]:
        print("note: this is the model's training data (its test part is in the model card)")
    print(f"a model of {model.target} labels, scored against {target} labels:")
    _print_scores(result)
    for path in result.get("plots", []):
        print(f"wrote {path}")
    return 0


def _label_perturbation(args: argparse.Namespace):
    """The perturbed worlds of ``label --verify --perturb K`` (None without ``--perturb``),
    checked as ``trial --perturb`` checks them."""
    from graspsim.cli.simulate import perturbation_config
    from graspsim.errors import InputError

    if args.perturb is None:
        return None
    if not args.verify:
        raise InputError("--perturb rates the verified picks: add --verify")
    return perturbation_config(args.perturb, args.perturb_seed, args.perturb_max).perturbation


def _check_hand(model, gripper, strict: bool) -> None:
    """Warn of a hand the model never saw (refuse it with ``--strict``)."""
    from graspsim.errors import InputError
    from graspsim.learn.apply import unseen_hand
    from graspsim.learn.features import HandFigures

    unseen = unseen_hand(model, HandFigures.of_spec(gripper))
    if unseen is not None:
        if strict:
            raise InputError(f"{unseen} (--strict)")
        sys.stderr.write(f"warning: {unseen}\n")


def _label_observation(args: argparse.Namespace, perturbation, gripper) -> int:
    """``label --observation``: grasps of an object known only by one depth view."""
    from graspsim.assets.objects import get_object
    from graspsim.errors import InputError
    from graspsim.learn.apply import rank_observed_grasps
    from graspsim.learn.persist import load_model
    from graspsim.views.observation import load_observation

    if args.verify and args.object is None:
        raise InputError("--verify on a view needs --object NAME: the true object physics grasps")
    if args.plot is not None and not Path(args.plot).parent.is_dir():
        raise InputError(f"cannot write {args.plot}: no folder {Path(args.plot).parent}")
    if args.object is not None and not args.verify:
        raise InputError("--object with --observation names the true object for --verify: add "
                         "--verify, or leave --object out")  # fmt: skip
    observation = load_observation(args.observation)
    record = get_object(args.object) if args.object is not None else None
    model = load_model(Path(args.model))
    _check_hand(model, gripper, args.strict)
    with stderr_console().status(f"sampling and classifying {args.n} grasps on the view") as status:
        on_verified = lambda i: status.update(f"physics on grasp {i} of {args.top}")  # noqa: E731
        result = rank_observed_grasps(
            model, observation, args.action, n=args.n, top=args.top, seed=args.seed,
            gripper=gripper, verify_record=record, on_verified=on_verified,
            perturbation=perturbation,
        )  # fmt: skip
    if args.plot:
        from graspsim.dataset.sheet import draw_view_picks
        from graspsim.views.observe import load_view

        name = result["object"] or Path(args.observation).name
        checked = "" if result["verified"] is None else (
            f"; physics confirms {result['verified']['confirmed']} of "
            f"{result['verified']['checked']}"
        )  # fmt: skip
        result["plot"] = str(draw_view_picks(
            load_view(args.observation), result["grasps"], gripper, args.plot,
            f"{name}, {args.action}: the vote's best {len(result['grasps'])} of "
            f"{result['sampled']} candidates on one view{checked}",
        ))  # fmt: skip
    if args.json:
        print_json(result)
        return 0
    name = result["object"] or Path(args.observation).name
    _print_ranking(
        f"{name} (one view), {args.action}: {result['feasible']} of {result['sampled']} "
        f"candidates feasible", result, "pose_world", "world pose",
    )  # fmt: skip
    if "plot" in result:
        print(f"wrote {result['plot']}")
    return 0


def _print_ranking(header: str, result: dict, pose_key: str, pose_label: str) -> None:
    """The picks of ``label``, each with its physics verdict when verified, and the counts."""
    from graspsim.cli.simulate import robust_text

    if result.get("decided"):
        print(f"{header}: physics labels every grasp {result['decided']}, none is offered")
        return
    print(f"{header} (the vote: at least 2 of 3); the best {len(result['grasps'])}:")
    for grasp in result["grasps"]:
        pose = " ".join(f"{v:.4f}" for v in grasp[pose_key])
        physics = grasp.get("physics")
        verdict = "" if physics is None else f"  physics: {physics['reason']}"
        if physics is not None and "robust" in physics:
            verdict += " · " + robust_text(physics["robust"])
        print(f"  score {grasp['score']:.3f}  {pose_label} {pose}{verdict}")
    if result["verified"] is None:
        return
    v = result["verified"]
    print(f"physics confirms {v['confirmed']} of {v['checked']}")
    if "robust" in v:
        r = v["robust"]
        mean = "–" if r["mean_rate"] is None else f"{r['mean_rate']:.2f}"
        worlds = f"up to {r['trials']}" if r["adaptive"] else str(r["trials"])
        print(
            f"robustly valid (rate >= {r['valid_threshold']:g} over {worlds} perturbed "
            f"worlds): {r['robust_valid']} of {v['checked']}, mean rate {mean}"
        )


def cmd_label(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.errors import InputError
    from graspsim.learn.apply import check_applicable, rank_grasps
    from graspsim.learn.persist import load_model
    from graspsim.sim.actions import check_action

    check_action(args.action)
    perturbation = _label_perturbation(args)  # refused before loading or sampling anything
    gripper = gripper_spec(args.gripper)
    if args.observation is not None:
        return _label_observation(args, perturbation, gripper)
    if args.object is None:
        raise InputError("name the object (--object NAME), or give a view of it (--observation "
                         "view.npz)")  # fmt: skip
    if args.plot is not None:
        raise InputError("--plot draws the picks on a view: it needs --observation view.npz")
    model = load_model(Path(args.model))
    record = get_object(args.object)
    check_applicable(model, record, args.action)
    _check_hand(model, gripper, args.strict)
    console = stderr_console()
    with console.status(f"sampling and classifying {args.n} grasps of {record.name}") as status:
        on_verified = lambda i: status.update(f"physics on grasp {i} of {args.top}")  # noqa: E731
        result = rank_grasps(
            model, record, args.action, n=args.n, top=args.top, seed=args.seed,
            verify=args.verify, on_verified=on_verified, perturbation=perturbation,
            gripper=gripper,
        )  # fmt: skip
    if args.json:
        print_json(result)
        return 0
    _print_ranking(
        f"{record.name}, {args.action}: {result['feasible']} of {result['sampled']} sampled "
        "grasps feasible", result, "pose", "pose",
    )  # fmt: skip
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    train = add_command(
        commands, "train", "train F(grasp, action, object): nine classifiers and their vote",
        "graspsim train data.h5 --out model --split gripper --hold-out panda --features geometric",
    )  # fmt: skip
    train.add_argument("data", help="a dataset from `graspsim generate`")
    train.add_argument("--out", required=True, metavar="MODEL_DIR")
    train.add_argument(
        "--split", choices=["random", "object", "family", "gripper"], default="random",
        help="random: 80/20 of grasps (the paper's); object, family: held out whole; gripper: "
        "one hand held out (a file of `generate --gripper tiago,panda`)",
    )  # fmt: skip
    train.add_argument(
        "--hold-out", metavar="NAMES", default=None,
        help="with --split object, family or gripper: these groups (a comma list) are the test "
        "part instead of drawn ones, e.g. --split gripper --hold-out panda",
    )  # fmt: skip
    train.add_argument(
        "--features", choices=["paper", "geometric", "contact", "observed"], default="paper",
        help="paper: pose + label-encoded object and action; geometric: the object's shape and "
        "the hand's figures, transfers to objects and hands never seen; contact: geometric and "
        "what the mesh shows where the pads meet it (normals, thickness, curvature, the tips' "
        "height, the palm against the mouth); observed: only what one "
        "depth view shows, a row per (grasp, view) of a file made with --views K (for "
        "`label --observation`)",
    )  # fmt: skip
    train.add_argument(
        "--target", choices=["nominal", "robust"], default="nominal",
        help="nominal: the physics label; robust: success rate over the perturbed worlds of "
        "`generate --perturb K` >= the threshold, rows weighted by how sure that label is",
    )  # fmt: skip
    train.add_argument(
        "--validation-folds", type=positive_int, default=1, metavar="K",
        help="choose the three on K folds of the training groups (objects, families, hands or "
        "grasps), each validated once, instead of one drawn validation part (default 1, the "
        "paper's); K > 1 chooses more steadily under the object and family splits",
    )  # fmt: skip
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--overwrite", action="store_true", help="replace an existing MODEL_DIR")
    train.add_argument("--json", action="store_true")
    train.set_defaults(run=cmd_train)

    evaluate = add_command(
        commands, "evaluate", "score a trained model's nine classifiers and votes on a dataset",
        "graspsim evaluate model other.h5 --plots figures/ --json",
    )  # fmt: skip
    evaluate.add_argument("model", metavar="MODEL_DIR")
    evaluate.add_argument("data", help="a dataset from `graspsim generate`")
    evaluate.add_argument("--plots", metavar="DIR", help="write accuracy.png and confusion.png")
    evaluate.add_argument(
        "--target", choices=["nominal", "robust"], default=None,
        help="score against these labels (default: those the model learnt)",
    )  # fmt: skip
    evaluate.add_argument("--json", action="store_true")
    evaluate.set_defaults(run=cmd_evaluate)

    label = add_command(
        commands, "label", "rank sampled grasps of an object for an action by the vote",
        "graspsim label model --object mug_classic --action pour -n 200 --top 10 --verify "
        "--perturb 8 --json\n  graspsim label observed_model --observation view.npz --action pour "
        "--verify --object mug_classic",
    )  # fmt: skip
    label.add_argument("model", metavar="MODEL_DIR")
    label.add_argument(
        "--object", default=None,
        help="a built-in or imported object; with --observation, the true object for --verify",
    )  # fmt: skip
    label.add_argument(
        "--observation", metavar="VIEW.npz", default=None,
        help="an object known only by one depth view (`graspsim observe`, or an npz with depth, "
        "mask or segmentation, intrinsics, T_world_camera, table_height_m): a model of "
        "--features observed ranks grasps sampled on it; poses in the world and camera frames",
    )  # fmt: skip
    label.add_argument("--action", required=True, help="lift, clean, serve, pour, push or pull")
    label.add_argument("-n", type=positive_int, default=200, help="grasps to sample")
    label.add_argument("--top", type=positive_int, default=10, help="how many to return")
    label.add_argument("--seed", type=int, default=0)
    label.add_argument(
        "--verify", action="store_true", help="simulate the top K and count confirmations"
    )
    label.add_argument(
        "--perturb", type=int, default=None, metavar="K",
        help="with --verify: also each pick's robust success rate over K perturbed worlds "
        "(as `trial --perturb K`)",
    )  # fmt: skip
    label.add_argument(
        "--perturb-seed", type=int, default=0, metavar="S", help="world k from (S, k); 0"
    )
    label.add_argument(
        "--perturb-max", type=positive_int, default=PERTURB_MAX, metavar="N",
        help=f"refuse --perturb above N (default {PERTURB_MAX})",
    )  # fmt: skip
    label.add_argument(
        "--plot", metavar="PICKS.png", default=None,
        help="with --observation: the picks drawn on the view (green/red: physics' verdict)",
    )  # fmt: skip
    add_gripper_argument(label)
    label.add_argument(
        "--strict", action="store_true",
        help="refuse a hand the model was never trained on (default: a warning)",
    )  # fmt: skip
    label.add_argument("--json", action="store_true")
    label.set_defaults(run=cmd_label)
