"""What graspsim needs to know of a parallel gripper: a :class:`GripperSpec`.

A spec names the hand's MJCF and, in it, the finger joints and actuators, the two pad geoms and
the grasp site, and carries the figures that sampling, simulation, features and planning read
(the stroke, the squeeze, the pads, the palm). It is a value: pass it down, never import a
hand's constants.

Frames the MJCF must follow (the README's conventions):

- the model's root body is the flange (site ``mount_site``); the fingers hang along its -z;
- site ``grasp_site`` is the grasp frame: origin midway between the pad centres, +z the
  approach (palm out along the fingers), +x the closing direction (left pad to right pad),
  y = z x x;
- each pad is a box whose x axis is the closing axis; finger ctrl ``open_ctrl`` opens the hand,
  ``closed_ctrl`` closes it;
- the finger actuators (one per finger, or one driving both through a coupling, as the Franka
  hand and the Robotiq 2F-85 do) all take the same ctrl, in the units of the finger joints:
  ``open_ctrl`` is also the finger joints' position when open (a trial writes it into their
  ``qpos``), so any other joint of a linkage must sit at its open position at ``qpos0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dm_control import mjcf

from graspsim.assets.mjcf_compile import apply_contact, apply_physics
from graspsim.config import PhysicsConfig

# The namescope of a hand attached into a scene (dm_control names it after the root model):
# in any composed model the grasp site is ``gripper/<grasp_site>``, whatever the hand.
PREFIX = "gripper/"


@dataclass(frozen=True)
class GripperSpec:
    """A parallel gripper: its model, the names in it, and its figures (SI units)."""

    name: str
    mjcf_path: Path
    finger_joints: tuple[str, str]  # (left, right): the joints that ``open_ctrl`` positions
    finger_actuators: tuple[str, ...]  # (left, right), or one coupled servo; all take one ctrl
    pads: tuple[str, str]  # (left, right) box geoms
    grasp_site: str
    mount_site: str
    open_ctrl: float  # finger ctrl, fully open
    closed_ctrl: float  # finger ctrl, fully closed
    max_opening_m: float  # gap between the pads' inner faces, fully open (as measured)
    finger_force_n: float  # each pad's squeeze at the effort limit, on a 10 mm part (measured)
    pad_size_m: tuple[float, float, float]  # full box sizes: across, width, along the approach
    palm_behind_grasp_m: float  # the palm collider's centre behind the grasp origin (-approach)

    @property
    def pad_half_length_m(self) -> float:
        """Half the pads' length along the approach: contacts beyond it miss the pads."""
        return self.pad_size_m[2] / 2

    def mjcf(self, physics: PhysicsConfig | None = None) -> mjcf.RootElement:
        """The hand alone, its flange at the origin of its worldbody, with ``physics``' solver
        options and contact parameters (the ``collision`` default class). Attach it with
        ``site.attach(spec.mjcf())``: the flange then coincides with the site."""
        physics = physics or PhysicsConfig()
        root = mjcf.from_path(str(self.mjcf_path))
        root.model = PREFIX.rstrip("/")
        apply_physics(root, physics)
        apply_contact(root, physics)
        return root
