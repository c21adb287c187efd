"""The hand world: kitchen + one object on a free joint + the floating gripper, compiled once.

A :class:`TrialWorld` is built per object and reused for every grasp of that object: a trial
only rewrites the gripper's mount pose in the model and resets ``MjData`` to the settled start
state. It also knows which geoms are whose, so contacts can be read by meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from graspsim.assets import gripper as gripper_model
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config
from graspsim.errors import ModelError
from graspsim.frames import matrix_to_pose7, pose7_to_matrix, quat_wxyz_to_xyzw
from graspsim.scene.kitchen import OBJECT_SPOT, add_object, compile_model, kitchen_arena

HAND = "floating_gripper/"
FINGERS = HAND + gripper_model.PREFIX
PARKED_POSITION = np.array([0.0, 0.0, 2.0])  # far above the table: out of the way while settling


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ModelError(f"trial model has no {kind.name[6:].lower()} {name!r}")
    return index


@dataclass
class TrialWorld:
    """A compiled trial scene and the ids a trial needs."""

    record: ObjectRecord
    config: Config
    model: mujoco.MjModel
    particle_radius_m: float = 0.0
    data: mujoco.MjData = field(init=False)
    last_schedule: Any = field(init=False, default=None)  # the last action rollout's schedule

    def __post_init__(self) -> None:
        m, obj, body, geom = (
            self.model,
            mujoco.mjtObj,
            mujoco.mjtObj.mjOBJ_BODY,
            mujoco.mjtObj.mjOBJ_GEOM,
        )
        self.object_body = _id(m, body, f"{self.record.name}/object")
        # The free joint sits on the attachment frame, the object body at identity inside it.
        joint = m.body_jntadr[m.body_parentid[self.object_body]]
        if joint < 0 or m.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            raise ModelError(f"object {self.record.name!r} is not on a free joint")
        self.object_qpos = slice(m.jnt_qposadr[joint], m.jnt_qposadr[joint] + 7)
        self.object_dof = slice(m.jnt_dofadr[joint], m.jnt_dofadr[joint] + 6)
        self.mount_body = _id(m, body, HAND + gripper_model.MOUNT_BODY)
        self.hand_body = _id(m, body, HAND + gripper_model.HAND_BODY)
        self.grasp_site = _id(m, obj.mjOBJ_SITE, FINGERS + gripper_model.GRASP_SITE)
        self.mount_actuators = np.array(
            [_id(m, obj.mjOBJ_ACTUATOR, HAND + n) for n in gripper_model.MOUNT_JOINTS]
        )
        self.finger_actuators = np.array(
            [_id(m, obj.mjOBJ_ACTUATOR, FINGERS + n) for n in gripper_model.FINGER_ACTUATORS]
        )
        mount_joints = [_id(m, obj.mjOBJ_JOINT, HAND + n) for n in gripper_model.MOUNT_JOINTS]
        self.mount_qpos = np.array([m.jnt_qposadr[j] for j in mount_joints])
        finger_joints = [_id(m, obj.mjOBJ_JOINT, FINGERS + n) for n in gripper_model.FINGER_JOINTS]
        self.finger_qpos = np.array([m.jnt_qposadr[j] for j in finger_joints])
        self.left_pad, self.right_pad = (_id(m, geom, FINGERS + p) for p in gripper_model.PADS)
        self.table_geom = _id(m, geom, "table")
        body_of_geom = m.geom_bodyid
        hand_bodies = {b for b in range(m.nbody) if self._is_under(b, self.mount_body)}
        self.is_gripper_geom = np.array([body_of_geom[g] in hand_bodies for g in range(m.ngeom)])
        self.is_object_geom = (body_of_geom == self.object_body) & (m.geom_contype > 0)
        self.particle_bodies = np.array(
            [b for b in range(m.nbody) if m.body(b).name.startswith("particle_")], dtype=int
        )
        self.is_particle_geom = np.isin(body_of_geom, self.particle_bodies)
        self.data = mujoco.MjData(m)
        self.start_state = self._settled_start_state()

    def _is_under(self, body: int, ancestor: int) -> bool:
        while body > 0:
            if body == ancestor:
                return True
            body = self.model.body_parentid[body]
        return False

    @classmethod
    def build(
        cls, record: ObjectRecord, config: Config = DEFAULT, *, contents: bool = True
    ) -> TrialWorld:
        """Compile the kitchen with ``record``, the floating gripper and (for a container with
        ``contents``) its particles, and settle it."""
        from graspsim.sim.contents import add_particles, place_contents

        arena = kitchen_arena(config)
        add_object(arena, record, config)
        arena.attach(gripper_model.floating_gripper_mjcf(config.physics))
        fill = place_contents(record, config.contents, config.contents.count) if contents else None
        if fill is not None:
            add_particles(arena, fill, OBJECT_SPOT)
        radius = fill.radius_m if fill is not None else 0.0
        return cls(record, config, compile_model(arena), particle_radius_m=radius)

    # ------------------------------------------------------------------ state

    def _settled_start_state(self) -> np.ndarray:
        """The object at rest on the table with the gripper parked far above, fingers open."""
        m, d = self.model, self.data
        self.park_gripper()
        mujoco.mj_resetData(m, d)
        d.ctrl[self.finger_actuators] = gripper_model.OPEN_CTRL
        d.qpos[self.finger_qpos] = gripper_model.OPEN_CTRL
        mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, nstep=int(round(self.config.trial.object_settle_s / m.opt.timestep)))
        d.qvel[:] = 0.0
        d.time = 0.0
        return self.get_state()

    def park_gripper(self) -> None:
        self.model.body_pos[self.mount_body] = PARKED_POSITION
        self.model.body_quat[self.hand_body] = [1.0, 0.0, 0.0, 0.0]

    def get_state(self) -> np.ndarray:
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def set_state(self, state: np.ndarray) -> None:
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ frames

    def object_pose_world(self) -> np.ndarray:
        """4x4 ``T_world_object`` of the current state."""
        q = self.data.qpos[self.object_qpos]
        return pose7_to_matrix(np.concatenate([q[:3], quat_wxyz_to_xyzw(q[3:])]))

    def grasp_pose_world(self) -> np.ndarray:
        """4x4 ``T_world_grasp`` of the gripper's grasp site now."""
        transform = np.eye(4)
        transform[:3, :3] = self.data.site_xmat[self.grasp_site].reshape(3, 3)
        transform[:3, 3] = self.data.site_xpos[self.grasp_site]
        return transform

    def start_object_pose_world(self) -> np.ndarray:
        """``T_world_object`` of the settled start state."""
        mujoco.mj_setState(
            self.model, self.data, self.start_state, mujoco.mjtState.mjSTATE_INTEGRATION
        )
        mujoco.mj_kinematics(self.model, self.data)
        return self.object_pose_world()

    def place_gripper(self, grasp_world: np.ndarray) -> None:
        """Put the grasp frame (4x4, world) at the mount: joint offsets then move from there."""
        gripper_model.set_floating_gripper_pose(self.model, matrix_to_pose7(grasp_world), HAND)

    # ------------------------------------------------------------------ contacts

    @property
    def n_particles(self) -> int:
        return len(self.particle_bodies)

    def particle_positions(self) -> np.ndarray:
        """World positions of the particles now, shape (n, 3)."""
        return self.data.xpos[self.particle_bodies]

    def particles_in_object(self) -> np.ndarray:
        """Which particles are inside the object's bounding box (object frame), shape (n,)."""
        if not self.n_particles:
            return np.zeros(0, dtype=bool)
        world_to_object = np.linalg.inv(self.object_pose_world())
        local = self.particle_positions() @ world_to_object[:3, :3].T + world_to_object[:3, 3]
        lower, upper = self.record.mesh.bounds
        return np.all((local >= lower) & (local <= upper), axis=1)

    def pad_gap(self) -> float:
        return gripper_model.pad_gap(self.model, self.data, FINGERS)

    def contact_summary(self) -> dict[str, float]:
        """Counts of pad-object and gripper-table contacts, and the deepest gripper penetration."""
        d = self.data
        n = d.ncon
        if n == 0:
            return {"left": 0, "right": 0, "table": 0, "other": 0, "penetration": 0.0}
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        dist = d.contact.dist[:n]
        obj1, obj2 = self.is_object_geom[g1], self.is_object_geom[g2]
        grip1, grip2 = self.is_gripper_geom[g1], self.is_gripper_geom[g2]
        with_object = obj1 | obj2
        left = int(np.sum(with_object & ((g1 == self.left_pad) | (g2 == self.left_pad))))
        right = int(np.sum(with_object & ((g1 == self.right_pad) | (g2 == self.right_pad))))
        table = int(np.sum((grip1 | grip2) & ((g1 == self.table_geom) | (g2 == self.table_geom))))
        gripper_any = grip1 | grip2
        other = int(np.sum(gripper_any & with_object)) - left - right
        depth = -dist[gripper_any]
        return {
            "left": left,
            "right": right,
            "table": table,
            "other": other,
            "penetration": float(depth.max()) if depth.size else 0.0,
        }

    def object_touches_table(self) -> bool:
        d = self.data
        n = d.ncon
        if n == 0:
            return False
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        table = (g1 == self.table_geom) | (g2 == self.table_geom)
        return bool(np.any(table & (self.is_object_geom[g1] | self.is_object_geom[g2])))

    def gripper_contact_extremes(self) -> tuple[int, float]:
        """(gripper-table contact count, deepest gripper penetration in m) of the current state."""
        d = self.data
        n = d.ncon
        if n == 0:
            return 0, 0.0
        contact = d.contact
        g1, g2 = contact.geom1[:n], contact.geom2[:n]
        gripper = self.is_gripper_geom[g1] | self.is_gripper_geom[g2]
        if not gripper.any():
            return 0, 0.0
        table = int(np.sum(gripper & ((g1 == self.table_geom) | (g2 == self.table_geom))))
        return table, float(-contact.dist[:n][gripper].min())

    def open_gripper_collides(self, grasp_world: np.ndarray, depth_m: float) -> bool:
        """Does the open gripper at ``grasp_world`` overlap the object, the table or a prop?"""
        m, d = self.model, self.data
        self.place_gripper(grasp_world)
        mujoco.mj_setState(m, d, self.start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        d.qpos[self.mount_qpos] = 0.0
        d.qpos[self.finger_qpos] = gripper_model.OPEN_CTRL
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        n = d.ncon
        if n == 0:
            return False
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        involves_gripper = self.is_gripper_geom[g1] ^ self.is_gripper_geom[g2]
        # Contents are not obstacles: a finger may dip into a cup's "liquid".
        solid = ~(self.is_particle_geom[g1] | self.is_particle_geom[g2])
        return bool(np.any(involves_gripper & solid & (d.contact.dist[:n] < -depth_m)))


def object_to_world(world: TrialWorld, pose7_object: np.ndarray) -> np.ndarray:
    """``T_world_grasp = T_world_object(start) @ T_object_grasp``."""
    return world.start_object_pose_world() @ pose7_to_matrix(pose7_object)


__all__ = ["TrialWorld", "object_to_world"]
