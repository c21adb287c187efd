"""One view of an object where its labels are simulated (``graspsim observe``), and its npz.

The scene is the trials' own: :class:`~graspsim.scene.hand_world.TrialWorld` (the kitchen
table, the bin and the target glass; its floating gripper, parked 1.25 m above the table, is
hidden) with the object settled at rest, so ``T_world_object`` is the pose its grasps were
labelled at. Randomness: the shell camera draws from ``default_rng((seed, 0))``, the depth noise
from ``default_rng((seed, 1))``, the lighting and colour randomisation (``randomize``) from
``default_rng((seed, 2))``.

The npz (written atomically: a temporary file beside it, then a rename) holds ``rgb`` (H, W, 3)
uint8, ``depth`` (H, W) float32 metres along the optical axis (0: nothing seen),
``segmentation`` (H, W) int16, ``segmentation_ids`` (JSON of the class ids), ``intrinsics``
(3, 3), ``T_world_camera`` (4, 4, OpenCV axes), ``T_world_object`` (4, 4), ``table_height_m``
and ``meta`` (JSON: object, camera, seed, depth noise, props, randomize, image size, field of view).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.scene import TABLE_TOP_Z
from graspsim.views.cameras import (
    CAMERA_NAMES,
    DEFAULT_IMAGE_SIZE,
    Camera,
    field_of_view_deg,
    head_camera,
    shell_camera,
)
from graspsim.views.noise import apply_depth_noise, noise_model
from graspsim.views.render import SEGMENT_IDS, View, ViewRenderer

CAMERA_STREAM, NOISE_STREAM, LOOKS_STREAM = 0, 1, 2


def object_centre_world(record: ObjectRecord, T_world_object: np.ndarray) -> np.ndarray:
    """The centre of the object's bounding box, in the world (what cameras look at)."""
    lower, upper = np.asarray(record.mesh.bounds, dtype=float)
    return T_world_object[:3, :3] @ ((lower + upper) / 2) + T_world_object[:3, 3]


def make_camera(
    name: str,
    record: ObjectRecord,
    T_world_object: np.ndarray,
    size: tuple[int, int],
    rng: np.random.Generator,
    staging_shift_m: np.ndarray | None = None,
) -> Camera:
    """The ``head`` or a ``shell`` camera looking at ``record`` posed at ``T_world_object``.

    ``staging_shift_m``: how far the object's staging moved it from the table's centre (world).
    The robot stands back by as much, so that it sees an object at the table's edge as it sees
    one at the centre: from where it stands at the table its head would have to look straight
    down at the near edge, past its 60 degree tilt."""
    centre = object_centre_world(record, T_world_object)
    if name == "head":
        return head_camera(centre, *size, base_shift_m=staging_shift_m)
    if name == "shell":
        return shell_camera(rng, centre, np.asarray(record.extents_m), *size)
    raise InputError(f"unknown camera {name!r}: one of {', '.join(CAMERA_NAMES)}")


def staging_shift(world: Any) -> np.ndarray:
    """How far ``world``'s staging stood its object from the table's centre (world, exactly 0
    at the centre)."""
    from graspsim.scene import OBJECT_SPOT

    return np.asarray(world.spawn_position, dtype=float) - OBJECT_SPOT


def render_view(
    world: Any,
    renderer: ViewRenderer,
    camera: Camera,
    *,
    depth_noise: str = "none",
    noise_rng: np.random.Generator | None = None,
    props: bool = True,
    randomize: np.random.Generator | None = None,
) -> View:
    """Render ``world`` (a :class:`TrialWorld`, in the state to be seen) from ``camera``,
    depth noise applied when asked, lights and colours jittered from ``randomize`` if given."""
    model = noise_model(depth_noise)
    view = renderer.render(world.data, camera, props=props, randomize=randomize)
    if model is not None:
        rng = noise_rng if noise_rng is not None else np.random.default_rng()
        view.depth = apply_depth_noise(view.depth, camera.intrinsics, rng, model)
    return view


def observe(
    record: ObjectRecord,
    *,
    camera: str = "head",
    seed: int = 0,
    depth_noise: str = "none",
    image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE,
    props: bool = True,
    randomize: bool = False,
    config: Config = DEFAULT,
) -> dict[str, Any]:
    """One view of ``record`` at rest on the trial table, as the arrays of the npz."""
    from graspsim.scene.hand_world import TrialWorld

    if camera not in CAMERA_NAMES:
        raise InputError(f"unknown camera {camera!r}: one of {', '.join(CAMERA_NAMES)}")
    noise_model(depth_noise)  # refuse a bad name before the world is built
    world = TrialWorld.build(record, config)
    world.set_state(world.start_state)
    T_world_object = world.start_object_pose_world()
    cam = make_camera(
        camera, record, T_world_object, image_size, np.random.default_rng((seed, CAMERA_STREAM)),
        staging_shift(world),
    )  # fmt: skip
    with ViewRenderer(world.model, *image_size, object_name=record.name) as renderer:
        view = render_view(
            world, renderer, cam, depth_noise=depth_noise,
            noise_rng=np.random.default_rng((seed, NOISE_STREAM)), props=props,
            randomize=np.random.default_rng((seed, LOOKS_STREAM)) if randomize else None,
        )  # fmt: skip
    fov = field_of_view_deg(cam.intrinsics, *image_size)
    meta = {
        "object": record.name,
        "camera": camera,
        "seed": seed,
        "depth_noise": depth_noise,
        "props": props,
        "randomize": randomize,
        "image_size": list(image_size),
        "fov_deg": [round(fov[0], 3), round(fov[1], 3)],
    }
    return view_arrays(view, T_world_object, meta)


def view_arrays(view: View, T_world_object: np.ndarray, meta: dict) -> dict[str, Any]:
    """A :class:`View` as the npz's arrays (module docstring)."""
    return {
        "rgb": view.rgb,
        "depth": view.depth.astype(np.float32),
        "segmentation": view.segmentation.astype(np.int16),
        "segmentation_ids": np.array(json.dumps(SEGMENT_IDS)),
        "intrinsics": np.asarray(view.camera.intrinsics, dtype=np.float64),
        "T_world_camera": np.asarray(view.camera.T_world_camera, dtype=np.float64),
        "T_world_object": np.asarray(T_world_object, dtype=np.float64),
        "table_height_m": np.float64(TABLE_TOP_Z),
        "meta": np.array(json.dumps(meta)),
    }


def save_view(path: str | Path, arrays: dict[str, Any]) -> Path:
    """Write ``arrays`` to ``path`` as a compressed npz, atomically (temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as stream:  # a file object: savez would append ".npz" to a name
            np.savez_compressed(stream, **arrays)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def load_view(path: str | Path) -> dict[str, Any]:
    """The arrays of a view npz (no pickles: every entry is a plain array)."""
    with np.load(path, allow_pickle=False) as stored:
        return {key: stored[key] for key in stored.files}


__all__ = [
    "load_view",
    "make_camera",
    "object_centre_world",
    "observe",
    "render_view",
    "save_view",
    "view_arrays",
]
