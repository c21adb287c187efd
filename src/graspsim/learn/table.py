"""The learning table: one row per (grasp, action) of a dataset, with every feature column.

Rows carry their groups (``grasp``, ``object``, ``family``, ``gripper``) so that splits can keep
a grasp, an object, a family or a hand on one side, and the label (``valid``) with the physics'
reason. Both feature schemas are computed once; a schema picks its columns.

``gripper`` is the name of the hand that made and labelled the row's grasp
(``grasps/gripper_index`` into the file's ``grippers`` table); a file made before hands were
stored is TIAGo's throughout, as its reader says. Each row's hand columns (and its closing width
against the stroke) are that hand's (:class:`~graspsim.learn.features.HandFigures`, read from
the file's stored spec and measured figures, so a file's hands need not be installed here);
``LabelledTable.hands`` keeps each hand's figures for the model card.

Which actions are rows: every action of the dataset, ``lift`` included. The paper's F covers the
five actions; ``lift`` is the stability label every other action builds on (an action is rolled
out only from a grasp that held the object up), so F learning it too lets ``graspsim label
--action lift`` ask for stable grasps and lets the application phase require a stable grasp for
every action; it is reported per action beside the five.

Which label is ``valid`` (the ``target``): ``nominal``, the physics label of the grasp as asked
(``labels/<action>``), or ``robust``, whether the grasp's success rate over the K perturbed
worlds of ``generate --perturb K`` reaches the file's ``perturbation.valid_threshold``
(``robust/<action>/valid``). Whatever the target, the rows of a file with robust columns carry
both labels (``nominal_valid``, ``robust_valid``) and the rate's ``robust_trials`` and
``robust_successes``, so a model trained on one target can be scored against the other.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from graspsim.config import Config
from graspsim.errors import InputError
from graspsim.learn.features import HandFigures, action_rows, grasp_columns
from graspsim.learn.shape import ObjectShape

TARGETS = ("nominal", "robust")


@dataclass(frozen=True)
class LabelledTable:
    """(grasp, action) rows of a dataset; ``rows`` has ``grasp object family gripper action
    valid``; ``valid`` is the ``target``'s label; ``valid_threshold``: the robust labels' rate
    threshold; ``hands``: the figures of each hand in ``rows["gripper"]``, by name."""

    rows: pd.DataFrame
    actions: tuple[str, ...]
    sha256: str
    target: str = "nominal"
    valid_threshold: float = 0.8
    hands: tuple[HandFigures, ...] = ()

    @classmethod
    def from_dataset(
        cls,
        ds,
        actions: Sequence[str] | None = None,
        target: str = "nominal",
        *,
        contact: bool = False,
    ) -> LabelledTable:
        """Rows of a dataset opened with :func:`graspsim.dataset.open` (or anything shaped so),
        ``valid`` being the ``target``'s label (``nominal`` or ``robust``); ``contact``: with
        the contact columns (the ``contact`` features)."""
        if target not in TARGETS:
            raise InputError(f"unknown target {target!r} (choose from {', '.join(TARGETS)})")
        wanted = _wanted_actions(ds, actions)
        poses = np.asarray(ds.poses, dtype=float)
        object_index = np.asarray(ds.object_index, dtype=int)
        if len(poses) == 0:
            raise InputError("the dataset holds no grasps")
        hands = dataset_hands(ds)
        gripper_index = getattr(ds, "gripper_index", None)
        gripper_index = (
            np.zeros(len(poses), dtype=int)
            if gripper_index is None
            else np.asarray(gripper_index, dtype=int)
        )
        parts = []
        for index, obj in enumerate(ds.objects):
            shape = None
            for h, hand in enumerate(hands):
                where = np.flatnonzero((object_index == index) & (gripper_index == h))
                if where.size == 0:
                    continue
                shape = shape or ObjectShape.from_dataset_object(obj)
                grasps = grasp_columns(shape, poses[where], hand, contact=contact)
                grasps.insert(0, "grasp", where)
                grasps.insert(1, "object", obj.name)
                grasps.insert(2, "family", obj.family)
                grasps.insert(3, "gripper", hand.name)
                parts.append(grasps)
        grasps = pd.concat(parts, ignore_index=True).sort_values("grasp", ignore_index=True)
        return cls._labelled(ds, action_rows(grasps, wanted), wanted, target, hands)

    @classmethod
    def from_dataset_views(
        cls, ds, actions: Sequence[str] | None = None, target: str = "nominal"
    ) -> LabelledTable:
        """Rows of the ``observed`` features (:mod:`graspsim.learn.observed`): one per (grasp,
        view, action) of a dataset with views whose view shows something between the grasp's
        pads, with the view's index (``view``) and camera (``camera``: head or shell)."""
        from graspsim.frames import pose7_to_matrix
        from graspsim.learn.observed import MIN_CLOSING_POINTS, observed_columns
        from graspsim.views.observation import Observation

        if target not in TARGETS:
            raise InputError(f"unknown target {target!r} (choose from {', '.join(TARGETS)})")
        wanted = _wanted_actions(ds, actions)
        if not getattr(ds, "has_views", False):
            raise InputError(
                "the observed features are learnt from views: generate the dataset with "
                "--views K (and --depth-noise default, the input F will see)"
            )
        poses = np.asarray(ds.poses, dtype=float)
        object_index = np.asarray(ds.object_index, dtype=int)
        gripper_index = np.asarray(ds.gripper_index, dtype=int)
        hands = dataset_hands(ds)
        parts = []
        for index, obj in enumerate(ds.objects):
            for view in range(ds.view_count(index)):
                arrays = ds.view(index, view)
                observation = Observation.from_arrays(arrays, f"view {view} of {obj.name}")
                T_world_object = np.asarray(arrays["T_world_object"], dtype=float)
                for h, hand in enumerate(hands):
                    where = np.flatnonzero((object_index == index) & (gripper_index == h))
                    if where.size == 0:
                        continue
                    T_world_grasp = T_world_object @ np.array(
                        [pose7_to_matrix(pose) for pose in poses[where]]
                    )
                    grasps = observed_columns(observation, T_world_grasp, hand)
                    seen = (grasps["closing_points"] >= MIN_CLOSING_POINTS).to_numpy()
                    grasps = grasps[seen].reset_index(drop=True)
                    grasps.insert(0, "grasp", where[seen])
                    grasps.insert(1, "object", obj.name)
                    grasps.insert(2, "family", obj.family)
                    grasps.insert(3, "gripper", hand.name)
                    grasps.insert(4, "view", view)
                    grasps.insert(5, "camera", str(arrays.get("camera", "")))
                    parts.append(grasps)
        if not parts or sum(len(p) for p in parts) == 0:
            raise InputError("no view shows any grasp of the dataset between the pads")
        grasps = pd.concat(parts, ignore_index=True).sort_values(
            ["grasp", "view"], ignore_index=True
        )
        return cls._labelled(ds, action_rows(grasps, wanted), wanted, target, hands)

    @classmethod
    def _labelled(
        cls, ds, rows: pd.DataFrame, wanted: tuple[str, ...], target: str, hands: list
    ) -> LabelledTable:
        """``rows`` (each with its ``grasp`` and ``action``) with the labels of the dataset."""
        ids = rows["grasp"].to_numpy()
        rows["nominal_valid"] = np.zeros(len(rows), dtype=bool)
        rows["reason"] = ""
        for action in wanted:
            mask = (rows["action"] == action).to_numpy()
            rows.loc[mask, "nominal_valid"] = np.asarray(ds.labels[action], dtype=bool)[ids[mask]]
            rows.loc[mask, "reason"] = np.asarray(ds.reasons[action]).astype(str)[ids[mask]]
        robust = getattr(ds, "robust", None) or {}
        if all(action in robust for action in wanted):
            _add_robust_columns(rows, robust, ids)
        elif target == "robust":
            missing = [a for a in wanted if a not in robust]
            raise InputError(
                f"the dataset has no robust labels for {', '.join(missing)}: generate it with "
                "`graspsim generate --perturb K` to train or evaluate against robust labels"
            )
        rows["valid"] = rows[f"{target}_valid"].to_numpy(dtype=bool)
        sim = Config.from_dict(dict(getattr(ds, "config", {}) or {}).get("sim", {}))
        present = set(rows["gripper"])
        return cls(
            rows=rows,
            actions=wanted,
            sha256=str(ds.sha256),
            target=target,
            valid_threshold=float(sim.perturbation.valid_threshold),
            hands=tuple(hand for hand in hands if hand.name in present),
        )

    @classmethod
    def concat(cls, tables: Sequence[LabelledTable]) -> LabelledTable:
        """One table of several datasets' rows (same actions); grasp ids are renumbered."""
        actions = tables[0].actions
        if any(t.actions != actions for t in tables):
            raise InputError("datasets with different actions cannot be learnt from together")
        parts, offset = [], 0
        for table in tables:
            rows = table.rows.copy()
            rows["grasp"] += offset
            offset = int(rows["grasp"].max()) + 1
            parts.append(rows)
        rows = pd.concat(parts, ignore_index=True)
        if rows.groupby("object")["family"].nunique().max() > 1:
            raise InputError("an object name stands for different families in these datasets")
        if len({(t.target, t.valid_threshold) for t in tables}) > 1:
            raise InputError(
                "datasets with different targets or robust thresholds cannot be joined"
            )
        hands: dict[str, HandFigures] = {}
        for hand in (h for t in tables for h in t.hands):
            if hand.name in hands and not hands[hand.name].same_as(hand):
                raise InputError(
                    f"the gripper name {hand.name!r} stands for different hands in these datasets"
                )
            hands.setdefault(hand.name, hand)
        digest = hashlib.sha256("+".join(t.sha256 for t in tables).encode()).hexdigest()
        return cls(
            rows, actions, digest, tables[0].target, tables[0].valid_threshold,
            tuple(hands.values()),
        )  # fmt: skip

    def single_class_actions(self) -> dict[str, str]:
        """Actions whose label never changes here (``{action: "0 of 40 valid"}``)."""
        found = {}
        for action, labels in self.rows.groupby("action", sort=False)["valid"]:
            valid = int(labels.sum())
            if valid in (0, len(labels)):
                found[action] = f"{valid} of {len(labels)} valid"
        return found

    def without_actions(self, dropped: Sequence[str]) -> LabelledTable:
        keep = tuple(a for a in self.actions if a not in set(dropped))
        rows = self.rows[self.rows["action"].isin(keep)].reset_index(drop=True)
        return LabelledTable(rows, keep, self.sha256, self.target, self.valid_threshold, self.hands)

    @property
    def has_robust(self) -> bool:
        """Whether the rows carry robust labels (a dataset from ``generate --perturb K``)."""
        return "robust_valid" in self.rows

    @property
    def objects(self) -> list[str]:
        return sorted(self.rows["object"].unique())

    @property
    def families(self) -> list[str]:
        return sorted(self.rows["family"].unique())

    @property
    def grippers(self) -> list[str]:
        """The hands of the rows, in the file's order."""
        return [hand.name for hand in self.hands]

    @property
    def labels(self) -> np.ndarray:
        return self.rows["valid"].to_numpy(dtype=int)


def _wanted_actions(ds, actions: Sequence[str] | None) -> tuple[str, ...]:
    wanted = tuple(ds.actions if actions is None else actions)
    unknown = [a for a in wanted if a not in ds.actions]
    if unknown:
        raise InputError(
            f"the dataset has no labels for {', '.join(unknown)} (it has {', '.join(ds.actions)})"
        )
    return wanted


def dataset_hands(ds) -> list[HandFigures]:
    """The figures of each hand of ``ds``, in ``gripper_index`` order.

    A dataset file's stored hands (``ds.grippers``: spec and the figures measured when it was
    made; the finger length measured now only where a file made before hands has none); else
    hands named by ``ds.gripper_names`` (the synthetic dataset's), looked up here; else TIAGo's.
    """
    from graspsim.assets.grippers import DEFAULT_GRIPPER, get_gripper

    stored = getattr(ds, "grippers", None)
    if stored:
        hands = []
        for hand in stored:
            spec = hand.spec
            length = hand.figures.get("finger_length_m")
            if length is None:  # a file made before hands were stored: TIAGo's, measured now
                hands.append(HandFigures.of_spec(hand.materialize()))
                continue
            hands.append(
                HandFigures(
                    str(spec["name"]),
                    float(spec["max_opening_m"]),
                    float(spec["finger_force_n"]),
                    tuple(float(v) for v in spec["pad_size_m"]),  # type: ignore[arg-type]
                    float(length),
                )
            )
        return hands
    names = getattr(ds, "gripper_names", None) or [DEFAULT_GRIPPER.name]
    return [HandFigures.of_spec(get_gripper(name)) for name in names]


def _add_robust_columns(rows: pd.DataFrame, robust: dict, ids: np.ndarray) -> None:
    """``robust_valid``, ``robust_trials``, ``robust_successes`` of each row's grasp and action."""
    rows["robust_valid"] = np.zeros(len(rows), dtype=bool)
    rows["robust_trials"] = np.zeros(len(rows), dtype=int)
    rows["robust_successes"] = np.zeros(len(rows), dtype=int)
    for action, columns in robust.items():
        mask = (rows["action"] == action).to_numpy()
        if not mask.any():
            continue
        for name in ("valid", "trials", "successes"):
            rows.loc[mask, f"robust_{name}"] = np.asarray(columns[name])[ids[mask]]
