"""The views of a job (``views = K``): K RGB-D renders of each object where its labels are
simulated, the first from the TIAGo's head camera, the others seeded shell viewpoints
(:mod:`graspsim.views`).

Streams: shell camera k of an object draws from ``default_rng((seed, crc32(name), k, 0))`` and
its depth noise from ``(seed, crc32(name), k, 1)``, its lighting and colour randomisation
(``view_randomize``) from ``(seed, crc32(name), k, 2)``, so an object's views depend on the job seed
and its name alone, not on its place in the job or on the workers. Each object's views are
committed as one npz under ``<out>.parts/views/`` (atomically) before the merge, so an
interrupted run re-renders only the objects it had not finished.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config
from graspsim.errors import InputError
from graspsim.views.cameras import DEFAULT_IMAGE_SIZE, parse_image_size
from graspsim.views.noise import NOISE_MODELS
from graspsim.views.observe import make_camera, render_view, save_view, staging_shift
from graspsim.views.render import SEGMENT_IDS, ViewRenderer

MAX_VIEWS = 64  # a typo guard: each 640x480 view stores about 1 MB


@dataclass(frozen=True)
class ViewSettings:
    """How many views of each object, at which size, with which depth noise."""

    count: int = 0
    image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE
    depth_noise: str = "none"
    props: bool = True
    randomize: bool = False

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "count": self.count,
            "image_size": list(self.image_size),
            "depth_noise": self.depth_noise,
            "props": self.props,
        }
        if self.randomize:  # absent when off, as in a file made before it
            data["randomize"] = True
        return data

    @classmethod
    def from_settings(cls, settings: Any) -> ViewSettings:
        """From a job's keys ``views``, ``image_size`` ("WxH"), ``depth_noise``, ``view_props``,
        ``view_randomize``;
        :class:`InputError` for bad values."""
        count = settings.get("views", 0)
        if isinstance(count, bool) or not isinstance(count, int):
            raise InputError(f"views must be an integer, got {count!r}")
        if not 0 <= count <= MAX_VIEWS:
            raise InputError(f"views must be 0 to {MAX_VIEWS}, got {count}")
        size = settings.get("image_size", "x".join(map(str, DEFAULT_IMAGE_SIZE)))
        image_size = parse_image_size(str(size))
        noise = settings.get("depth_noise", "none")
        if noise not in NOISE_MODELS:
            raise InputError(f"unknown depth noise {noise!r}: one of {', '.join(NOISE_MODELS)}")
        props = settings.get("view_props", True)
        if not isinstance(props, bool):
            raise InputError(f"view_props must be true or false, got {props!r}")
        randomize = settings.get("view_randomize", False)
        if not isinstance(randomize, bool):
            raise InputError(f"view_randomize must be true or false, got {randomize!r}")
        return cls(count, image_size, noise, props, randomize)


def view_rng(seed: int, name: str, view: int, stream: int) -> np.random.Generator:
    return np.random.default_rng((seed, zlib.crc32(name.encode()), view, stream))


def render_object_views(
    record: ObjectRecord, config: Config, settings: ViewSettings, seed: int, world: Any = None
) -> dict[str, Any]:
    """The stacked views of ``record`` at rest in its trial world (built from ``config`` unless
    given): what :func:`graspsim.dataset.writer.write_dataset` stores under ``views/<i>``."""
    from graspsim.scene import TABLE_TOP_Z
    from graspsim.scene.hand_world import TrialWorld

    if world is None:
        world = TrialWorld.build(record, config)
    world.set_state(world.start_state)
    T_world_object = world.start_object_pose_world()
    names = ["head"] + ["shell"] * (settings.count - 1)
    views = []
    with ViewRenderer(world.model, *settings.image_size, object_name=record.name) as renderer:
        for k, name in enumerate(names):
            camera = make_camera(
                name, record, T_world_object, settings.image_size,
                view_rng(seed, record.name, k, 0), staging_shift(world),
            )  # fmt: skip
            views.append(
                render_view(
                    world,
                    renderer,
                    camera,
                    depth_noise=settings.depth_noise,
                    noise_rng=view_rng(seed, record.name, k, 1),
                    props=settings.props,
                    randomize=view_rng(seed, record.name, k, 2) if settings.randomize else None,
                )  # fmt: skip
            )
    return {
        "rgb": np.stack([v.rgb for v in views]),
        "depth": np.stack([v.depth for v in views]).astype(np.float32),
        "segmentation": np.stack([v.segmentation for v in views]).astype(np.int16),
        "intrinsics": np.stack([v.camera.intrinsics for v in views]),
        "T_world_camera": np.stack([v.camera.T_world_camera for v in views]),
        "T_world_object": T_world_object,
        "cameras": np.array(json.dumps(names)),
        "segmentation_ids": np.array(json.dumps(SEGMENT_IDS)),
        "table_height_m": np.float64(TABLE_TOP_Z),
        "depth_noise": np.array(settings.depth_noise),
    }


def commit_views(
    folder: Path,
    records: dict[str, ObjectRecord],
    objects: tuple[str, ...],
    configs: dict[str, Config],
    settings: ViewSettings,
    seed: int,
) -> list[tuple[int, Path]]:
    """Render and commit the views of every object not yet committed in ``folder``, each in the
    world of its config (``configs``: the job's, with the object's staging); returns
    ``(object index, npz)`` for them all, in the job's order."""
    folder.mkdir(parents=True, exist_ok=True)
    done = []
    for index, name in enumerate(objects):
        path = folder / f"{index:05d}.npz"
        if not path.is_file():
            save_view(path, render_object_views(records[name], configs[name], settings, seed))
        done.append((index, path))
    return done


__all__ = ["MAX_VIEWS", "ViewSettings", "commit_views", "render_object_views", "view_rng"]
