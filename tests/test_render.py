"""`graspsim.render`: the video recorder's frames, with and without shadows."""

import mujoco
import numpy as np

from graspsim.render import VideoRecorder
from graspsim.scene.kitchen import compile_model, kitchen_arena


def _kitchen() -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = compile_model(kitchen_arena())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_the_kitchen_casts_one_shadow_map():
    # Two 4096 maps made CPU rendering three times slower for a picture the eye cannot tell apart.
    model, _ = _kitchen()
    assert int(model.light_castshadow.sum()) == 1
    assert model.vis.quality.shadowsize == 2048


def test_recorder_without_shadows_renders_the_scene_unshadowed():
    model, data = _kitchen()
    frames = {}
    for shadows in (True, False):
        recorder = VideoRecorder(model, 0.01, "overview", width=160, height=120, shadows=shadows)
        recorder.capture(data)
        frames[shadows] = recorder.frames[0].astype(float)
        recorder.close()
    # The shadow pass shapes the light on table and floor: a few percent of pixels change
    # (3.8 % by more than 20 of 255 when measured); the rest of the picture stays.
    change = np.abs(frames[False] - frames[True]).mean(axis=2)
    assert 0.01 < (change > 20).mean() < 0.2
