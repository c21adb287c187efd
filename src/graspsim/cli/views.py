"""``graspsim observe``: one RGB-D view of an object, the way the robot would see it;
``graspsim views``: a contact sheet of a dataset's views with its grasps drawn on them."""

from __future__ import annotations

import argparse
from pathlib import Path

from graspsim.cli.common import (
    add_command,
    add_staging_arguments,
    gripper_spec,
    staging_config,
    stderr_console,
)


def cmd_observe(args: argparse.Namespace) -> int:
    from graspsim.assets.objects import get_object
    from graspsim.errors import InputError
    from graspsim.sampling.staging import resolve_staging
    from graspsim.views.cameras import CAMERA_NAMES, parse_image_size
    from graspsim.views.noise import noise_model
    from graspsim.views.observe import observe, save_view

    # Every check before any work: bad input writes nothing.
    size = parse_image_size(args.image_size)
    if args.camera not in CAMERA_NAMES:
        raise InputError(f"unknown camera {args.camera!r}: one of {', '.join(CAMERA_NAMES)}")
    noise_model(args.depth_noise)
    if args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}")
    output = Path(args.output)
    if output.is_dir():
        raise InputError(f"{output}: is a folder, give a file name (view.npz)")
    record = get_object(args.object)
    label = f"rendering {record.name} from the {args.camera} camera at {size[0]}x{size[1]}"
    with stderr_console().status(label):
        # Where generate stands it (auto: a plate at the table's edge), or as asked.
        config = resolve_staging(record, staging_config(args), (gripper_spec(None),))
        arrays = observe(
            record, camera=args.camera, seed=args.seed, depth_noise=args.depth_noise,
            image_size=size, props=not args.no_props, randomize=args.randomize, config=config,
        )  # fmt: skip
        try:
            save_view(output, arrays)
        except OSError as exc:
            raise InputError(f"cannot write {output}: {exc.strerror or exc}") from None
    seen = int((arrays["segmentation"] == 1).sum())
    print(f"wrote {output}: {args.camera} view of {record.name}, {seen} object pixels")
    return 0


def cmd_views(args: argparse.Namespace) -> int:
    from graspsim.dataset import open as open_dataset
    from graspsim.dataset.sheet import draw_sheet

    dataset = open_dataset(args.dataset)
    key = args.object
    if key not in dataset.object_names and key.isdigit():
        key = int(key)  # an index
    with stderr_console().status(f"drawing the views of {args.object}"):
        drawn = draw_sheet(
            dataset, key, args.output, action=args.action, top=args.top, dpi=args.dpi
        )
    width, height = drawn["size_px"]
    print(
        f"wrote {drawn['out']}: {drawn['views']} view{'s' * (drawn['views'] != 1)} of "
        f"{drawn['object']} ({width}x{height} px), {drawn['action']}: valid "
        f"{', '.join(map(str, drawn['valid'])) or 'none'}; invalid "
        f"{', '.join(map(str, drawn['invalid'])) or 'none'}"
    )
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    observe = add_command(
        commands, "observe",
        "render one RGB-D view of an object standing where its labels are simulated",
        "graspsim observe coke_can --camera head --depth-noise default -o view.npz",
    )  # fmt: skip
    observe.add_argument("object")
    observe.add_argument(
        "--camera", default="head",
        help="head: the TIAGo's head RGB-D camera at the table (default); shell: a seeded "
        "viewpoint 0.4 to 1.2 m away, 20 to 80 deg up, looking at the object",
    )  # fmt: skip
    observe.add_argument("--seed", type=int, default=0, help="the shell camera's and the noise's")
    observe.add_argument(
        "--depth-noise", default="none",
        help="none (default) or default: Nguyen et al. 2012's Kinect axial + lateral noise with "
        "dropout at depth edges (docs/views.md)",
    )  # fmt: skip
    observe.add_argument(
        "--image-size", default="640x480", metavar="WxH",
        help="default 640x480 (the sensor's; the vertical field of view stays 45 deg)",
    )  # fmt: skip
    observe.add_argument("--no-props", action="store_true", help="hide the bin and the glass")
    observe.add_argument(
        "--randomize", action="store_true",
        help="jitter the lights and colours of the RGB (seeded; depth and segmentation alike)",
    )  # fmt: skip
    add_staging_arguments(observe)
    observe.add_argument("-o", "--output", required=True, help="the view .npz to write")
    observe.set_defaults(run=cmd_observe)

    views = add_command(
        commands, "views",
        "draw a contact sheet of a dataset's views of an object: RGB with the best valid and "
        "invalid grasps as gripper outlines, depth, segmentation",
        "graspsim views data.h5 --object mug_classic --action pour -o sheet.png",
    )  # fmt: skip
    views.add_argument("dataset", metavar="data.h5", help="a dataset made with generate --views K")
    views.add_argument("--object", required=True, help="the object's name (or index)")
    views.add_argument("--action", default="lift", help="whose labels pick the grasps (lift)")
    views.add_argument("--top", type=int, default=3, help="grasps of each kind drawn (3)")
    views.add_argument("--dpi", type=int, default=90, help="the PNG's resolution (90)")
    views.add_argument("-o", "--output", required=True, help="the PNG to write")
    views.set_defaults(run=cmd_views)
