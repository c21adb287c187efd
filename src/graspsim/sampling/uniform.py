"""Uniform candidates: the paper's "arbitrary grasps" of its application phase.

Positions are uniform in the object's bounding box grown by ``uniform_margin_m``; orientations
are uniform on SO(3) (scipy's ``Rotation.random``).
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import GripperSpec
from graspsim.config import SamplerConfig


def uniform_candidates(
    mesh: trimesh.Trimesh,
    count: int,
    rng: np.random.Generator,
    config: SamplerConfig,
    gripper: GripperSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """``count`` pose7 candidates and their widths (unknown: NaN); any hand's alike."""
    lower, upper = mesh.bounds
    margin = config.uniform_margin_m
    positions = rng.uniform(lower - margin, upper + margin, size=(count, 3))
    quats = Rotation.random(count, random_state=rng).as_quat()
    return np.hstack([positions, quats]), np.full(count, np.nan)
