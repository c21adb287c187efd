"""Figures of the README: the kitchen library sheet and frame strips of lifts, pours and a pull.

    python experiments/readme_figures.py            # writes docs/*.png

Every picture is rendered from the simulation the package runs; nothing is drawn by hand.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib

import graspsim  # noqa: F401  (first: chooses the GL backend before mujoco loads)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from graspsim.assets.objects import list_objects  # noqa: E402
from graspsim.config import DEFAULT, Config  # noqa: E402
from graspsim.render import orbit_camera, preview_model, render_image  # noqa: E402
from graspsim.sampling.antipodal import frame_from_axes  # noqa: E402
from graspsim.scene import VISUAL_GROUP  # noqa: E402
from graspsim.sim.label import label_grasp  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs"


def library_sheet(path: Path) -> None:
    records = [r for r in list_objects() if r.source == "builtin"]
    cols = 6
    rows = int(np.ceil(len(records) / cols))
    figure, axes = plt.subplots(rows, cols, figsize=(2.2 * cols, 2.4 * rows), dpi=90)
    for axis in axes.flat:
        axis.axis("off")
    for axis, record in zip(axes.flat, records, strict=False):
        model = preview_model(record)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        extents = np.asarray(record.extents_m)
        camera = orbit_camera(np.array([0, 0, extents[2] / 2]), float(extents.max()) * 0.9)
        image = render_image(model, data, camera, width=240, height=240, groups=(0, VISUAL_GROUP))
        axis.imshow(image)
        axis.set_title(f"{record.name}\n{record.n_hulls} hulls, {1000 * record.mass_kg:.0f} g",
                       fontsize=8)  # fmt: skip
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def rollout_strip(
    path: Path, object_name: str, pose: list[float], action: str, title: str,
    config: Config = DEFAULT,
) -> None:  # fmt: skip
    """Four frames of a rollout: the lift alone, or (for an action) the action after the lift."""
    import imageio.v2 as imageio

    video = path.with_suffix(".mp4")
    result = label_grasp(object_name, pose, action, video=video, config=config)
    reader = imageio.get_reader(video)
    fps = reader.get_meta_data()["fps"]
    frames = [frame for frame in reader]
    video.unlink()
    lift_frames = int(result["results"]["lift"]["metrics"]["simulated_steps"] * 0.002 * fps)
    first = 0 if action == "lift" else min(lift_frames, len(frames) - 1)
    picks = np.linspace(first, len(frames) - 1, 4).astype(int)
    outcome = result["results"][action]
    figure, axes = plt.subplots(1, 4, figsize=(12, 2.6), dpi=90)
    for axis, index in zip(axes, picks, strict=True):
        axis.imshow(frames[index])
        axis.axis("off")
        axis.set_title(f"t = {index / fps:.1f} s", fontsize=9)
    verdict = "valid" if outcome["valid"] else f"invalid ({outcome['reason']})"
    figure.suptitle(f"{title}: {action} {verdict}", fontsize=11)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def main() -> None:
    DOCS.mkdir(exist_ok=True)
    library_sheet(DOCS / "library.png")
    side = [0, 0, 0.06, 0.5, 0.5, 0.5, 0.5]
    top = [0, 0, 0.092, 1.0, 0.0, 0.0, 0.0]  # approach -z, fingers across the lid
    rollout_strip(DOCS / "lift_valid.png", "coke_can", side, "lift",
                  "coke_can, side grasp at mid height")  # fmt: skip
    rollout_strip(DOCS / "lift_invalid.png", "bowl_salad",
                  [0.0332, -0.1013, 0.0724, 0.764, -0.5062, -0.2772, 0.2887], "lift",
                  "bowl_salad (714 g), pinched at its rim")  # fmt: skip
    rollout_strip(DOCS / "pour_valid.png", "coke_can", side, "pour",
                  "coke_can held around its body")  # fmt: skip
    # At reference fidelity: the fast one decides a blocked pour without simulating it.
    rollout_strip(DOCS / "pour_invalid.png", "coke_can", top, "pour",
                  "coke_can held from the top, fingers across the lid (reference fidelity)",
                  config=dataclasses.replace(DEFAULT, fidelity="reference"))  # fmt: skip
    rise = np.radians(25)  # pan_small's handle: fingers above and below it, pads along it
    handle = frame_from_axes(np.array([-np.sin(rise), 0, np.cos(rise)]),
                             -np.array([np.cos(rise), 0, np.sin(rise)]))  # fmt: skip
    rollout_strip(DOCS / "pull_valid.png", "pan_small",
                  [0.143, 0, 0.080, *Rotation.from_matrix(handle).as_quat()], "pull",
                  "pan_small (340 g) clamped by its handle")  # fmt: skip
    print(f"wrote figures to {DOCS}")


if __name__ == "__main__":
    main()
