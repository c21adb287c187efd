"""Render one RGB-D view of a compiled scene: RGB, depth in metres, segmentation by meaning.

A :class:`ViewRenderer` holds one off-screen ``mujoco.Renderer`` for a model and renders a
:class:`~graspsim.views.cameras.Camera` exactly: MuJoCo's free camera is placed near the pose
(so the headlight shines along the view), then the scene's GL cameras are overwritten with the
OpenCV pose and the frustum of its intrinsics (:func:`~graspsim.views.cameras.frustum`), so
intrinsics other than MuJoCo's ``fovy`` (any aspect ratio, an off-centre principal point) render
as given.

Depth. ``mujoco.Renderer`` with ``enable_depth_rendering()`` (MuJoCo 3.x and 4.0) already turns
the reversed-Z depth buffer into linear metres along the optical axis (eye-space z, not the
distance along the ray), with the model's clip planes ``znear * extent`` and ``zfar * extent``;
where nothing was drawn it returns the far plane. Here those pixels become 0 (read from the
segmentation pass: no geom), and depth is float32. ``tests/test_views_render.py`` checks the
metres against geometry: a back-projected render lies on the object's mesh.

Segmentation. Each pixel's geom is mapped to a class id by what the geom belongs to
(:data:`SEGMENT_IDS`, :func:`geom_classes`): the object 1, the table (top and legs) 2, the floor
3, the bin 4, the target glass 5, a gripper 6 (the trials' floating one is hidden: parked above
the table, it is no part of the view), contents particles 7, anything else 8; 0 where nothing is
seen (the sky).

Randomisation (``randomize=rng``): the lights' brightness and each class's colour are jittered
for the RGB only (:data:`LIGHT_SCALE`, :data:`COLOUR_SCALE`), and put back afterwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from graspsim.scene import VISUAL_GROUP
from graspsim.views.cameras import Camera, frustum, opencv_to_mujoco

SEGMENT_IDS: dict[str, int] = {
    "background": 0,
    "object": 1,
    "table": 2,
    "floor": 3,
    "bin": 4,
    "glass": 5,
    "gripper": 6,
    "contents": 7,
    "other": 8,
}
PROPS = ("bin", "glass")  # what --no-props hides
RENDER_GROUPS = (0, 1, VISUAL_GROUP)  # what a picture shows (the collision hulls are hidden)
# Lighting and colour randomisation: every light's (and the headlight's) diffuse scaled by
# U(0.6, 1.4), each class's colour (and each material's) by U(0.8, 1.2) per channel, clipped.
LIGHT_SCALE = (0.6, 1.4)
COLOUR_SCALE = (0.8, 1.2)
_HIDDEN_GROUP = 5  # a group no view renders: hidden props are moved there while rendering


def geom_classes(model: mujoco.MjModel, object_name: str | None = None) -> np.ndarray:
    """(ngeom,) int16 class id of every geom (:data:`SEGMENT_IDS`), read from its name and
    its body's: the object's body is ``<object_name>/object`` (any ``*/object`` other than the
    target glass when ``object_name`` is None)."""
    classes = np.full(model.ngeom, SEGMENT_IDS["other"], dtype=np.int16)
    for geom in range(model.ngeom):
        name = model.geom(geom).name
        body = model.body(model.geom_bodyid[geom]).name
        if body.startswith("target_glass/"):
            label = "glass"
        elif (object_name is not None and body == f"{object_name}/object") or (
            object_name is None and body.endswith("/object")
        ):
            label = "object"
        elif name == "table" or name.startswith("table_leg"):
            label = "table"
        elif name == "floor":
            label = "floor"
        elif body == "bin":
            label = "bin"
        elif body.startswith("floating_gripper/") or "gripper/" in body:
            label = "gripper"
        elif body.startswith("particle_"):
            label = "contents"
        else:
            continue
        classes[geom] = SEGMENT_IDS[label]
    return classes


@dataclass
class View:
    """One rendered view: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres along the
    optical axis (0: nothing seen), ``segmentation`` (H, W) int16 class ids, and its camera."""

    rgb: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray
    camera: Camera


class ViewRenderer:
    """Renders :class:`View` s of one compiled ``model`` at ``width`` x ``height``.

    ``object_name`` names the object whose geoms are class 1. The renderer keeps its GL
    context: reuse it for every view of the model and :meth:`close` it (or use ``with``).
    """

    def __init__(
        self, model: mujoco.MjModel, width: int, height: int, *, object_name: str | None = None
    ) -> None:
        self.model = model
        self.width, self.height = width, height
        # The offscreen buffer must hold the image: grow it (render-only, harmless to physics).
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._renderer = mujoco.Renderer(model, height, width)
        self.classes = geom_classes(model, object_name)
        self._lookup = np.append(self.classes, np.int16(SEGMENT_IDS["background"]))

    def __enter__(self) -> ViewRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._renderer.close()

    def _option(self) -> mujoco.MjvOption:
        option = mujoco.MjvOption()
        option.geomgroup[:] = 0
        for group in RENDER_GROUPS:
            option.geomgroup[group] = 1
        return option

    def _place(self, data: mujoco.MjData, camera: Camera, option: mujoco.MjvOption) -> None:
        """Update the scene and put its GL cameras at ``camera`` exactly (module docstring)."""
        pos, forward, up = opencv_to_mujoco(camera.T_world_camera)
        free = mujoco.MjvCamera()
        free.type = mujoco.mjtCamera.mjCAMERA_FREE
        free.distance = 1.0
        free.lookat[:] = pos + forward
        free.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
        free.elevation = math.degrees(math.asin(float(np.clip(forward[2], -1.0, 1.0))))
        self._renderer.update_scene(data, camera=free, scene_option=option)
        scene = self._renderer.scene
        for eye in (scene.camera[0], scene.camera[1]):  # mono rendering averages the two
            eye.pos[:], eye.forward[:], eye.up[:] = pos, forward, up
            center, half_width, bottom, top = frustum(
                camera.intrinsics, self.width, self.height, eye.frustum_near
            )
            eye.frustum_center, eye.frustum_width = center, half_width
            eye.frustum_bottom, eye.frustum_top = bottom, top
            eye.orthographic = 0

    def _randomized(self, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """Jitter the lights and colours (:data:`LIGHT_SCALE`, :data:`COLOUR_SCALE`) in the
        model; returns what :meth:`_restore` puts back."""
        model = self.model
        saved = {
            "light_diffuse": model.light_diffuse.copy(),
            "headlight": np.array(model.vis.headlight.diffuse),
            "geom_rgba": model.geom_rgba.copy(),
            "mat_rgba": model.mat_rgba.copy(),
        }
        model.light_diffuse[:] = np.clip(
            model.light_diffuse * rng.uniform(*LIGHT_SCALE, (model.nlight, 1)), 0.0, 1.0
        )
        model.vis.headlight.diffuse = np.clip(
            saved["headlight"] * rng.uniform(*LIGHT_SCALE), 0.0, 1.0
        )
        # One colour change per class (a table stays one colour), alpha untouched.
        for label in sorted(set(self.classes.tolist())):
            scale = rng.uniform(*COLOUR_SCALE, 3)
            rows = self.classes == label
            model.geom_rgba[rows, :3] = np.clip(model.geom_rgba[rows, :3] * scale, 0.0, 1.0)
        if model.nmat:
            scale = rng.uniform(*COLOUR_SCALE, (model.nmat, 3))
            model.mat_rgba[:, :3] = np.clip(model.mat_rgba[:, :3] * scale, 0.0, 1.0)
        return saved

    def _restore(self, saved: dict[str, np.ndarray]) -> None:
        model = self.model
        model.light_diffuse[:] = saved["light_diffuse"]
        model.vis.headlight.diffuse = saved["headlight"]
        model.geom_rgba[:] = saved["geom_rgba"]
        model.mat_rgba[:] = saved["mat_rgba"]

    def render(
        self,
        data: mujoco.MjData,
        camera: Camera,
        *,
        props: bool = True,
        randomize: np.random.Generator | None = None,
    ) -> View:
        """RGB, depth and segmentation of ``data`` seen by ``camera`` (its size must be the
        renderer's); ``props=False`` hides the bin and the target glass. A floating gripper
        (the trials' hand, parked) is never drawn. ``randomize``: jitter the lights and the
        colours of the RGB from this generator (depth and segmentation are unchanged; the
        model is restored afterwards)."""
        if (camera.width, camera.height) != (self.width, self.height):
            raise ValueError(
                f"camera is {camera.width}x{camera.height}, renderer {self.width}x{self.height}"
            )
        model = self.model
        # The trials' floating gripper waits parked above the table: no part of what is seen.
        hide = ["gripper", *(PROPS if not props else ())]
        hidden = np.flatnonzero(np.isin(self.classes, [SEGMENT_IDS[name] for name in hide]))
        saved = model.geom_group[hidden].copy()
        model.geom_group[hidden] = _HIDDEN_GROUP
        colours = None
        try:
            if randomize is not None:
                colours = self._randomized(randomize)
            option = self._option()
            renderer = self._renderer
            self._place(data, camera, option)
            rgb = renderer.render().copy()
            renderer.enable_depth_rendering()
            depth = renderer.render().astype(np.float32)
            renderer.disable_depth_rendering()
            renderer.enable_segmentation_rendering()
            ids = renderer.render()
            renderer.disable_segmentation_rendering()
        finally:
            model.geom_group[hidden] = saved
            if colours is not None:
                self._restore(colours)
        geom = np.where(ids[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), ids[..., 0], -1)
        segmentation = self._lookup[geom]  # -1 (nothing) picks the appended background
        depth[segmentation == SEGMENT_IDS["background"]] = 0.0
        return View(rgb=rgb, depth=depth, segmentation=segmentation, camera=camera)


__all__ = ["PROPS", "SEGMENT_IDS", "View", "ViewRenderer", "geom_classes"]
