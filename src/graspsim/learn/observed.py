"""The ``observed`` feature set: F(grasp, action, view), from what one depth view shows.

A robot has no model of the mug in front of it, only its camera; these columns read nothing of
an object's record (no mesh, mass or mouth), only the :class:`~graspsim.views.observation.
Observation` (the object's visible points and their normals in the world, the table height) and
the hand's figures. With ``q = R^T (p - o)`` a visible point in the grasp frame (origin ``o``
midway between the pads, ``R``'s columns: closing x, y, approach z), ``h`` half the hand's
stroke, ``w`` and ``L`` its pads' width and length:

========================  ====================================================================
``height_m``              ``o_z`` above the table
``approach_angle_rad``    the approach's angle to straight down (0 from above, pi/2 the side)
``closing_vertical``      ``|x_z|``: 0 when the fingers close horizontally
``visible_height_m``      the highest visible point above the table
``visible_major_m``,      the visible points' horizontal extents along their principal axes
``visible_minor_m``
``below_top_m``           how far the grasp sits under the highest visible point (a pour's hand
                          must leave the top free)
``height_frac``           ``height_m / visible_height_m``
``radial_m``              ``o``'s horizontal distance from the centre of the visible extents
``approach_inward``       the horizontal approach . the unit vector from ``o`` to that centre
``closing_points``        visible points between the pads: ``|q_x| <= h``, ``|q_y| <= w/2``,
                          ``|q_z| <= L/2`` (on the cloud's 3 mm grid: about the seen area /
                          9 mm^2)
``observed_width_m``      their span along x (0 with fewer than two)
``width_frac``            ``observed_width_m`` over the stroke ``2 h``
``closing_offset_m``      the middle of that span (0: the pads meet the object evenly)
``contact_alignment``     the mean ``|n_x|`` of their normals (1: faces square to the pads)
``normal_across``,        the mean ``|n_y|`` and ``n_z`` (the latter < 0 where the surface
``normal_facing``         faces the palm: the hand's side of the object)
``occ_x{i}_y{j}_z{k}``    a GPD-style occupancy grid about the closing region: the share of the
                          grid's points in each cell; ``|q_x|`` in 2 bins over ``[0, h]``,
                          ``|q_y|`` in 2 over ``[0, w/2 + 20 mm]``, ``q_z`` in 4 over
                          ``[-L/2 - 40 mm, L/2 + 40 mm]`` (folded in x and y: the hand is the
                          same turned half a turn about its approach)
``grid_points``           ``log(1 + n)`` of the grid's points
========================  ====================================================================

and the hand's columns of the ``geometric`` set that need no object (``stroke_m``,
``finger_force_n``, ``pad_width_m``, ``pad_length_m``, ``finger_length_m``). A training row is
a (grasp, view, action) of a dataset with views (``generate --views K``): the grasp moved into
the world by the view's ``T_world_object``; only grasps of which the view shows something
between the pads (``closing_points >= MIN_CLOSING_POINTS``) are rows, as only such grasps are
candidates on a view (:mod:`graspsim.sampling.observed`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from graspsim.views.observation import Observation

if TYPE_CHECKING:  # features.py imports this module for its schema
    from graspsim.learn.features import HandFigures

GRID_X, GRID_Y, GRID_Z = 2, 2, 4
GRID_Y_MARGIN_M = 0.02
GRID_Z_MARGIN_M = 0.04
MIN_CLOSING_POINTS = 3
SCALAR_COLUMNS = (
    "height_m",
    "approach_angle_rad",
    "closing_vertical",
    "visible_height_m",
    "visible_major_m",
    "visible_minor_m",
    "below_top_m",
    "height_frac",
    "radial_m",
    "approach_inward",
    "closing_points",
    "observed_width_m",
    "width_frac",
    "closing_offset_m",
    "contact_alignment",
    "normal_across",
    "normal_facing",
)
GRID_COLUMNS = tuple(
    f"occ_x{i}_y{j}_z{k}" for i in range(GRID_X) for j in range(GRID_Y) for k in range(GRID_Z)
)
OBSERVED_HAND_COLUMNS = (
    "stroke_m",
    "finger_force_n",
    "pad_width_m",
    "pad_length_m",
    "finger_length_m",
)
OBSERVED_COLUMNS = (*SCALAR_COLUMNS, *GRID_COLUMNS, "grid_points", *OBSERVED_HAND_COLUMNS)


def visible_extents(observation: Observation) -> tuple[float, float, float, np.ndarray]:
    """``(height, major, minor, centre_xy)`` of the visible points: the top above the table,
    the horizontal extents along the principal axes, the centre of those extents."""
    spans, centre = observation.horizontal_extents
    top = float(observation.points_world[:, 2].max() - observation.table_height_m)
    major, minor = sorted((float(spans[0]), float(spans[1])), reverse=True)
    return top, major, minor, centre


def observed_columns(
    observation: Observation, T_world_grasp: np.ndarray, hand: HandFigures
) -> pd.DataFrame:
    """The ``observed`` columns (module docstring) of grasps ``T_world_grasp`` (n, 4, 4) of the
    object seen in ``observation``, held by ``hand``; one row per grasp."""
    T = np.asarray(T_world_grasp, dtype=float).reshape(-1, 4, 4)
    n = len(T)
    points, normals = observation.points_world, observation.normals_world
    top, major, minor, centre = visible_extents(observation)
    h = hand.max_opening_m / 2
    pad_w, pad_l = hand.pad_size_m[1], hand.pad_size_m[2]
    x_edges = np.linspace(0.0, h, GRID_X + 1)
    y_edges = np.linspace(0.0, pad_w / 2 + GRID_Y_MARGIN_M, GRID_Y + 1)
    z_edges = np.linspace(-pad_l / 2 - GRID_Z_MARGIN_M, pad_l / 2 + GRID_Z_MARGIN_M, GRID_Z + 1)
    scalars = np.zeros((n, 7))
    grids = np.zeros((n, len(GRID_COLUMNS)))
    grid_points = np.zeros(n)
    for i in range(n):
        R, o = T[i, :3, :3], T[i, :3, 3]
        q = (points - o) @ R
        ax, ay = np.abs(q[:, 0]), np.abs(q[:, 1])
        in_grid = (
            (ax <= h) & (ay <= y_edges[-1]) & (q[:, 2] >= z_edges[0]) & (q[:, 2] <= z_edges[-1])
        )
        g = q[in_grid]
        if len(g):
            counts, _ = np.histogramdd(
                np.column_stack([np.abs(g[:, 0]), np.abs(g[:, 1]), g[:, 2]]),
                bins=(x_edges, y_edges, z_edges),
            )
            grids[i] = counts.reshape(-1) / len(g)
        grid_points[i] = np.log1p(len(g))
        between = (ax <= h) & (ay <= pad_w / 2) & (np.abs(q[:, 2]) <= pad_l / 2)
        c, m = q[between], normals[between] @ R
        count = len(c)
        if count >= 2:
            span = float(np.ptp(c[:, 0]))
            offset = float((c[:, 0].max() + c[:, 0].min()) / 2)
        else:
            span, offset = 0.0, 0.0
        alignment, across, facing = (
            (float(np.abs(m[:, 0]).mean()), float(np.abs(m[:, 1]).mean()), float(m[:, 2].mean()))
            if count
            else (0.0, 0.0, 0.0)
        )
        scalars[i] = (count, span, span / max(2 * h, 1e-6), abs(offset), alignment, across, facing)
    origin = T[:, :3, 3]
    approach, closing = T[:, :3, 2], T[:, :3, 0]
    height = origin[:, 2] - observation.table_height_m
    to_centre = centre - origin[:, :2]
    radial = np.linalg.norm(to_centre, axis=1)
    horizontal = approach[:, :2]
    horizontal_norm = np.linalg.norm(horizontal, axis=1)
    inward = np.where(
        (radial > 1e-6) & (horizontal_norm > 1e-6),
        np.einsum("ij,ij->i", horizontal, to_centre) / np.maximum(radial * horizontal_norm, 1e-12),
        0.0,
    )
    columns = {
        "height_m": height,
        "approach_angle_rad": np.arccos(np.clip(-approach[:, 2], -1.0, 1.0)),
        "closing_vertical": np.abs(closing[:, 2]),
        "visible_height_m": np.full(n, top),
        "visible_major_m": np.full(n, major),
        "visible_minor_m": np.full(n, minor),
        "below_top_m": top - height,
        "height_frac": height / max(top, 1e-6),
        "radial_m": radial,
        "approach_inward": inward,
        "closing_points": scalars[:, 0],
        "observed_width_m": scalars[:, 1],
        "width_frac": scalars[:, 2],
        "closing_offset_m": scalars[:, 3],
        "contact_alignment": scalars[:, 4],
        "normal_across": scalars[:, 5],
        "normal_facing": scalars[:, 6],
    }
    columns.update({name: grids[:, k] for k, name in enumerate(GRID_COLUMNS)})
    columns["grid_points"] = grid_points
    columns.update(
        stroke_m=np.full(n, hand.max_opening_m),
        finger_force_n=np.full(n, hand.finger_force_n),
        pad_width_m=np.full(n, pad_w),
        pad_length_m=np.full(n, pad_l),
        finger_length_m=np.full(n, hand.finger_length_m),
    )
    return pd.DataFrame(columns)[list(OBSERVED_COLUMNS)]


__all__ = ["MIN_CLOSING_POINTS", "OBSERVED_COLUMNS", "observed_columns", "visible_extents"]
