"""How wide the object is between the pads of a grasp, before any physics.

The open pads stand at ``x = +-h`` (``h`` = half the maximum opening) on the grasp frame's
closing axis and close towards each other. Along that axis through the grasp origin each pad
stops at the first material it meets, so the grasped width is the extent of the material within
``[-h, h]``: ``w = max{x solid} - min{x solid}``. If material lies at ``x = +-h`` itself, the
object is wider there than the gripper opens (the open pad would start inside it).
"""

from __future__ import annotations

import numpy as np
import trimesh

from graspsim.frames import pose7_to_matrix


def closing_width(
    mesh: trimesh.Trimesh,
    grasp_object: np.ndarray,
    max_opening_m: float,
    resolution_m: float = 5e-4,
) -> tuple[float, bool]:
    """``(width, too_wide)`` of the material between the open pads of a grasp (object frame)."""
    half = max_opening_m / 2
    offsets = np.arange(-half, half + resolution_m / 2, resolution_m)
    transform = pose7_to_matrix(grasp_object)
    points = transform[:3, 3] + offsets[:, None] * transform[:3, 0]
    solid = mesh.contains(points)
    too_wide = bool(solid[0] or solid[-1])
    if not solid.any():
        return 0.0, too_wide
    return float(offsets[solid].max() - offsets[solid].min()), too_wide
