"""The hands of a dataset as the exports describe them: names, opening, and where the contact
centre lies in each format's gripper frame."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from graspsim.dataset import reader
from graspsim.dataset.export.frames import ACRONYM_CONTACT_OFFSET_M, hand_contact_offset
from graspsim.dataset.export.source import ACRONYM_HAND_NAMES, GRASPGEN_HAND_NAMES


@dataclass(frozen=True, eq=False)
class Hand:
    """Hand ``index`` of ``dataset``."""

    dataset: reader.Dataset
    index: int

    @property
    def name(self) -> str:
        return self.dataset.grippers[self.index].name

    @property
    def max_opening_m(self) -> float:
        stored = self.dataset.grippers[self.index]
        return float(stored.figures.get("max_opening_m", stored.spec["max_opening_m"]))

    @property
    def acronym_name(self) -> str:
        """``gripper/type``: ACRONYM's ``panda`` for the Franka hand, else graspsim's name."""
        return ACRONYM_HAND_NAMES.get(self.name, self.name)

    @property
    def graspgen_name(self) -> str:
        """GraspGen's gripper name (``franka_panda``, ``robotiq_2f_85``), else graspsim's."""
        return GRASPGEN_HAND_NAMES.get(self.name, self.name)

    @property
    def acronym_contact(self) -> np.ndarray:
        """The contact centre in ACRONYM's gripper frame: the Franka offset, for every hand."""
        return np.array([0.0, 0.0, ACRONYM_CONTACT_OFFSET_M])

    @cached_property
    def graspgen_contact(self) -> np.ndarray:
        """The contact centre in GraspGen's base-link frame: the pad centre seen from the
        hand's own flange (compiled from the model stored in the file)."""
        spec = self.dataset.gripper(self.index)
        return hand_contact_offset(spec.mjcf_path, spec.grasp_site, spec.mount_site)
