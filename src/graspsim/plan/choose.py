"""Which grasps the arm tries, best first: the learned vote's ranking, or verified samples.

- **With a model** (the paper's application phase): ``n`` antipodal grasps are sampled and the
  vote of the three chosen classifiers filters and ranks them for the action
  (:func:`graspsim.learn.apply.rank_grasps`: valid by at least two of three, and by the lift's
  vote where the model learnt it; best mean ``P(valid)`` first). The arm takes them in that
  order, trusting the vote.
- **Without a model**: ``n`` antipodal grasps are sampled and taken in the order the robot
  reaches them most naturally (:func:`reach_order`: approach axis along the horizontal line
  from the robot's base to the grasp first, grasps approached from the far side last); a grasp
  is used only once physics confirms it, i.e. the floating gripper's label of the grasp for
  the action is valid (:func:`graspsim.sim.label.label_in_world`). Labelling costs seconds and
  planning a fraction of one, so the arm plans each grasp first and the floating gripper
  verifies only the ones the arm can carry out (:class:`FloatingLabels`, cached).

Both are sampled in the floating gripper's trial world, where the object stands as it does in
the dataset (unturned); grasps are in the object frame, so they apply to the arm world
whatever the object's yaw there.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, GripperSpec
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError
from graspsim.sampling import sample_grasps
from graspsim.scene.hand_world import TrialWorld
from graspsim.sim.actions.base import Planner
from graspsim.sim.results import ActionResult, LabelResult, Verdict


@dataclass
class Candidate:
    """A grasp (pose7, object frame), where it came from and the vote's score if ranked."""

    pose: np.ndarray
    source: str  # "model", "sampled" or "given"
    score: float | None = None

    @property
    def needs_verification(self) -> bool:
        return self.source == "sampled"


class FloatingLabels:
    """The floating ``gripper``'s labels of grasps of one object, simulated once each (the
    hand the arm carries: its grasps are sampled, and verified, for that hand)."""

    def __init__(
        self, record: ObjectRecord, config: Config = DEFAULT, gripper: GripperSpec = DEFAULT_GRIPPER
    ) -> None:
        self.record, self.config, self.gripper = record, config, gripper
        self._world: TrialWorld | None = None
        self._cache: dict[tuple[bytes, str], LabelResult] = {}
        self._confirmed: dict[tuple[bytes, str, Hashable], ActionResult] = {}

    @property
    def world(self) -> TrialWorld:
        if self._world is None:
            self._world = TrialWorld.build(self.record, self.config, gripper=self.gripper)
        return self._world

    def label(self, pose: np.ndarray, action: str) -> LabelResult:
        """The floating gripper's labels of the grasp for the lift and ``action``.

        One world serves every grasp: a label depends on the grasp alone, not on the order
        candidates come in (tests/test_fidelity.py).
        """
        from graspsim.sim.label import label_in_world

        key = (np.asarray(pose, dtype=float).tobytes(), action)
        if key not in self._cache:
            pose = np.asarray(pose, float)
            self._cache[key] = label_in_world(self.world, pose, [action])
        return self._cache[key]

    def confirm(
        self, pose: np.ndarray, action: str, planner: Planner, key: Hashable
    ) -> ActionResult:
        """The floating gripper's verdict on one exact motion of ``action``: its lift of the
        grasp (:meth:`label` for ``lift``), then ``planner``'s schedule rolled out from the
        lifted snapshot and judged by the action's judge (``lift_failed`` when the lift held
        nothing). The arm asks this for the variant it will carry out, as slow as it will
        carry it out (``key`` names that motion in the cache)."""
        from graspsim.sim.actions import ACTIONS
        from graspsim.sim.actions.base import rollout_and_judge

        cache_key = (np.asarray(pose, dtype=float).tobytes(), action, key)
        if cache_key not in self._confirmed:
            lift = self.label(pose, "lift").lift
            if not lift.held:
                result = ActionResult(Verdict(False, "lift_failed"))
            else:
                result = rollout_and_judge(planner, ACTIONS[action].judge, self.world, lift)
            self._confirmed[cache_key] = result
        return self._confirmed[cache_key]


def sampled_candidates(labels: FloatingLabels, count: int, seed: int) -> list[Candidate]:
    """``count`` antipodal grasps in the sampler's order, to be verified before use."""
    grasps = sample_grasps(
        labels.record, count, seed=seed, config=labels.config, world=labels.world
    )
    if len(grasps) == 0:
        raise InputError(f"no collision-free grasp of {labels.record.name!r} was found")
    return [Candidate(pose, "sampled") for pose in grasps.poses]


def reach_order(
    candidates: list[Candidate], object_world: np.ndarray, base_xy: np.ndarray
) -> list[Candidate]:
    """``candidates`` sorted by ``-a . u``: ``a`` the grasp's approach axis in the world, ``u``
    the horizontal unit vector from the robot's base to the grasp point (stable)."""

    def key(candidate: Candidate) -> float:
        from graspsim.plan.goals import grasp_world

        grasp = grasp_world(object_world, candidate.pose)
        towards = grasp[:2, 3] - np.asarray(base_xy)
        return -float(np.dot(grasp[:2, 2], towards / np.linalg.norm(towards)))

    return sorted(candidates, key=key)


def load_vote(model_dir: str | Path):
    """The trained model in ``model_dir`` (InputError when it cannot be read)."""
    from graspsim.learn.persist import load_model

    return load_model(Path(model_dir))


def ranked_candidates(
    model: Any, labels: FloatingLabels, action: str, count: int, seed: int
) -> list[Candidate]:
    """Grasps the vote calls valid for ``action``, best score first (at most ``count``)."""
    from graspsim.learn.apply import rank_grasps

    ranked = rank_grasps(
        model, labels.record, action, n=count, top=count, seed=seed, world=labels.world
    )
    return [
        Candidate(np.asarray(grasp["pose"], dtype=float), "model", float(grasp["score"]))
        for grasp in ranked["grasps"]
    ]
