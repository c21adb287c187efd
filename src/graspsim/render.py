"""Off-screen rendering: object previews now, rollout videos beside the simulation.

MuJoCo renders through EGL on the CPU here (set ``MUJOCO_GL=egl``; :mod:`graspsim` does so when
no display is present). Pictures a person looks at are composed with matplotlib.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.scene import COLLISION_GROUP, VISUAL_GROUP, compile_model, object_model


def orbit_camera(
    center: np.ndarray, extent: float, azimuth: float = 135.0, elevation: float = -25.0
):
    """A free camera looking at ``center`` from far enough to frame ``extent`` metres."""
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = center
    camera.distance = 2.4 * extent
    camera.azimuth = azimuth
    camera.elevation = elevation
    return camera


def render_image(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: mujoco.MjvCamera | str | int,
    *,
    width: int = 480,
    height: int = 480,
    groups: tuple[int, ...] = (0, 1, VISUAL_GROUP),
    renderer: mujoco.Renderer | None = None,
) -> np.ndarray:
    """One RGB frame (height x width x 3, uint8) showing only the given geom groups."""
    option = mujoco.MjvOption()
    option.geomgroup[:] = 0
    for group in groups:
        option.geomgroup[group] = 1
    own = renderer is None
    renderer = renderer or mujoco.Renderer(model, height, width)
    try:
        renderer.update_scene(data, camera=camera, scene_option=option)
        return renderer.render().copy()
    finally:
        if own:
            renderer.close()


def preview_model(record: ObjectRecord, config: Config = DEFAULT) -> mujoco.MjModel:
    """The object alone on a floor, lit, under a sky: the model previews are rendered from."""
    root = object_model(record, config)
    root.asset.add(
        "texture", name="sky", type="skybox", builtin="gradient", rgb1=[0.93, 0.94, 0.97],
        rgb2=[0.62, 0.68, 0.78], width=64, height=64,
    )  # fmt: skip
    root.worldbody.add("light", pos=[0.5, -0.5, 1.5], dir=[-0.3, 0.3, -1], diffuse=[0.6] * 3)
    root.worldbody.add("geom", type="plane", size=[2, 2, 0.01], rgba=[0.85, 0.85, 0.85, 1], group=0)
    root.visual.headlight.set_attributes(ambient=[0.4] * 3, diffuse=[0.5] * 3)
    return compile_model(root)


def pyplot():
    """matplotlib's pyplot on the headless Agg backend (imported late: plots are optional)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(figure, path: str | Path) -> Path:
    """Lay out ``figure``, write it to ``path`` (creating the folder) and close it."""
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    pyplot().close(figure)
    return path


def object_preview(record: ObjectRecord, out_path: str | Path, config: Config = DEFAULT) -> Path:
    """Save a PNG of the object's visual mesh beside its CoACD hulls (one colour per hull)."""
    plt = pyplot()
    model = preview_model(record, config)
    rng = np.random.default_rng(0)
    for geom in range(model.ngeom):
        if model.geom_group[geom] == COLLISION_GROUP:
            model.geom_rgba[geom] = [*rng.uniform(0.25, 0.95, 3), 1.0]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    extents = np.asarray(record.extents_m)
    camera = orbit_camera(np.array([0.0, 0.0, extents[2] / 2]), float(extents.max()))
    with mujoco.Renderer(model, 480, 480) as renderer:
        looks = render_image(model, data, camera, groups=(0, VISUAL_GROUP), renderer=renderer)
        hulls = render_image(model, data, camera, groups=(0, COLLISION_GROUP), renderer=renderer)

    figure, axes = plt.subplots(1, 2, figsize=(8, 4.4), dpi=100)
    for axis, image, title in [
        (axes[0], looks, "visual mesh"),
        (axes[1], hulls, f"{record.n_hulls} CoACD hulls (collision)"),
    ]:
        axis.imshow(image)
        axis.set_title(title, fontsize=10)
        axis.axis("off")
    ex, ey, ez = (1000 * v for v in record.extents_m)
    figure.suptitle(
        f"{record.name} ({record.family}, {record.source}): {ex:.0f} x {ey:.0f} x {ez:.0f} mm, "
        f"{1000 * record.mass_kg:.0f} g",
        fontsize=11,
    )
    return save_figure(figure, out_path)


class VideoRecorder:
    """Collects frames of a running simulation at ``fps`` and writes an H.264 mp4.

    Pass :meth:`on_tick` as a trial's tick callback: it renders every ``period`` ticks so that
    the video plays in real time.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        tick_s: float,
        camera: mujoco.MjvCamera | str,
        *,
        fps: float = 30.0,
        width: int = 640,
        height: int = 480,
        groups: tuple[int, ...] = (0, 1, VISUAL_GROUP),
        shadows: bool = True,
    ) -> None:
        self.model = model
        self.size = (height, width)
        self.shadows = shadows
        # One renderer per model: a fast-fidelity world moves between two models of one scene.
        self._renderers: dict[int, mujoco.Renderer] = {}
        self.renderer = self._renderer_for(model)
        self.camera = camera
        self.groups = groups
        self.period = max(1, round(1.0 / (fps * tick_s)))
        self.fps = 1.0 / (self.period * tick_s)
        self.frames: list[np.ndarray] = []
        self.captions: list[tuple[int, str]] = []  # (first frame, text) to stamp on the video
        self._ticks = 0

    def _renderer_for(self, model: mujoco.MjModel) -> mujoco.Renderer:
        if id(model) not in self._renderers:
            renderer = mujoco.Renderer(model, *self.size)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
            self._renderers[id(model)] = renderer
        return self._renderers[id(model)]

    def capture(self, data: mujoco.MjData, model: mujoco.MjModel | None = None) -> None:
        """Render ``data`` (of ``model``, by default the recorder's) as the next frame."""
        model = model or self.model
        renderer = self._renderer_for(model)
        self.frames.append(
            render_image(model, data, self.camera, groups=self.groups, renderer=renderer)
        )

    def on_tick(self, data: mujoco.MjData, model: mujoco.MjModel | None = None) -> None:
        if self._ticks % self.period == 0:
            self.capture(data, model)
        self._ticks += 1

    def caption(self, first_frame: int, text: str) -> None:
        """Stamp ``text`` on the frames from ``first_frame`` on (until the next caption's)."""
        self.captions.append((first_frame, text))

    def _captioned(self) -> list[np.ndarray]:
        if not self.captions:
            return self.frames
        from PIL import Image, ImageDraw, ImageFont

        font = ImageFont.load_default(size=max(14, self.size[0] // 24))
        starts = sorted(self.captions)
        frames = []
        for index, frame in enumerate(self.frames):
            text = next((t for first, t in reversed(starts) if first <= index), None)
            if text is None:
                frames.append(frame)
                continue
            image = Image.fromarray(frame)
            draw = ImageDraw.Draw(image)
            box = draw.textbbox((10, 8), text, font=font)
            draw.rectangle((box[0] - 5, box[1] - 4, box[2] + 5, box[3] + 4), fill=(0, 0, 0))
            draw.text((10, 8), text, fill=(255, 255, 255), font=font)
            frames.append(np.asarray(image))
        return frames

    def write(self, path: str | Path) -> Path:
        """Write the frames, captions stamped, to ``path`` (H.264, yuv420p so that every
        player opens it)."""
        import imageio.v2 as imageio

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
        # imageio types its writers as the base reader-writer, without append_data.
        writer: Any = imageio.get_writer(
            tmp, fps=self.fps, codec="libx264", quality=7, pixelformat="yuv420p",
            macro_block_size=8,
        )  # fmt: skip
        with writer:
            for frame in self._captioned():
                writer.append_data(frame)
        tmp.replace(path)
        return path

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
