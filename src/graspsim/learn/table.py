"""The learning table: one row per (grasp, action) of a dataset, with every feature column.

Rows carry their groups (``grasp``, ``object``, ``family``) so that splits can keep a grasp, an
object or a family on one side, and the label (``valid``) with the physics' reason. Both feature
schemas are computed once; a schema picks its columns.

Which actions are rows: every action of the dataset, ``lift`` included. The paper's F covers the
five actions; ``lift`` is the stability label every other action builds on (an action is rolled
out only from a grasp that held the object up), so F learning it too lets ``graspsim label
--action lift`` ask for stable grasps and lets the application phase require a stable grasp for
every action; it is reported per action beside the five.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from graspsim.errors import InputError
from graspsim.learn.features import action_rows, grasp_columns
from graspsim.learn.shape import ObjectShape


@dataclass(frozen=True)
class LabelledTable:
    """(grasp, action) rows of a dataset; ``rows`` has ``grasp object family action valid``."""

    rows: pd.DataFrame
    actions: tuple[str, ...]
    sha256: str

    @classmethod
    def from_dataset(cls, ds, actions: Sequence[str] | None = None) -> LabelledTable:
        """Rows of a dataset opened with :func:`graspsim.dataset.open` (or anything shaped so)."""
        wanted = tuple(ds.actions if actions is None else actions)
        unknown = [a for a in wanted if a not in ds.actions]
        if unknown:
            raise InputError(
                f"the dataset has no labels for {', '.join(unknown)} "
                f"(it has {', '.join(ds.actions)})"
            )
        poses = np.asarray(ds.poses, dtype=float)
        object_index = np.asarray(ds.object_index, dtype=int)
        if len(poses) == 0:
            raise InputError("the dataset holds no grasps")
        parts = []
        for index, obj in enumerate(ds.objects):
            where = np.flatnonzero(object_index == index)
            if where.size == 0:
                continue
            shape = ObjectShape.from_dataset_object(obj)
            grasps = grasp_columns(shape, poses[where])
            grasps.insert(0, "grasp", where)
            grasps.insert(1, "object", obj.name)
            grasps.insert(2, "family", obj.family)
            parts.append(grasps)
        grasps = pd.concat(parts, ignore_index=True).sort_values("grasp", ignore_index=True)
        rows = action_rows(grasps, wanted)
        ids = rows["grasp"].to_numpy()
        rows["valid"] = np.zeros(len(rows), dtype=bool)
        rows["reason"] = ""
        for action in wanted:
            mask = (rows["action"] == action).to_numpy()
            rows.loc[mask, "valid"] = np.asarray(ds.labels[action], dtype=bool)[ids[mask]]
            rows.loc[mask, "reason"] = np.asarray(ds.reasons[action]).astype(str)[ids[mask]]
        return cls(rows=rows, actions=wanted, sha256=str(ds.sha256))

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
        digest = hashlib.sha256("+".join(t.sha256 for t in tables).encode()).hexdigest()
        return cls(rows=rows, actions=actions, sha256=digest)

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
        return LabelledTable(rows=rows, actions=keep, sha256=self.sha256)

    @property
    def objects(self) -> list[str]:
        return sorted(self.rows["object"].unique())

    @property
    def families(self) -> list[str]:
        return sorted(self.rows["family"].unique())

    @property
    def labels(self) -> np.ndarray:
        return self.rows["valid"].to_numpy(dtype=int)
