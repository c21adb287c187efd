"""A small synthetic dataset shaped like :func:`graspsim.dataset.open`'s, labelled by rules.

For tests and the learning bench: no physics, so it costs milliseconds. Objects are trimesh
primitives (cylinders, a cylinder with a box handle, a flat disc) in four families; grasps are
side and top grasps around the body plus a share of uniform poses; labels follow geometric
rules, so the classifiers' scores mean something and can fail:

- ``lift``: the closing width is 10 mm to the hand's stroke less 5 mm (85 mm for TIAGo's), the
  grasp is above 2 cm and the weight's torque about it is below 0.25 N m per 16 N of the hand's
  squeeze (0.25 N m for TIAGo's: a stronger hand holds a heavier lever);
- ``pour``: lift, the object has a mouth and the hand is not over it (more than 1.3 rim radii
  off the mouth's axis, or 2 cm below the rim);
- ``push``: lift and the approach is within 45 degrees of horizontal.

With ``grippers=("tiago", "panda")`` every object is grasped by each hand, each hand its own
grasps, labelled by the rules with that hand's figures (``gripper_index``, ``gripper_names`` as
the dataset reader has them); one hand (the default, TIAGo's) draws what it always drew.

With ``perturb=K`` the dataset also has robust labels shaped like ``generate --perturb K``'s
(``robust[action]``: ``trials``, ``successes``, ``valid``, ``outcomes``): the rules judged again
on each grasp as executed in the K perturbed worlds of :func:`graspsim.sim.perturb.draw` (only
the pose's miss matters to a rule), valid when the success rate reaches the threshold. A grasp
near a rule's threshold flips in some worlds, as a physics label does.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.assets.grippers import DEFAULT_GRIPPER
from graspsim.learn.features import HandFigures, grasp_columns
from graspsim.learn.shape import ObjectShape


@dataclass
class SyntheticObject:
    name: str
    family: str
    mass_kg: float
    extents_m: np.ndarray
    opening: dict | None
    vertices: np.ndarray
    faces: np.ndarray
    source: str = "synthetic"
    hulls: list = field(default_factory=list)

    @property
    def mesh_sha256(self) -> str:
        return hashlib.sha256(self.vertices.tobytes() + self.faces.tobytes()).hexdigest()


@dataclass
class SyntheticDataset:
    """The attributes of the dataset reader's API that learning uses."""

    actions: list[str]
    objects: list[SyntheticObject]
    poses: np.ndarray
    object_index: np.ndarray
    width_m: np.ndarray
    sampler: np.ndarray
    labels: dict[str, np.ndarray]
    reasons: dict[str, np.ndarray]
    seed: int
    config: dict = field(default_factory=dict)
    robust: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    gripper_names: list[str] = field(default_factory=lambda: ["tiago"])
    # Empty: every grasp the first hand's.
    gripper_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __post_init__(self) -> None:
        if len(self.gripper_index) == 0:
            self.gripper_index = np.zeros(len(self.poses), dtype=np.int64)

    @property
    def sha256(self) -> str:
        digest = hashlib.sha256(self.poses.tobytes() + self.object_index.tobytes())
        if len(self.gripper_names) > 1:  # one hand hashes as before hands
            digest.update(np.asarray(self.gripper_index, dtype=np.int64).tobytes())
        for action in self.actions:
            digest.update(self.labels[action].tobytes())
        return digest.hexdigest()

    def to_frame(self) -> pd.DataFrame:
        parts = []
        for action in self.actions:
            frame = pd.DataFrame(self.poses, columns=["x", "y", "z", "qx", "qy", "qz", "qw"])
            frame.insert(0, "grasp_index", np.arange(len(self.poses)))
            frame["object"] = [self.objects[i].name for i in self.object_index]
            frame["family"] = [self.objects[i].family for i in self.object_index]
            frame["gripper"] = [self.gripper_names[i] for i in self.gripper_index]
            frame["action"] = action
            frame["label"] = self.labels[action]
            frame["reason"] = self.reasons[action]
            parts.append(frame)
        return pd.concat(parts, ignore_index=True)


def primitive_object(
    name: str, family: str, radius: float, height: float, handle: bool, mouth: bool
):
    body = trimesh.creation.cylinder(radius=radius, height=height, sections=48)
    body.apply_translation([0, 0, height / 2])
    if handle:
        bar = trimesh.creation.box([0.03, 0.012, 0.6 * height])
        bar.apply_translation([radius + 0.012, 0, height / 2])
        body = trimesh.boolean.union([body, bar])
    low, high = body.bounds
    body.apply_translation([-(low[0] + high[0]) / 2, -(low[1] + high[1]) / 2, -low[2]])
    axis_x = -(low[0] + high[0]) / 2
    density = 600.0 if mouth else 2000.0
    opening = (
        {"center_m": [axis_x, 0.0, height], "normal": [0.0, 0.0, 1.0],
         "inner_radius_m": radius - 0.003, "outer_radius_m": radius}
        if mouth else None
    )  # fmt: skip
    return SyntheticObject(
        name, family, float(body.volume * density), np.asarray(body.extents), opening,
        np.asarray(body.vertices), np.asarray(body.faces),
    )  # fmt: skip


OBJECTS = (
    ("syn_can_a", "can", 0.033, 0.12, False, True),
    ("syn_can_b", "can", 0.027, 0.13, False, True),
    ("syn_can_c", "can", 0.036, 0.10, False, True),
    ("syn_glass_a", "glass", 0.031, 0.15, False, True),
    ("syn_glass_b", "glass", 0.040, 0.09, False, True),
    ("syn_mug_a", "mug", 0.040, 0.095, True, True),
    ("syn_mug_b", "mug", 0.036, 0.11, True, True),
    ("syn_plate_a", "plate", 0.120, 0.015, False, False),
    ("syn_plate_b", "plate", 0.100, 0.012, False, False),
)


def _grasps(shape: ObjectShape, n: int, rng: np.random.Generator):
    """Side grasps aimed at the axis, top grasps, and a quarter of uniform poses."""
    height = float(shape.extents_m[2])
    radius = float(shape.band_radius_m.max())
    poses = np.zeros((n, 7))
    kind = rng.choice(["side", "top", "uniform"], size=n, p=[0.5, 0.25, 0.25])
    for i, k in enumerate(kind):
        theta = rng.uniform(0, 2 * np.pi)
        inward = -np.array([np.cos(theta), np.sin(theta), 0.0])
        if k == "side":
            depth = rng.uniform(-0.01, 0.03)
            centre = np.array([*shape.axis_xy, rng.uniform(0.0, 1.1 * height)])
            position = centre - inward * (radius - depth)
            tilt = rng.uniform(-0.9, 0.9)
            approach = inward * np.cos(tilt) + np.array([0, 0, -np.sin(tilt)])
        elif k == "top":
            position = np.array([*(shape.axis_xy + rng.normal(0, radius / 2, 2)), height])
            approach = np.array([0.0, 0.0, -1.0]) + rng.normal(0, 0.2, 3)
        else:
            low = np.array([*(shape.axis_xy - radius - 0.03), 0.0])
            high = np.array([*(shape.axis_xy + radius + 0.03), height + 0.03])
            poses[i] = [*rng.uniform(low, high), *Rotation.random(random_state=rng).as_quat()]
            continue
        approach /= np.linalg.norm(approach)
        helper = np.cross(approach, rng.normal(size=3))
        closing = helper / np.linalg.norm(helper)
        matrix = np.column_stack([closing, np.cross(approach, closing), approach])
        poses[i] = [*position, *Rotation.from_matrix(matrix).as_quat()]
    return poses, np.where(kind == "uniform", "uniform", "antipodal")


def rule_labels(cols: pd.DataFrame) -> dict[str, np.ndarray]:
    """The rules of the module docstring on :func:`grasp_columns`' columns."""
    lift = (
        (cols["width_m"] >= 0.01)
        & (cols["width_m"] <= cols["stroke_m"] - 0.005)
        & (cols["z"] > 0.02)
        & (cols["weight_torque_nm"] < 0.25 * cols["finger_force_n"] / 16.0)
    ).to_numpy()
    clear_of_mouth = (cols["opening_radial_frac"] > 1.3) | (cols["opening_height_m"] < -0.02)
    pour = lift & (cols["has_opening"] > 0).to_numpy() & clear_of_mouth.to_numpy()
    push = lift & (np.abs(cols["approach_down"]) < np.sin(np.pi / 4)).to_numpy()
    return {"lift": lift, "pour": pour, "push": push}


def robust_rule_labels(
    shapes: list[ObjectShape],
    poses: np.ndarray,
    index: np.ndarray,
    trials: int,
    seed: int = 0,
    hands: list[HandFigures] | None = None,
    hand_index: np.ndarray | None = None,
) -> tuple[dict[str, dict[str, np.ndarray]], dict]:
    """The rules in ``trials`` perturbed worlds (``generate --perturb``'s columns) and the
    ``sim`` config that holds their settings; grasps ordered by (object, hand)."""
    from graspsim.config import PerturbationConfig
    from graspsim.sim.perturb import draw

    hands = hands or [HandFigures.of_spec(DEFAULT_GRIPPER)]
    hand_index = np.zeros(len(poses), dtype=int) if hand_index is None else hand_index
    config = PerturbationConfig(trials=trials, seed=seed)
    outcomes: dict[str, list[np.ndarray]] = {}
    for k in range(trials):
        world = draw(config, k)
        moved = np.array([world.executed_pose(pose) for pose in poses])
        cols = pd.concat(
            [
                grasp_columns(shape, moved[(index == i) & (hand_index == h)], hand)
                for i, shape in enumerate(shapes)
                for h, hand in enumerate(hands)
                if np.any((index == i) & (hand_index == h))
            ],
            ignore_index=True,
        )
        for action, valid in rule_labels(cols).items():
            outcomes.setdefault(action, []).append(valid)
    robust = {}
    for action, worlds in outcomes.items():
        table = np.column_stack(worlds)
        successes = table.sum(axis=1)
        robust[action] = {
            "trials": np.full(len(poses), trials, dtype=np.int16),
            "successes": successes.astype(np.int16),
            "valid": successes >= config.valid_threshold * trials,
            "outcomes": table,
        }
    return robust, {"perturbation": {"trials": trials, "seed": seed}}


def make_dataset(
    grasps_per_object: int = 60,
    seed: int = 0,
    objects=OBJECTS,
    perturb: int = 0,
    grippers: tuple[str, ...] = ("tiago",),
) -> SyntheticDataset:
    """The synthetic dataset: ``grasps_per_object`` grasps of each object by each of
    ``grippers``, rule labels; with ``perturb`` K > 0, robust labels over K perturbed worlds
    too (module docstring)."""
    from graspsim.assets.grippers import get_gripper

    rng = np.random.default_rng(seed)
    records = [primitive_object(*spec) for spec in objects]
    shapes = [ObjectShape.from_dataset_object(record) for record in records]
    hands = [HandFigures.of_spec(get_gripper(name)) for name in grippers]
    poses, index, hand_index, widths, samplers, columns = [], [], [], [], [], []
    for i, shape in enumerate(shapes):
        for h, hand in enumerate(hands):
            p, sampler = _grasps(shape, grasps_per_object, rng)
            cols = grasp_columns(shape, p, hand)
            poses.append(p)
            index.append(np.full(len(p), i))
            hand_index.append(np.full(len(p), h))
            widths.append(np.where(sampler == "uniform", np.nan, cols["width_m"]))
            samplers.append(sampler)
            columns.append(cols)
    labels = rule_labels(pd.concat(columns, ignore_index=True))
    reasons = {a: np.where(v, "valid", "rule") for a, v in labels.items()}
    all_poses, object_index = np.vstack(poses), np.concatenate(index)
    all_hands = np.concatenate(hand_index).astype(np.int64)
    robust, sim = (
        robust_rule_labels(shapes, all_poses, object_index, perturb, seed, hands, all_hands)
        if perturb
        else ({}, {})
    )
    return SyntheticDataset(
        actions=list(labels),
        objects=records,
        poses=all_poses,
        object_index=object_index,
        width_m=np.concatenate(widths),
        sampler=np.concatenate(samplers),
        labels=labels,
        reasons=reasons,
        seed=seed,
        config={"sim": sim} if sim else {},
        robust=robust,
        gripper_names=list(grippers),
        gripper_index=all_hands,
    )
