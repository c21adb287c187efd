"""The feature vectors of F(grasp, action, object): the paper's, and a geometric one that transfers.

A row of the learning table is one (grasp, action) pair. Two schemas choose its columns:

- ``paper`` (the paper's Fig. 3): the grasp pose ``(x, y, z, qx, qy, qz, qw)`` in the object
  frame, and the object's and the action's names, label-encoded (each name a number
  ``0..k-1``). An object it never saw has no code: it cannot transfer to new objects.
- ``geometric``: the pose and the action (one-hot), plus what a grasp's fate depends on and that
  any object has: where the grasp sits on the object and how it points (below), the object's
  size, mass and mouth, and the hand's figures (its stroke, squeeze, pads and fingers). No
  names, so it applies to objects, and hands, it never saw.

A fourth, ``contact``, adds to the geometric columns what the mesh shows where the pads meet it
(:mod:`graspsim.learn.contact`): the contacts' normals against the closing axis, the material's
thickness and curvature there, the fingertips' height and the palm against the mouth's plane.

A third schema, ``observed`` (:mod:`graspsim.learn.observed`), reads no record at all: its
columns come from one depth view of the object (its visible points, the table) and the hand,
so F acts on what a camera sees (``graspsim label MODEL --observation view.npz``).

The ``paper`` schema carries no hand: it is the paper's vector, kept as the paper's baseline
(and its hash unchanged, so a paper model saved before hands still loads). A label code for the
hand would add nothing a name code of the object does not already fail at: it could not encode
a hand the model never saw. On a file of several hands a paper model pools them; ``graspsim
train`` says so.

Geometric columns of a grasp at ``p`` with approach axis ``a`` (grasp +z) and closing axis ``c``
(grasp +x), all in the object frame (+z up; see :mod:`graspsim.learn.shape` for the body axis,
``r_body(z)`` and the protrusions):

=======================  ======================================================================
``height_frac``          ``p_z / H`` (H the object's height)
``approach_down``        ``-a_z``: 1 from straight above, 0 from the side, -1 from below
``closing_vertical``     ``|c_z|``: 0 when the fingers close horizontally
``approach_inward``      horizontal ``a`` . unit vector from ``p`` to the body axis (1 = aimed at
                         the axis, 0 = tangent or vertical)
``radial_m``             ``rho``: horizontal distance of ``p`` from the body axis
``radial_excess_m``      ``rho - r_body(p_z)`` (> 0 outside the body: at a handle, a rim)
``radial_frac``          ``rho / max r_body``
``handle_dist_m``        distance to the nearest handle/spout surface point (0.25 if none)
``opening_dist_m``       ``|p - o|`` to the mouth's centre ``o`` (1.0 if no mouth)
``opening_height_m``     ``(p - o) . n`` above the rim plane (-1.0 if no mouth)
``opening_radial_frac``  distance of ``p`` from the mouth's axis / outer rim radius (10 if none)
``com_{x,y,z}_grasp``    the centre of mass in the grasp frame, ``R^T (com - p)``
``weight_torque_nm``     ``m g |(com - p)_xy|``: the weight's torque about the grasp
``width_m``              the object's width between the pads (:func:`closing_widths`)
``extent_{x,y,z}``       the object's bounding box
``mass_kg``              its mass
``has_opening``          1 for a container
``has_handle``           1 when something protrudes from the body
``mouth_radius_m``       the mouth's inner radius (0 if none)
``stroke_m``             the hand's opening, pad to pad, fully open (``max_opening_m``)
``finger_force_n``       each pad's squeeze at the effort limit
``pad_width_m``          the pads' width (across the closing axis and the approach)
``pad_length_m``         the pads' length along the approach
``finger_length_m``      how far the pad tips reach beyond the palm (measured in simulation)
``width_frac``           ``width_m / stroke_m``: how much of the stroke the object takes
``weight_per_grip``      ``m g / (2 F)``: the weight over the two pads' squeeze (F the force)
``torque_per_grip_m``    ``weight_torque_nm / (2 F)``: the weight's torque over the squeeze
=======================  ======================================================================

The hand's columns are each row's own hand's (:class:`HandFigures`): a dataset of several hands
(``generate --gripper tiago,panda``) measures every grasp's closing width against the stroke of
the hand that made it. The stroke, force and pads are the hand's spec; the finger length is
measured (:func:`graspsim.assets.grippers.measure.measure_gripper`, as the dataset stores it).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.errors import InputError
from graspsim.learn.contact import CONTACT_COLUMNS, contact_columns
from graspsim.learn.observed import OBSERVED_COLUMNS
from graspsim.learn.shape import ObjectShape

POSE_COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw")
GEOMETRIC_COLUMNS = (
    "height_frac",
    "approach_down",
    "closing_vertical",
    "approach_inward",
    "radial_m",
    "radial_excess_m",
    "radial_frac",
    "handle_dist_m",
    "opening_dist_m",
    "opening_height_m",
    "opening_radial_frac",
    "com_x_grasp",
    "com_y_grasp",
    "com_z_grasp",
    "weight_torque_nm",
    "width_m",
    "extent_x",
    "extent_y",
    "extent_z",
    "mass_kg",
    "has_opening",
    "has_handle",
    "mouth_radius_m",
)
HAND_COLUMNS = (
    "stroke_m",
    "finger_force_n",
    "pad_width_m",
    "pad_length_m",
    "finger_length_m",
    "width_frac",
    "weight_per_grip",
    "torque_per_grip_m",
)
HANDLE_CAP_M = 0.25
GRAVITY = 9.81


@dataclass(frozen=True)
class FeatureSchema:
    """Named columns of a feature set and how its names are encoded (inside the pipelines)."""

    id: str
    version: int
    numeric: tuple[str, ...]
    categorical: tuple[str, ...]
    encoding: str  # "ordinal" (the paper's label encoding) or "onehot"

    @property
    def columns(self) -> list[str]:
        return [*self.numeric, *self.categorical]

    @property
    def encodes_object(self) -> bool:
        return "object" in self.categorical

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "version": self.version,
            "numeric": list(self.numeric),
            "categorical": list(self.categorical),
            "encoding": self.encoding,
        }

    @property
    def hash(self) -> str:
        """sha256 of the schema's canonical JSON: a model card stores it; loading compares it."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


SCHEMAS = {
    "paper": FeatureSchema("paper", 1, POSE_COLUMNS, ("object", "action"), "ordinal"),
    # Version 2: the hand's columns (a version-1 model is refused on load: retrain it).
    "geometric": FeatureSchema(
        "geometric", 2, (*POSE_COLUMNS, *GEOMETRIC_COLUMNS, *HAND_COLUMNS), ("action",), "onehot"
    ),
    # From one depth view alone (graspsim.learn.observed): rows are (grasp, view, action).
    "observed": FeatureSchema("observed", 1, OBSERVED_COLUMNS, ("action",), "onehot"),
    # The geometric columns and what the mesh shows where the pads meet it
    # (graspsim.learn.contact): the contacts' normals, thickness and curvature, the tips, the
    # palm against the mouth.
    "contact": FeatureSchema(
        "contact",
        1,
        (*POSE_COLUMNS, *GEOMETRIC_COLUMNS, *HAND_COLUMNS, *CONTACT_COLUMNS),
        ("action",),
        "onehot",
    ),  # fmt: skip
}


@dataclass(frozen=True)
class HandFigures:
    """The figures of a hand that the geometric features read (SI units); a model card keeps
    the hands it was trained on in this form (:meth:`to_dict`)."""

    name: str
    max_opening_m: float
    finger_force_n: float
    pad_size_m: tuple[float, float, float]  # across, width, along the approach
    finger_length_m: float

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "max_opening_m": self.max_opening_m,
            "finger_force_n": self.finger_force_n,
            "pad_size_m": list(self.pad_size_m),
            "finger_length_m": self.finger_length_m,
        }

    @classmethod
    def from_dict(cls, data: dict) -> HandFigures:
        return cls(
            str(data["name"]),
            float(data["max_opening_m"]),
            float(data["finger_force_n"]),
            tuple(float(v) for v in data["pad_size_m"]),  # type: ignore[arg-type]
            float(data["finger_length_m"]),
        )

    @classmethod
    def of_spec(cls, spec: GripperSpec, finger_length_m: float | None = None) -> HandFigures:
        """The figures of ``spec``: its stroke, force and pads, and its finger length (given,
        e.g. as a dataset stored it, or measured now)."""
        length = _measured_finger_length(spec) if finger_length_m is None else finger_length_m
        return cls(
            spec.name,
            float(spec.max_opening_m),
            float(spec.finger_force_n),
            tuple(float(v) for v in spec.pad_size_m),  # type: ignore[arg-type]
            float(length),
        )

    def same_as(self, other: HandFigures, rel: float = 1e-6) -> bool:
        """The same name and figures (to ``rel``: a float's round trip through JSON)."""
        mine = [self.max_opening_m, self.finger_force_n, *self.pad_size_m, self.finger_length_m]
        theirs = [
            other.max_opening_m,
            other.finger_force_n,
            *other.pad_size_m,
            other.finger_length_m,
        ]
        return self.name == other.name and bool(np.allclose(mine, theirs, rtol=rel, atol=1e-9))


@lru_cache(maxsize=32)
def _measured_finger_length(spec: GripperSpec) -> float:
    # A tenth of a second of simulation per hand and process: measured once.
    from graspsim.assets.grippers.measure import measure_gripper

    return float(measure_gripper(spec)["finger_length_m"])


def get_schema(name: str) -> FeatureSchema:
    if name not in SCHEMAS:
        raise InputError(f"unknown feature set {name!r} (choose from {', '.join(SCHEMAS)})")
    return SCHEMAS[name]


def closing_widths(
    mesh, poses: np.ndarray, max_opening_m: float, resolution_m: float = 5e-4
) -> np.ndarray:
    """The object's width between the pads of each grasp (n,), from the mesh.

    The width of :func:`graspsim.sampling.width.closing_width`: on the closing axis between the
    open pads each pad stops at the first material, so the width is the extent of the material
    on ``[-h, h]``, ``h = max_opening_m / 2`` (0 if none). Computed for every grasp alike (a
    dataset's ``width_m`` is the antipodal sampler's contact distance, NaN for uniform grasps),
    with the generalized winding number (libigl) as the inside test: one batched query, about
    3 ms a grasp.
    """
    import igl

    poses = np.asarray(poses, dtype=float).reshape(-1, 7)
    half = max_opening_m / 2
    offsets = np.arange(-half, half + resolution_m / 2, resolution_m)
    closing = Rotation.from_quat(poses[:, 3:]).as_matrix()[:, :, 0]
    points = poses[:, None, :3] + offsets[None, :, None] * closing[:, None, :]
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    winding = igl.fast_winding_number(vertices, faces, points.reshape(-1, 3))
    solid = winding.reshape(len(poses), len(offsets)) > 0.5
    low = np.where(solid, offsets, np.inf).min(axis=1)
    high = np.where(solid, offsets, -np.inf).max(axis=1)
    return np.where(solid.any(axis=1), high - low, 0.0)


def grasp_columns(
    shape: ObjectShape,
    poses: np.ndarray,
    gripper: GripperSpec | HandFigures = DEFAULT_GRIPPER,
    *,
    contact: bool = False,
) -> pd.DataFrame:
    """Pose and geometric columns of grasps ``poses`` (n, 7) of one object held by
    ``gripper`` (a spec, or its :class:`HandFigures`); one row per grasp. ``contact``: the
    contact columns too (:mod:`graspsim.learn.contact`; a few ms a grasp)."""
    hand = gripper if isinstance(gripper, HandFigures) else HandFigures.of_spec(gripper)
    poses = np.asarray(poses, dtype=float).reshape(-1, 7)
    n = len(poses)
    p = poses[:, :3]
    rotation = Rotation.from_quat(poses[:, 3:]).as_matrix()  # (n, 3, 3), columns = grasp axes
    closing, approach = rotation[:, :, 0], rotation[:, :, 2]
    height = max(float(shape.extents_m[2]), 1e-6)

    to_axis = shape.axis_xy - p[:, :2]
    rho = np.linalg.norm(to_axis, axis=1)
    inward = to_axis / np.maximum(rho, 1e-9)[:, None]
    approach_xy = approach[:, :2]
    approach_xy = approach_xy / np.maximum(np.linalg.norm(approach_xy, axis=1), 1e-9)[:, None]
    horizontal = np.linalg.norm(approach[:, :2], axis=1)
    approach_inward = np.where(
        (rho > 1e-6) & (horizontal > 1e-6), np.sum(approach_xy * inward, axis=1), 0.0
    )
    r_body = shape.body_radius_at(p[:, 2])
    r_max = max(float(shape.band_radius_m.max()), 1e-6)

    if shape.opening is not None:
        mouth = shape.opening
        rel = p - mouth.center_m
        along = rel @ mouth.normal
        off_axis = np.linalg.norm(rel - along[:, None] * mouth.normal, axis=1)
        opening_dist = np.linalg.norm(rel, axis=1)
        opening_height = along
        opening_radial = off_axis / max(mouth.outer_radius_m, 1e-6)
    else:
        opening_dist = np.full(n, 1.0)
        opening_height = np.full(n, -1.0)
        opening_radial = np.full(n, 10.0)

    com = np.einsum("nji,nj->ni", rotation, shape.com_m - p)  # R^T (com - p)
    lever = np.linalg.norm((shape.com_m - p)[:, :2], axis=1)
    # Measured against this hand's stroke: a 85 mm can is a full stroke for the panda (80 mm).
    width = closing_widths(shape.mesh, poses, hand.max_opening_m)
    torque = shape.mass_kg * GRAVITY * lever
    grip = 2.0 * max(hand.finger_force_n, 1e-6)
    columns = {name: poses[:, i] for i, name in enumerate(POSE_COLUMNS)}
    columns.update(
        height_frac=p[:, 2] / height,
        approach_down=-approach[:, 2],
        closing_vertical=np.abs(closing[:, 2]),
        approach_inward=approach_inward,
        radial_m=rho,
        radial_excess_m=rho - r_body,
        radial_frac=rho / r_max,
        handle_dist_m=shape.protrusion_distance(p, HANDLE_CAP_M),
        opening_dist_m=opening_dist,
        opening_height_m=opening_height,
        opening_radial_frac=opening_radial,
        com_x_grasp=com[:, 0],
        com_y_grasp=com[:, 1],
        com_z_grasp=com[:, 2],
        weight_torque_nm=torque,
        width_m=width,
        extent_x=np.full(n, shape.extents_m[0]),
        extent_y=np.full(n, shape.extents_m[1]),
        extent_z=np.full(n, shape.extents_m[2]),
        mass_kg=np.full(n, shape.mass_kg),
        has_opening=np.full(n, float(shape.opening is not None)),
        has_handle=np.full(n, float(shape.has_protrusion)),
        mouth_radius_m=np.full(n, 0.0 if shape.opening is None else shape.opening.inner_radius_m),
        stroke_m=np.full(n, hand.max_opening_m),
        finger_force_n=np.full(n, hand.finger_force_n),
        pad_width_m=np.full(n, hand.pad_size_m[1]),
        pad_length_m=np.full(n, hand.pad_size_m[2]),
        finger_length_m=np.full(n, hand.finger_length_m),
        width_frac=width / max(hand.max_opening_m, 1e-6),
        weight_per_grip=np.full(n, shape.mass_kg * GRAVITY / grip),
        torque_per_grip_m=torque / grip,
    )
    if contact:
        columns.update(contact_columns(shape, poses, hand))
    return pd.DataFrame(columns)


def action_rows(grasps: pd.DataFrame, actions: list[str] | tuple[str, ...]) -> pd.DataFrame:
    """One row per (grasp, action): the grasp table repeated for each action, grasp-major."""
    repeated = grasps.loc[grasps.index.repeat(len(actions))].reset_index(drop=True)
    repeated["action"] = np.tile(np.asarray(actions, dtype=object), len(grasps))
    return repeated
