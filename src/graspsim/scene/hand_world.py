"""The hand world: kitchen + one object on a free joint + the floating gripper, compiled once.

A :class:`TrialWorld` is built per object and reused for every grasp of that object: a trial
only rewrites the gripper's mount pose in the model and resets ``MjData`` to the settled start
state. It also knows which geoms are whose, so contacts can be read by meaning.

Fidelity (``config.fidelity``). At ``reference`` a container's particles are simulated in every
rollout, in one model. At ``fast`` the world holds two compiled models of the same scene: a
*rigid* one, without particles, whose object carries their mass frozen in place
(:func:`~graspsim.scene.contents.rigid_load`), and a *contents* one with the particles. Trials and
the actions in which contents decide nothing run in the rigid model; :meth:`insert_contents`
moves the current state into the contents model, with the particles put back where they were
filled, at rest in the object's frame, when a rollout reaches the part where they matter (the
tilt of a pour, the carry of a serve), and :meth:`remove_contents` moves it back. Both models
name and number every body, joint, geom and actuator alike (the particles come last), so the
state of one is a prefix of the other's.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import mujoco
import numpy as np

from graspsim.assets.grippers import DEFAULT_GRIPPER, PREFIX, GripperSpec
from graspsim.assets.grippers import floating as floating_gripper
from graspsim.assets.objects import ObjectRecord
from graspsim.config import DEFAULT, Config, ContentsConfig
from graspsim.errors import ModelError
from graspsim.frames import matrix_to_pose7, pose7_to_matrix
from graspsim.scene import contents as filling
from graspsim.scene.contents import add_particles, rigid_load
from graspsim.scene.kitchen import add_object, compile_model, kitchen_arena
from graspsim.scene.staging import spawn_position_world
from graspsim.scene.world import CompiledScene, ObjectWorld, _id

HAND = "floating_gripper/"
FINGERS = HAND + PREFIX
PARKED_POSITION = np.array([0.0, 0.0, 2.0])  # far above the table: out of the way while settling


class TrialWorld(ObjectWorld):
    """A compiled trial scene (one or, at ``fast`` fidelity, two models) and the ids a trial
    needs. ``model``, ``data`` and the geom masks are those of the active model."""

    def __init__(
        self,
        record: ObjectRecord,
        config: Config,
        model: mujoco.MjModel,
        *,
        gripper: GripperSpec = DEFAULT_GRIPPER,
        contents_model: mujoco.MjModel | None = None,
        fill: Any = None,
        thinned: bool = False,
    ) -> None:
        self.record, self.config = record, config
        # The object frame's origin before settling (the staging's spot): particles fill there.
        self.spawn_position = spawn_position_world(record, config.staging)
        self._bind(model, record, gripper, FINGERS)
        obj, m = mujoco.mjtObj, model
        self.mount_body = _id(m, obj.mjOBJ_BODY, HAND + floating_gripper.MOUNT_BODY)
        self.hand_body = _id(m, obj.mjOBJ_BODY, HAND + floating_gripper.HAND_BODY)
        self.mount_actuators = np.array(
            [_id(m, obj.mjOBJ_ACTUATOR, HAND + n) for n in floating_gripper.MOUNT_JOINTS]
        )
        mount_joints = [_id(m, obj.mjOBJ_JOINT, HAND + n) for n in floating_gripper.MOUNT_JOINTS]
        self.mount_qpos = np.array([m.jnt_qposadr[j] for j in mount_joints])
        self._primary = self._scene(m, self.mount_body)
        self._contents = None
        if contents_model is not None:
            _check_prefix(m, contents_model)
            self._contents = self._scene(contents_model, self.mount_body)
        self._active = self._primary
        self.fill = fill  # the particles' fill (object frame), if any model carries them
        self.particle_radius_m = fill.radius_m if fill is not None else 0.0
        self._thinned = thinned  # the primary model's hulls have fewer vertices than the record's
        self.last_schedule: Any = None  # the last action rollout's schedule (for benchmarks)
        self.rollout_steps = 0  # physics steps of every action rollout so far
        self._collision_world: TrialWorld | None = None
        self._settle_start()

    @classmethod
    def build(
        cls,
        record: ObjectRecord,
        config: Config = DEFAULT,
        *,
        gripper: GripperSpec = DEFAULT_GRIPPER,
        contents: bool = True,
    ) -> TrialWorld:
        """Compile the kitchen with ``record``, the floating ``gripper`` and (for a container with
        ``contents``) its particles, as the fidelity asks (module docstring), and settle it.

        Loose contents (their surface would reach the rim at a tilt under
        ``fast.loose_spill_tilt_deg``: a pan's, a shallow bowl's) slosh and spill while the
        object is merely held, so they decide the lift too: such a world is simulated as the
        reference does at either fidelity.
        """
        fast = config.fidelity == "fast"
        fill = filling.place_contents(record, config.contents, config.contents.count)
        fill = fill if contents else None
        if fast and fill is not None:
            fast = filling.spill_tilt_deg(record, fill) >= config.fast.loose_spill_tilt_deg
        if not fast:
            model = _compile(record, config, gripper, fill, joints="free")
            return cls(record, config, model, gripper=gripper, fill=fill)
        settings = config.fast
        if fill is not None and settings.particle_count:
            fewer = _fewer_particles(config, settings.particle_count)
            fill = filling.place_contents(record, fewer, settings.particle_count)
        rigid = _compile(
            record,
            config,
            gripper,
            None,
            load=fill,
            max_hull_vertices=settings.rigid_max_hull_vertices,
        )
        full = None
        if fill is not None:
            full = _compile(
                record, config, gripper, fill, joints=settings.particle_joints,
                max_hull_vertices=settings.max_hull_vertices,
            )  # fmt: skip
        thinned = settings.rigid_max_hull_vertices is not None
        return cls(
            record, config, rigid, gripper=gripper, contents_model=full, fill=fill,
            thinned=thinned,
        )  # fmt: skip

    # ------------------------------------------------------------------ the active model

    @property
    def contents_separate(self) -> bool:
        """True when contents live in a model of their own (fast fidelity, a container)."""
        return self._contents is not None

    def insert_contents(self) -> None:
        """Move the current state into the contents model, particles filled and at rest in the
        object's frame (moving with it). A no-op where there is no separate contents model."""
        if self._contents is None or self._active is self._contents:
            return
        source, target = self._primary, self._contents
        # A clean slate: nothing of an earlier rollout (warm starts of the particles' dofs,
        # their last positions) may carry into this one.
        mujoco.mj_resetData(target.model, target.data)
        _copy_state_prefix(source, target)
        m, d = target.model, target.data
        transform = self.object_pose_world()
        points = self.fill.positions @ transform[:3, :3].T + transform[:3, 3]
        # Rigid motion of the object: v(p) = v_origin + w x (p - origin).
        velocity = source.data.qvel[self.object_dof]
        omega = transform[:3, :3] @ velocity[3:]
        moving = velocity[:3] + np.cross(omega, points - transform[:3, 3])
        for body, point, speed in zip(target.particle_bodies, points, moving, strict=True):
            joint = m.body_jntadr[body]
            qpos, dof = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
            if m.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
                d.qpos[qpos : qpos + 7] = [*point, 1.0, 0.0, 0.0, 0.0]
                d.qvel[dof : dof + 6] = [*speed, 0.0, 0.0, 0.0]
            else:  # three world-axis slides, displacements from the body's rest position
                d.qpos[qpos : qpos + 3] = point - m.body_pos[body]
                d.qvel[dof : dof + 3] = speed
        mujoco.mj_forward(m, d)
        self._active = target

    def remove_contents(self) -> None:
        """Move the current state back into the rigid model (the particles are dropped)."""
        if self._contents is None or self._active is self._primary:
            return
        _copy_state_prefix(self._contents, self._primary)
        mujoco.mj_forward(self._primary.model, self._primary.data)
        self._active = self._primary

    def _activate_primary(self) -> None:
        self._active = self._primary

    def fill_settings(self) -> tuple[ContentsConfig, int]:
        """The contents settings and particle count that :meth:`build` filled this world with
        (fast fidelity's fewer, larger spheres where contents have a model of their own)."""
        count = self.config.fast.particle_count
        if self.contents_separate and count:
            return _fewer_particles(self.config, count), count
        return self.config.contents, self.config.contents.count

    def start(self) -> tuple[np.ndarray, np.ndarray]:
        """The settled start: ``(start_state, T_world_object)`` (for :meth:`restore_start`)."""
        return self.start_state.copy(), self._start_object_pose.copy()

    def restore_start(self, start: tuple[np.ndarray, np.ndarray]) -> None:
        """Put back a start taken by :meth:`start`, exactly."""
        self.start_state, self._start_object_pose = start[0].copy(), start[1].copy()

    def resettle(self) -> None:
        """Settle the start state again in the models as they are now (a perturbed world's
        masses, frictions and particle placement): the object comes to rest as it would."""
        self._settle_start()

    def scenes(self) -> list[CompiledScene]:
        """Every compiled model of this world, the primary first (a perturbed world changes
        them all alike)."""
        return self._scenes()

    def collision_world(self) -> TrialWorld:
        """The world whose colliders are the object's full hulls: this one, unless the fidelity
        thinned them (``fast.max_hull_vertices``). Collision checks that decide which grasps
        exist (sampling, the open gripper at the grasp pose) run there, so that both fidelities
        label the same grasps and judge their ``collision`` alike."""
        if not self._thinned:
            return self
        if self._collision_world is None:
            reference = replace(self.config, fidelity="reference")
            self._collision_world = TrialWorld.build(
                self.record, reference, gripper=self.gripper, contents=False
            )
        return self._collision_world

    # ------------------------------------------------------------------ state

    def _settled_start_state(self) -> np.ndarray:
        """The object at rest on the table with the gripper parked far above, fingers open."""
        self._activate_primary()
        m, d = self.model, self.data
        self.park_gripper()
        mujoco.mj_resetData(m, d)
        d.ctrl[self.finger_actuators] = self.gripper.open_ctrl
        d.qpos[self.finger_qpos] = self.gripper.open_ctrl
        mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, nstep=int(round(self.config.trial.object_settle_s / m.opt.timestep)))
        d.qvel[:] = 0.0
        d.time = 0.0
        return self.get_state()

    def park_gripper(self) -> None:
        for scene in self._scenes():
            scene.model.body_pos[self.mount_body] = PARKED_POSITION
            scene.model.body_quat[self.hand_body] = [1.0, 0.0, 0.0, 0.0]

    def _scenes(self) -> list[CompiledScene]:
        return [self._primary] + ([self._contents] if self._contents is not None else [])

    # ------------------------------------------------------------------ frames

    def set_state(self, state: np.ndarray) -> None:
        """Restore a state taken by :meth:`get_state` in the primary model (trials and their
        snapshots always are: contents are inserted only within a rollout)."""
        self._activate_primary()
        super().set_state(state)

    def place_gripper(self, grasp_world: np.ndarray) -> None:
        """Put the grasp frame (4x4, world) at the mount: joint offsets then move from there."""
        pose = matrix_to_pose7(grasp_world)
        for scene in self._scenes():
            floating_gripper.set_floating_gripper_pose(scene.model, pose, HAND)

    # ------------------------------------------------------------------ contacts

    def open_gripper_collides(self, grasp_world: np.ndarray, depth_m: float) -> bool:
        """Does the open gripper at ``grasp_world`` overlap the object, the table or a prop?"""
        self._activate_primary()
        m, d = self.model, self.data
        self.place_gripper(grasp_world)
        mujoco.mj_setState(m, d, self.start_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        d.qpos[self.mount_qpos] = 0.0
        d.qpos[self.finger_qpos] = self.gripper.open_ctrl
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


def _fewer_particles(config: Config, count: int) -> ContentsConfig:
    """The contents settings for ``count`` spheres of the same total volume as the reference's:
    the radius (and its bounds) grows by ``(n_ref / n) ** (1/3)``."""
    settings = config.contents
    grow = (settings.count / count) ** (1.0 / 3.0)
    return replace(
        settings, count=count, radius_fraction=grow * settings.radius_fraction,
        min_radius_m=grow * settings.min_radius_m, max_radius_m=grow * settings.max_radius_m,
    )  # fmt: skip


def _compile(
    record: ObjectRecord,
    config: Config,
    gripper: GripperSpec,
    fill: Any,
    *,
    joints: str = "free",
    load: Any = None,
    max_hull_vertices: int | None = None,
) -> mujoco.MjModel:
    """The kitchen, the object, the floating ``gripper`` and, if ``fill``, its particles on
    ``joints``; ``load``: contents carried as a rigid load of the object instead."""
    arena = kitchen_arena(config)
    inertial = rigid_load(record, load) if load is not None else None
    add_object(arena, record, config, inertial=inertial, max_hull_vertices=max_hull_vertices)
    arena.attach(floating_gripper.floating_gripper_mjcf(gripper, config.physics))
    if fill is not None:
        add_particles(arena, fill, spawn_position_world(record, config.staging), joints=joints)
    model = compile_model(arena)
    if config.fidelity == "fast" and not config.fast.multiccd:
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MULTICCD)
    return model


def _check_prefix(rigid: mujoco.MjModel, full: mujoco.MjModel) -> None:
    """The rigid model must be the contents model less its trailing particles."""
    same = (
        rigid.nu == full.nu
        and rigid.nq <= full.nq
        and rigid.nv <= full.nv
        and all(rigid.body(b).name == full.body(b).name for b in range(rigid.nbody))
        and all(rigid.geom(g).name == full.geom(g).name for g in range(rigid.ngeom))
    )
    if not same:
        raise ModelError("the rigid and contents models of a trial world do not line up")


def _copy_state_prefix(source: CompiledScene, target: CompiledScene) -> None:
    """Copy time, controls and the shared prefix of qpos, qvel and warm start."""
    s, t = source.data, target.data
    nq = min(source.model.nq, target.model.nq)
    nv = min(source.model.nv, target.model.nv)
    t.time = s.time
    t.qpos[:nq] = s.qpos[:nq]
    t.qvel[:nv] = s.qvel[:nv]
    t.qacc_warmstart[:nv] = s.qacc_warmstart[:nv]
    t.ctrl[:] = s.ctrl
    t.act[:] = s.act


def object_to_world(world: TrialWorld, pose7_object: np.ndarray) -> np.ndarray:
    """``T_world_grasp = T_world_object(start) @ T_object_grasp``."""
    return world.start_object_pose_world() @ pose7_to_matrix(pose7_object)


__all__ = ["TrialWorld", "object_to_world"]
