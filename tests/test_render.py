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


def test_captions_are_stamped_from_their_first_frame_on(tmp_path):
    import imageio.v2 as imageio

    model, data = _kitchen()
    recorder = VideoRecorder(model, 0.01, "overview", width=320, height=240)
    for _ in range(4):
        recorder.capture(data)
    recorder.caption(2, "perturbed world 0: lift ok")
    path = recorder.write(tmp_path / "captioned.mp4")
    recorder.close()
    frames = [frame.astype(float) for frame in imageio.get_reader(path)]
    box = (slice(6, 24), slice(6, 150))  # the caption's black box, top left
    assert np.abs(frames[0][box] - frames[1][box]).mean() < 3  # no caption yet
    assert frames[3][box].mean() < frames[0][box].mean() - 40
