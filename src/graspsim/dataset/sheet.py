"""``graspsim views``: a contact sheet of a dataset's RGB-D views of one object, with grasps.

One row per stored view: the RGB with the chosen grasps drawn on it as gripper outlines, the
same zoomed on the object (the dotted box on the RGB), the depth coloured (a colourbar in metres
along the optical axis, spanning the 1st to 99th percentile of the pixels seen other than the
floor's, which saturate; pixels where nothing is seen, depth 0, in black) and the
segmentation (a legend of the class ids present). The outlines are projected from the file
alone: the view's intrinsics and ``T_world_camera``, the object's ``T_world_object``, each
grasp's pose and its hand's stored figures.

**The outline** of a grasp, in its grasp frame (+z approach, +x closing, origin midway between
the pads): the two finger pads as rectangles in the x-z plane, their inner faces at
``x = +-w/2`` where ``w`` is the grasp's stored contact width (``grasps/width_m``; the hand's
``max_opening_m`` where none was stored, as for uniform grasps; never more), each
``pad_size_m[0]`` thick and ``pad_size_m[2]`` long (centred on z = 0), a bar joining the pads'
back ends, and the approach stem from the bar back to the palm (``palm_behind_grasp_m``
behind the origin), with a dot at the grasp origin.

**Which grasps** (``top`` of each kind, for ``action``):

- valid (green): the highest robust success rate first where the file has robust labels for
  the action (``generate --perturb``), then the least slip in the hand during the lift
  (``metrics/<action>/slip_m``, else ``lift_slip_m``, else ``metrics/lift/slip_m``): the
  grasps held with the most margin; file order where neither was stored;
- invalid (red): the lowest robust success rate first where stored, otherwise file order (an
  invalid grasp's reason has no common margin to rank by); its reason is in the legend.

Every grasp is drawn whether or not the object hides it from the camera (no occlusion test).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.errors import InputError
from graspsim.views.cameras import project

PANEL_WIDTH_IN = 3.2  # one image panel's width, inches
TITLE_IN = 0.45  # the sheet's title band
ROW_TITLE_IN = 0.3  # each row's panel titles
MARGIN_IN = 0.1
GAP_IN = 0.15
COLOURBAR_IN = (0.05, 0.12, 0.5)  # gap, bar, its ticks and label
LEGEND_IN = 1.0  # the segmentation legend, right of its panel
DEFAULT_DPI = 90
VALID_COLOUR = "#22dd22"
INVALID_COLOUR = "#ff3030"
# Segmentation colours by class name (others cycle through tab10).
CLASS_COLOURS = {
    "background": "#202020", "object": "#e8a33c", "table": "#8c6d4f", "floor": "#9a9a9a",
    "bin": "#4878cf", "glass": "#6acc65", "gripper": "#d65f5f", "contents": "#b47cc7",
    "other": "#c4ad66",
}  # fmt: skip


def sheet_size_px(n_views: int, image_size: tuple[int, int], dpi: int = DEFAULT_DPI) -> tuple:
    """The PNG's ``(width, height)`` in pixels for ``n_views`` rows of ``image_size`` views."""
    width_in, height_in = _figure_size_in(n_views, image_size)
    return round(width_in * dpi), round(height_in * dpi)


def _figure_size_in(n_views: int, image_size: tuple[int, int]) -> tuple[float, float]:
    width, height = image_size
    panel_height = PANEL_WIDTH_IN * height / width
    across = 2 * MARGIN_IN + 4 * PANEL_WIDTH_IN + 2 * GAP_IN + sum(COLOURBAR_IN) + LEGEND_IN
    return across, TITLE_IN + n_views * (panel_height + ROW_TITLE_IN) + MARGIN_IN


def _row_axes(figure: Any, row: int, image_size: tuple[int, int]) -> list[Any]:
    """Row ``row``'s axes: RGB, RGB zoomed on the object, depth, its colourbar, segmentation
    (placed in inches, so the sheet's size is :func:`sheet_size_px` exactly)."""
    fig_w, fig_h = figure.get_size_inches()
    panel_h = PANEL_WIDTH_IN * image_size[1] / image_size[0]
    top = fig_h - TITLE_IN - row * (panel_h + ROW_TITLE_IN) - ROW_TITLE_IN
    lefts, x = [], MARGIN_IN
    for width, gap in ((PANEL_WIDTH_IN, GAP_IN), (PANEL_WIDTH_IN, GAP_IN),
                       (PANEL_WIDTH_IN, COLOURBAR_IN[0]), (COLOURBAR_IN[1], COLOURBAR_IN[2]),
                       (PANEL_WIDTH_IN, 0.0)):  # fmt: skip
        lefts.append((x, width))
        x += width + gap
    return [
        figure.add_axes([x / fig_w, (top - panel_h) / fig_h, w / fig_w, panel_h / fig_h])
        for x, w in lefts
    ]


def _zoom_box(mask: np.ndarray, lines: list[np.ndarray], image_size: tuple[int, int]):
    """``(u0, u1, v0, v1)``: the object's pixels and the drawn outlines, with a margin, at the
    image's aspect, inside the image (the whole image where neither is there)."""
    width, height = image_size
    v, u = np.nonzero(mask)
    parts = [p for p in [np.column_stack([u, v]), *lines] if len(p)]
    if not parts:
        return 0.0, float(width), 0.0, float(height)
    points = np.concatenate(parts)
    low = np.maximum(points.min(axis=0), [0, 0])
    high = np.minimum(points.max(axis=0), [width - 1, height - 1])
    centre, half = (low + high) / 2, np.maximum((high - low) / 2 * 1.15, 12)
    half = np.maximum(half, half[::-1] * np.array([width / height, height / width]))
    half = np.minimum(half, [width / 2, height / 2])
    centre = np.clip(centre, half - 0.5, np.array([width, height]) - 0.5 - half)
    return centre[0] - half[0], centre[0] + half[0], centre[1] - half[1], centre[1] + half[1]


def gripper_outline(spec: Any, width_m: float) -> list[np.ndarray]:
    """Polylines (each (M, 3), metres, grasp frame) of a grasp's gripper outline at pad gap
    ``width_m`` (clipped to 0 .. ``spec.max_opening_m``; NaN: the hand's full opening):
    ``[left pad, right pad, back bar, stem]``."""
    opening = float(spec.max_opening_m)
    gap = opening if not np.isfinite(width_m) else float(np.clip(width_m, 0.0, opening))
    thick, _, length = (float(v) for v in spec.pad_size_m)
    half, back = gap / 2, -length / 2
    pads = []
    for side in (-1.0, 1.0):
        inner, outer = side * half, side * (half + thick)
        pads.append(
            np.array(
                [
                    [inner, 0, back],
                    [inner, 0, -back],
                    [outer, 0, -back],
                    [outer, 0, back],
                    [inner, 0, back],
                ]
            )  # fmt: skip
        )
    bar = np.array([[-(half + thick), 0, back], [half + thick, 0, back]])
    palm = -max(float(spec.palm_behind_grasp_m), length / 2 + 0.01)
    stem = np.array([[0, 0, back], [0, 0, palm]])
    return [*pads, bar, stem]


def pad_inner_faces(spec: Any, width_m: float, samples: int = 21) -> np.ndarray:
    """Points along the pads' inner faces, (2, samples, 3) in the grasp frame: the lines
    (back end to tip, at the outline's gap) along which the fingers close on the object."""
    left, right = gripper_outline(spec, width_m)[:2]
    t = np.linspace(0.0, 1.0, samples)[:, None]
    return np.stack([pad[0] + t * (pad[1] - pad[0]) for pad in (left, right)])


def to_pixels(
    polylines: list[np.ndarray], T_camera_grasp: np.ndarray, intrinsics: np.ndarray
) -> list[np.ndarray] | None:
    """Grasp-frame polylines projected into the image ((M, 2) pixel ``(u, v)`` each), or None
    where any point lies within 5 cm of the camera plane or behind it."""
    R, t = T_camera_grasp[:3, :3], T_camera_grasp[:3, 3]
    camera = [p @ R.T + t for p in polylines]
    if min(float(p[:, 2].min()) for p in camera) < 0.05:
        return None
    return [project(p, intrinsics) for p in camera]


def _slip(dataset: Any, action: str) -> np.ndarray | None:
    for act, name in ((action, "slip_m"), (action, "lift_slip_m"), ("lift", "slip_m")):
        if act in dataset.actions and name in dataset.metrics[act]:
            return np.asarray(dataset.metrics[act][name], dtype=float)
    return None


def choose_grasps(dataset: Any, rows: np.ndarray, action: str, top: int):
    """``(valid_rows, invalid_rows)`` of ``rows`` for ``action``, at most ``top`` each, the best
    first (the module docstring says how they are ranked)."""
    labels = np.asarray(dataset.labels[action], dtype=bool)[rows]
    n = len(rows)
    rate = np.full(n, np.nan)
    if action in dataset.robust:
        columns = dataset.robust[action]
        trials = np.asarray(columns["trials"], dtype=float)[rows]
        successes = np.asarray(columns["successes"], dtype=float)[rows]
        rate = np.where(trials > 0, successes / np.maximum(trials, 1), np.nan)
    slip = _slip(dataset, action)
    slip = np.full(n, np.inf) if slip is None else np.nan_to_num(slip[rows], nan=np.inf)
    order = np.arange(n)
    # lexsort: the last key is the primary one.
    valid_order = np.lexsort((order, slip, -np.nan_to_num(rate, nan=-1.0)))
    invalid_order = np.lexsort((order, np.nan_to_num(rate, nan=2.0)))
    valid = [int(rows[i]) for i in valid_order if labels[i]][:top]
    invalid = [int(rows[i]) for i in invalid_order if not labels[i]][:top]
    return valid, invalid


def _segment_image(segmentation: np.ndarray, ids: dict[str, int]):
    """An RGB image of the segmentation and the legend's ``(name, colour)`` of classes seen."""
    from matplotlib import colors as mcolors

    cycle = [mcolors.to_rgb(c) for c in ("C0", "C1", "C2", "C3", "C4", "C5", "C6", "C7")]
    image = np.zeros((*segmentation.shape, 3))
    legend = []
    present = set(np.unique(segmentation).tolist())
    for j, (name, value) in enumerate(sorted(ids.items(), key=lambda item: item[1])):
        colour = mcolors.to_rgb(CLASS_COLOURS.get(name, cycle[j % len(cycle)]))
        if value in present:
            image[segmentation == value] = colour
            legend.append((f"{value} {name}", colour))
    return image, legend


def draw_sheet(
    dataset: Any,
    key: int | str,
    out: str | Path,
    *,
    action: str = "lift",
    top: int = 3,
    dpi: int = DEFAULT_DPI,
) -> dict[str, Any]:
    """Write the contact sheet of object ``key``'s views (index or name) for ``action`` to
    ``out`` (a PNG, atomically: a temporary file beside it, then a rename). Returns what was
    drawn: ``{"out", "object", "action", "views", "size_px", "valid", "invalid", "drawn"}``
    (``drawn``: per view, the rows whose outline was projected)."""
    from graspsim.render import pyplot
    from graspsim.views.cloud import segment_ids

    if not dataset.has_views:
        raise InputError(f"{dataset.path} was made without views (generate --views K)")
    stored = dataset.object_of(key)
    if action not in dataset.actions:
        raise InputError(
            f"action {action!r} is not in {dataset.path} (it has {', '.join(dataset.actions)})"
        )
    if top < 0:
        raise InputError(f"--top must be >= 0, got {top}")
    if not 20 <= dpi <= 600:
        raise InputError(f"--dpi must be 20 to 600, got {dpi}")
    out = Path(out)
    if out.is_dir():
        raise InputError(f"{out}: is a folder, give a file name (sheet.png)")
    if not out.parent.is_dir():
        raise InputError(f"cannot write {out}: no folder {out.parent}")
    index = dataset.objects.index(stored)
    count = dataset.view_count(index)
    if count == 0:
        raise InputError(f"{dataset.path} has no views of {stored.name!r} (generate --views K)")

    rows = np.flatnonzero(dataset.object_index == index)
    valid, invalid = choose_grasps(dataset, rows, action, top)
    chosen = [(r, True) for r in valid] + [(r, False) for r in invalid]
    reasons = np.asarray(dataset.reasons[action])
    hands: dict[int, Any] = {}
    outlines = {}
    for row, _ in chosen:
        hand = int(dataset.gripper_index[row])
        if hand not in hands:
            hands[hand] = dataset.gripper(hand)
        outlines[row] = gripper_outline(hands[hand], float(dataset.width_m[row]))

    plt = pyplot()
    from matplotlib.patches import Patch

    first = dataset.view(index, 0)
    height, width = first["depth"].shape
    figure = plt.figure(figsize=_figure_size_in(count, (width, height)), dpi=dpi)
    figure.text(
        0.5, 1 - 0.5 * TITLE_IN / figure.get_figheight(),
        f"{stored.name}: {count} view{'s' * (count != 1)}; {action}: the best {len(valid)} valid "
        f"(green) and {len(invalid)} invalid (red) of its {len(rows)} grasps",
        ha="center", va="center", fontsize=10,
    )  # fmt: skip
    drawn = []
    for k in range(count):
        view = first if k == 0 else dataset.view(index, k)
        _, frames = dataset.grasps_in_camera(index, k)
        frame_of = {int(r): frames[j] for j, r in enumerate(rows)}
        ax_rgb, ax_zoom, ax_depth, ax_bar, ax_seg = _row_axes(figure, k, (width, height))
        shown, lines = [], []
        for ax in (ax_rgb, ax_zoom):
            ax.imshow(view["rgb"], interpolation="antialiased" if ax is ax_rgb else "nearest")
        for row, ok in chosen:
            pixels = to_pixels(outlines[row], frame_of[row], view["intrinsics"])
            if pixels is None:
                continue
            shown.append(row)
            lines += pixels
            colour = VALID_COLOUR if ok else INVALID_COLOUR
            label = f"#{row} valid" if ok else f"#{row} {reasons[row]}"
            centre = project(frame_of[row][None, :3, 3], view["intrinsics"])[0]
            for ax, thickness in ((ax_rgb, 0.8), (ax_zoom, 1.4)):
                for j, line in enumerate(pixels):
                    ax.plot(line[:, 0], line[:, 1], color=colour, linewidth=thickness,
                            label=label if j == 0 else None)  # fmt: skip
                ax.plot(*centre, marker="o", markersize=2.5, color=colour)
        drawn.append(shown)
        ax_rgb.set_xlim(-0.5, width - 0.5)
        ax_rgb.set_ylim(height - 0.5, -0.5)
        u0, u1, v0, v1 = _zoom_box(view["segmentation"] == 1, lines, (width, height))
        ax_zoom.set_xlim(u0, u1)
        ax_zoom.set_ylim(v1, v0)
        ax_rgb.plot([u0, u1, u1, u0, u0], [v0, v0, v1, v1, v0], color="white", linewidth=0.6,
                    linestyle=":")  # fmt: skip
        ax_rgb.set_title(f"view {k} ({view['camera']} camera): RGB", fontsize=8)
        ax_zoom.set_title("RGB, the object and its grasps", fontsize=8)
        if shown:
            ax_zoom.legend(fontsize=5.5, loc="lower left", framealpha=0.6, handlelength=1.2)
        depth = np.ma.masked_equal(np.asarray(view["depth"], dtype=float), 0.0)
        ids = segment_ids(view)
        far = np.isin(view["segmentation"], [ids.get("floor", -1), ids.get("background", -1)])
        near = np.asarray(view["depth"])[(np.asarray(view["depth"]) > 0) & ~far]
        seen = near if near.size else depth.compressed()
        limits = tuple(np.percentile(seen, [1, 99])) if seen.size else (0.0, 1.0)
        cmap = plt.get_cmap("viridis").with_extremes(bad="black")
        image = ax_depth.imshow(
            depth, cmap=cmap, vmin=limits[0], vmax=max(limits[1], limits[0] + 1e-3)
        )
        ax_depth.set_title("depth (black: nothing seen)", fontsize=8)
        bar = figure.colorbar(image, cax=ax_bar, extend="both")
        bar.set_label("metres along the optical axis", fontsize=6)
        bar.ax.tick_params(labelsize=6)
        segmentation, legend = _segment_image(view["segmentation"], ids)
        ax_seg.imshow(segmentation, interpolation="nearest")
        ax_seg.set_title("segmentation", fontsize=8)
        ax_seg.legend(
            handles=[Patch(color=c, label=n) for n, c in legend], fontsize=6, loc="upper left",
            bbox_to_anchor=(1.0, 1.0), borderaxespad=0.3, framealpha=0.8,
        )  # fmt: skip
        for ax in (ax_rgb, ax_zoom, ax_depth, ax_seg):
            ax.set_xticks([])
            ax.set_yticks([])
    _save_png(figure, out, dpi)
    plt.close(figure)
    return {
        "out": str(out),
        "object": stored.name,
        "action": action,
        "views": count,
        "size_px": list(sheet_size_px(count, (width, height), dpi)),
        "valid": valid,
        "invalid": invalid,
        "drawn": drawn,
        "segmentation_ids": json.loads(str(first["segmentation_ids"])),
    }


PICK_COLOUR = "#ff9f1c"  # a pick physics did not check


def draw_view_picks(
    view: dict[str, Any],
    picks: list[dict[str, Any]],
    spec: Any,
    out: str | Path,
    title: str,
    dpi: int = DEFAULT_DPI,
) -> Path:
    """The picks of ``label --observation`` on the view they were made from: the RGB (the depth
    where the npz has none) with each pick's gripper outline (:func:`gripper_outline` at its
    ``width_m``, posed by its ``pose_camera``), and the same zoomed on the object. Green: physics
    confirmed it, red: physics rejected it (the reason in the legend), orange: not checked."""
    from graspsim.frames import pose7_to_matrix
    from graspsim.render import pyplot

    out = Path(out)
    if out.is_dir() or not out.parent.is_dir():
        raise InputError(f"cannot write {out}: give a file name in an existing folder")
    plt = pyplot()
    depth = np.asarray(view["depth"], dtype=float)
    height, width = depth.shape
    image = view.get("rgb")
    mask = np.asarray(view["mask"], bool) if "mask" in view else None
    if mask is None and "segmentation" in view:
        mask = np.asarray(view["segmentation"]) == 1
    figure, (ax_full, ax_zoom) = plt.subplots(
        1, 2, figsize=(2 * 4.0, 4.0 * height / width + 0.5), dpi=dpi
    )
    for ax in (ax_full, ax_zoom):
        if image is not None:
            ax.imshow(np.asarray(image))
        else:
            ax.imshow(np.ma.masked_equal(depth, 0.0), cmap="viridis")
    lines: list[np.ndarray] = []
    for rank, pick in enumerate(picks, start=1):
        T = pose7_to_matrix(np.asarray(pick["pose_camera"], dtype=float))
        pixels = to_pixels(
            gripper_outline(spec, float(pick.get("width_m", np.nan))), T, view["intrinsics"]
        )
        if pixels is None:
            continue
        lines += pixels
        physics = pick.get("physics")
        colour = (
            PICK_COLOUR
            if physics is None
            else (VALID_COLOUR if physics["valid"] else INVALID_COLOUR)
        )
        verdict = "" if physics is None else f" {physics['reason']}"
        label = f"#{rank} score {pick['score']:.2f}{verdict}"
        for ax, thickness in ((ax_full, 0.8), (ax_zoom, 1.4)):
            for j, line in enumerate(pixels):
                ax.plot(line[:, 0], line[:, 1], color=colour, linewidth=thickness,
                        label=label if j == 0 else None)  # fmt: skip
    ax_full.set_xlim(-0.5, width - 0.5)
    ax_full.set_ylim(height - 0.5, -0.5)
    if mask is not None and mask.any():
        u0, u1, v0, v1 = _zoom_box(mask, lines, (width, height))
        ax_zoom.set_xlim(u0, u1)
        ax_zoom.set_ylim(v1, v0)
    if lines:
        ax_zoom.legend(fontsize=5.5, loc="lower left", framealpha=0.6, handlelength=1.2)
    for ax in (ax_full, ax_zoom):
        ax.set_xticks([])
        ax.set_yticks([])
    figure.suptitle(title, fontsize=9)
    figure.tight_layout()
    _save_png(figure, out, dpi)
    plt.close(figure)
    return out


def _save_png(figure: Any, out: Path, dpi: int) -> None:
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
        os.close(handle)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # as an open() would make it, not mkstemp's 0600
        figure.savefig(temporary, format="png", dpi=dpi)
        os.replace(temporary, out)
    except OSError as exc:
        if temporary:
            Path(temporary).unlink(missing_ok=True)
        raise InputError(f"cannot write {out}: {exc.strerror or exc}") from None
    except BaseException:
        if temporary:
            Path(temporary).unlink(missing_ok=True)
        raise
