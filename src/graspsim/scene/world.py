"""What every compiled world with one object and a parallel gripper offers, whoever holds it.

The floating gripper's :class:`~graspsim.scene.hand_world.TrialWorld` and the TIAGo's
:class:`~graspsim.scene.arm_world.ArmWorld` are both an :class:`ObjectWorld`: the object on a
free joint, a gripper (its pads, its grasp site), the table, perhaps particles, and the readings
the trial and the action judges take of them (poses, contacts by meaning, particles), so that
both hands are judged by the same code. A world may hold more than one compiled model of its
scene (:class:`CompiledScene`); the readings are always of the active one.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from graspsim.assets.grippers import GripperSpec
from graspsim.assets.grippers.measure import pad_gap
from graspsim.assets.mjcf_compile import element_id as _id
from graspsim.assets.objects import ObjectRecord
from graspsim.config import Config
from graspsim.errors import ModelError


def _is_under(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False


# Geom roles, for counting contacts by meaning: nothing in particular, the object's colliders,
# the rest of the hand, the left pad, the right pad, the table.
_NONE, _OBJECT, _HAND, _LEFT, _RIGHT, _TABLE = range(6)
_ROLES = 6


@dataclass
class CompiledScene:
    """One compiled model of the world, its data, and which geoms and bodies are whose."""

    model: mujoco.MjModel
    data: mujoco.MjData
    is_gripper_geom: np.ndarray  # (ngeom,) bool
    is_object_geom: np.ndarray  # (ngeom,) bool, colliders only
    particle_bodies: np.ndarray  # body ids
    is_particle_geom: np.ndarray  # (ngeom,) bool
    geom_role: np.ndarray  # (ngeom,) int, one of the roles above

    @classmethod
    def of(
        cls, model: mujoco.MjModel, object_body: int, mount_body: int, pads: tuple[int, int],
        table: int,
    ) -> CompiledScene:  # fmt: skip
        owner = model.geom_bodyid
        hand = [b for b in range(model.nbody) if _is_under(model, b, mount_body)]
        particles = np.array(
            [b for b in range(model.nbody) if model.body(b).name.startswith("particle_")],
            dtype=int,
        )
        is_gripper = np.isin(owner, hand)
        is_object = (owner == object_body) & (model.geom_contype > 0)
        role = np.full(model.ngeom, _NONE)
        role[is_object], role[is_gripper] = _OBJECT, _HAND
        role[pads[0]], role[pads[1]], role[table] = _LEFT, _RIGHT, _TABLE
        return cls(
            model=model,
            data=mujoco.MjData(model),
            is_gripper_geom=is_gripper,
            is_object_geom=is_object,
            particle_bodies=particles,
            is_particle_geom=np.isin(owner, particles),
            geom_role=role,
        )


class ObjectWorld:
    """The object, the gripper and the table of a compiled scene, and what is read of them.

    A subclass calls :meth:`_bind` with its model, its hand and the hand's name prefix, sets
    ``self._active`` to the :class:`CompiledScene` being simulated, then calls
    :meth:`_settle_start`.
    """

    record: ObjectRecord
    config: Config
    gripper: GripperSpec
    _active: CompiledScene

    def _bind(
        self, model: mujoco.MjModel, record: ObjectRecord, gripper: GripperSpec, prefix: str
    ) -> None:
        """Look up the object's free joint, the gripper's site, fingers and pads, the table."""
        obj, body, geom = mujoco.mjtObj, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM
        m = model
        self.object_body = _id(m, body, f"{record.name}/object")
        # The free joint sits on the attachment frame, the object body at identity inside it.
        joint = m.body_jntadr[m.body_parentid[self.object_body]]
        if joint < 0 or m.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            raise ModelError(f"object {record.name!r} is not on a free joint")
        self.object_qpos = slice(m.jnt_qposadr[joint], m.jnt_qposadr[joint] + 7)
        self.object_dof = slice(m.jnt_dofadr[joint], m.jnt_dofadr[joint] + 6)
        self.gripper = gripper
        self.grasp_site = _id(m, obj.mjOBJ_SITE, prefix + gripper.grasp_site)
        self.finger_actuators = np.array(
            [_id(m, obj.mjOBJ_ACTUATOR, prefix + n) for n in gripper.finger_actuators]
        )
        finger_joints = [_id(m, obj.mjOBJ_JOINT, prefix + n) for n in gripper.finger_joints]
        self.finger_qpos = np.array([m.jnt_qposadr[j] for j in finger_joints])
        self.left_pad, self.right_pad = (_id(m, geom, prefix + p) for p in gripper.pads)
        self.table_geom = _id(m, geom, "table")
        self._gripper_prefix = prefix
        self._bounds = np.asarray(record.mesh.bounds)

    def _scene(self, model: mujoco.MjModel, hand_root: int) -> CompiledScene:
        """``model`` compiled for this world: the hand is ``hand_root``'s subtree."""
        pads = (self.left_pad, self.right_pad)
        return CompiledScene.of(model, self.object_body, hand_root, pads, self.table_geom)

    def _settle_start(self) -> None:
        self.start_state = self._settled_start_state()
        mujoco.mj_kinematics(self.model, self.data)
        self._start_object_pose = self.object_pose_world()

    def _settled_start_state(self) -> np.ndarray:
        raise NotImplementedError

    # ------------------------------------------------------------------ the active model

    @property
    def model(self) -> mujoco.MjModel:
        return self._active.model

    @property
    def data(self) -> mujoco.MjData:
        return self._active.data

    @property
    def is_gripper_geom(self) -> np.ndarray:
        return self._active.is_gripper_geom

    @property
    def is_object_geom(self) -> np.ndarray:
        return self._active.is_object_geom

    @property
    def particle_bodies(self) -> np.ndarray:
        return self._active.particle_bodies

    @property
    def is_particle_geom(self) -> np.ndarray:
        return self._active.is_particle_geom

    # ------------------------------------------------------------------ state and frames

    def get_state(self) -> np.ndarray:
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def set_state(self, state: np.ndarray) -> None:
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.model, self.data)

    def object_pose_world(self) -> np.ndarray:
        """4x4 ``T_world_object`` of the current state (from its free joint's qpos)."""
        q = self.data.qpos[self.object_qpos]
        transform = np.eye(4)
        rotation = np.empty(9)
        # MuJoCo's own conversion: called every tick, and scipy's costs 70 us a call.
        mujoco.mju_quat2Mat(rotation, q[3:] / np.linalg.norm(q[3:]))
        transform[:3, :3] = rotation.reshape(3, 3)
        transform[:3, 3] = q[:3]
        return transform

    def grasp_pose_world(self) -> np.ndarray:
        """4x4 ``T_world_grasp`` of the gripper's grasp site now."""
        transform = np.eye(4)
        transform[:3, :3] = self.data.site_xmat[self.grasp_site].reshape(3, 3)
        transform[:3, 3] = self.data.site_xpos[self.grasp_site]
        return transform

    def start_object_pose_world(self) -> np.ndarray:
        """``T_world_object`` of the settled start state (the state now is left alone)."""
        return self._start_object_pose.copy()

    def pad_gap(self) -> float:
        return pad_gap(self.model, self.data, self.gripper, self._gripper_prefix)

    # ------------------------------------------------------------------ particles, contacts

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
        transform = self.object_pose_world()
        # p_object = R^T (p_world - t), row-wise.
        local = (self.particle_positions() - transform[:3, 3]) @ transform[:3, :3]
        lower, upper = self._bounds
        return np.all((local >= lower) & (local <= upper), axis=1)

    def contact_summary(self) -> dict[str, float]:
        """Counts of pad-object and gripper-table contacts, and the deepest gripper penetration."""
        d = self.data
        n = d.ncon
        if n == 0:
            return {"left": 0, "right": 0, "table": 0, "other": 0, "penetration": 0.0}
        pairs = d.contact.geom[:n]  # (n, 2) geom ids
        # One count per unordered pair of roles (every tick of every rollout reads this).
        roles = self._active.geom_role[pairs]
        counts = np.bincount(roles.min(axis=1) * _ROLES + roles.max(axis=1), minlength=_ROLES**2)

        def pair(a: int, b: int) -> int:
            return int(counts[min(a, b) * _ROLES + max(a, b)])

        left, right = pair(_LEFT, _OBJECT), pair(_RIGHT, _OBJECT)
        table = pair(_HAND, _TABLE) + pair(_LEFT, _TABLE) + pair(_RIGHT, _TABLE)
        other = pair(_HAND, _OBJECT)
        depth = -d.contact.dist[:n][(roles >= _HAND).any(axis=1)]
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
