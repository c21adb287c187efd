"""Camera poses and intrinsics, in OpenCV's convention, and their MuJoCo counterparts.

Conventions
-----------
A camera is a pinhole with intrinsics ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` and a pose
``T_world_camera`` (4x4, ``p_world = T_world_camera @ p_camera``) in **OpenCV axes**: +z forward
(the optical axis), +x right, +y down. A camera point ``(x, y, z)`` with ``z > 0`` lands at pixel
``u = fx x / z + cx``, ``v = fy y / z + cy``, where pixel ``(u, v)`` = (column, row) has its
*centre* at integer coordinates: the image spans ``u`` in ``[-0.5, W - 0.5]``, so a centred
optical axis has ``cx = (W - 1) / 2``, ``cy = (H - 1) / 2``.

MuJoCo's (OpenGL's) camera looks along its -z with +y up and +x right, so the two frames differ
by a half turn about x: ``R_world_mujoco = R_world_opencv @ diag(1, -1, -1)`` (the same matrix
converts back; :func:`opencv_to_mujoco`, :func:`mujoco_to_opencv`). A MuJoCo frustum at the
near plane ``n`` (``left, right, bottom, top`` in the camera's x and up coordinates) is the
pinhole's image rectangle scaled by ``n``:
``left = n (-0.5 - cx) / fx``, ``right = n (W - 0.5 - cx) / fx``,
``top = n (cy + 0.5) / fy``, ``bottom = -n (H - 0.5 - cy) / fy`` (:func:`frustum`).

The two cameras of a view
-------------------------
- ``head``: the TIAGo's head RGB-D sensor (:func:`head_camera`), placed from the robot model's
  torso and PAL's published head kinematics, panned and tilted to look at the object.
- ``shell``: a seeded viewpoint around the object (:func:`shell_camera`).

Both use the field of view of the head's sensor, an Asus Xtion Pro Live: 58 x 45 degrees (RGB;
the Orbbec Astra of later TIAGos: 60 x 49.5 degrees). Pixels are square, so the vertical
45 degrees sets ``f = (H / 2) / tan(22.5 deg)`` and the horizontal field follows from the
aspect ratio (57.8 degrees at 640x480).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from graspsim.errors import InputError

VERTICAL_FOV_DEG = 45.0  # Asus Xtion Pro Live, RGB: 58 x 45 degrees (70 diagonal)
DEFAULT_IMAGE_SIZE = (640, 480)  # (width, height), the sensor's VGA mode
MAX_IMAGE_SIDE = 4096  # the renderer's offscreen buffer grows to this; more is a typo
CAMERA_NAMES = ("head", "shell")

# Axis flip between OpenCV (+y down, +z forward) and MuJoCo/OpenGL (+y up, -z forward) cameras.
_FLIP = np.diag([1.0, -1.0, -1.0])

# PAL's TIAGo head (tiago_description head.urdf.xacro, xtion_pro_live.urdf.xacro), in metres and
# radians. head_1 (pan, about z) sits 0.182 m ahead of torso_lift_link; head_2 (tilt) 0.005 m
# ahead of and 0.098 m above head_1, turned +90 deg about x, so its joint axis is head_1's -y
# (positive tilt looks up). xtion_link is 0.0908 m ahead of and 0.08 m above head_2 at zero tilt
# (axes as head_1's), the RGB frame 0.022 m to its left (+y); the optical frame is the RGB frame
# turned to OpenCV axes.
HEAD_1_IN_TORSO = np.array([0.182, 0.0, 0.0])
HEAD_2_IN_HEAD_1 = np.array([0.005, 0.0, 0.098])
RGB_IN_HEAD_2 = np.array([0.0908, 0.022, 0.08])  # in head_1's axes, before the tilt
HEAD_PAN_LIMITS_RAD = (-1.309, 1.309)  # +-75 deg
HEAD_TILT_LIMITS_RAD = (-1.0472, 0.785398)  # -60 (down) to +45 deg
# The torso lift the robot stands at the table with (scene.arm_world.READY_QPOS's).
HEAD_TORSO_LIFT_M = 0.30


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: name, image size, ``intrinsics`` (3x3), ``T_world_camera`` (4x4,
    OpenCV axes)."""

    name: str
    width: int
    height: int
    intrinsics: np.ndarray
    T_world_camera: np.ndarray

    @property
    def position(self) -> np.ndarray:
        return self.T_world_camera[:3, 3].copy()


# ---------------------------------------------------------------------------- intrinsics


def parse_image_size(text: str) -> tuple[int, int]:
    """``"640x480"`` -> ``(640, 480)``; :class:`InputError` for anything else (zero included)."""
    parts = text.lower().strip().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise InputError(f"image size {text!r}: give WIDTHxHEIGHT, e.g. 640x480") from None
    if not (1 <= width <= MAX_IMAGE_SIDE and 1 <= height <= MAX_IMAGE_SIDE):
        raise InputError(
            f"image size {text!r}: width and height must be 1 to {MAX_IMAGE_SIDE} pixels"
        )
    return width, height


def intrinsics_from_fov(
    width: int, height: int, vertical_fov_deg: float = VERTICAL_FOV_DEG
) -> np.ndarray:
    """K of a centred pinhole with square pixels: ``f = (H / 2) / tan(fov_y / 2)``,
    ``cx = (W - 1) / 2``, ``cy = (H - 1) / 2`` (pixel centres at integers)."""
    focal = 0.5 * height / math.tan(math.radians(vertical_fov_deg) / 2)
    return np.array(
        [[focal, 0.0, (width - 1) / 2], [0.0, focal, (height - 1) / 2], [0.0, 0.0, 1.0]]
    )


def field_of_view_deg(intrinsics: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """(horizontal, vertical) field of view of a centred K, in degrees."""
    fx, fy = intrinsics[0, 0], intrinsics[1, 1]
    return (
        math.degrees(2 * math.atan(0.5 * width / fx)),
        math.degrees(2 * math.atan(0.5 * height / fy)),
    )


def frustum(
    intrinsics: np.ndarray, width: int, height: int, near: float
) -> tuple[float, float, float, float]:
    """MuJoCo's ``(frustum_center, frustum_width, frustum_bottom, frustum_top)`` at ``near``
    for K (module docstring): the image's edges lie half a pixel beyond the outer centres.
    ``frustum_width`` is MuJoCo's half-width."""
    fx, fy, cx, cy = intrinsics[0, 0], intrinsics[1, 1], intrinsics[0, 2], intrinsics[1, 2]
    left = near * (-0.5 - cx) / fx
    right = near * (width - 0.5 - cx) / fx
    top = near * (cy + 0.5) / fy
    bottom = -near * (height - 0.5 - cy) / fy
    return (left + right) / 2, (right - left) / 2, bottom, top


def intrinsics_from_frustum(
    center: float, half_width: float, bottom: float, top: float, near: float,
    width: int, height: int,
) -> np.ndarray:  # fmt: skip
    """The inverse of :func:`frustum`: K from a MuJoCo frustum and the image size."""
    fx = near * width / (2 * half_width)
    fy = near * height / (top - bottom)
    cx = -0.5 - (center - half_width) * fx / near
    cy = top * fy / near - 0.5
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def project(points_camera: np.ndarray, intrinsics: np.ndarray) -> np.ndarray:
    """Camera-frame points (N, 3), z > 0, to pixel coordinates (N, 2) ``(u, v)``."""
    p = np.asarray(points_camera, dtype=float)
    uvw = p @ np.asarray(intrinsics, dtype=float).T
    return uvw[:, :2] / uvw[:, 2:3]


# ---------------------------------------------------------------------------- extrinsics


def opencv_to_mujoco(T_world_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(pos, forward, up)`` of MuJoCo's GL camera for an OpenCV ``T_world_camera``:
    forward is OpenCV's +z, up its -y (``R_mujoco = R_opencv @ diag(1, -1, -1)``, whose -z is
    forward and +y up)."""
    rotation = np.asarray(T_world_camera, dtype=float)[:3, :3] @ _FLIP
    return np.asarray(T_world_camera[:3, 3], dtype=float), -rotation[:, 2], rotation[:, 1]


def mujoco_to_opencv(pos: np.ndarray, forward: np.ndarray, up: np.ndarray) -> np.ndarray:
    """OpenCV ``T_world_camera`` of a MuJoCo camera at ``pos`` looking along ``forward`` with
    ``up`` (the inverse of :func:`opencv_to_mujoco`; ``up`` is made orthogonal to forward)."""
    z = np.asarray(forward, dtype=float)
    z = z / np.linalg.norm(z)
    y = -np.asarray(up, dtype=float)
    y = y - (y @ z) * z
    y = y / np.linalg.norm(y)
    transform = np.eye(4)
    transform[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    transform[:3, 3] = pos
    return transform


def mujoco_camera_matrix(T_world_camera: np.ndarray) -> np.ndarray:
    """The rotation ``R_world_mujoco_camera`` (what a MuJoCo ``<camera>`` or ``cam_xmat`` holds)
    of an OpenCV pose."""
    return np.asarray(T_world_camera, dtype=float)[:3, :3] @ _FLIP


def look_at(
    eye: ArrayLike,
    target: ArrayLike,
    world_up: ArrayLike = (0.0, 0.0, 1.0),
    roll_rad: float = 0.0,
) -> np.ndarray:
    """OpenCV ``T_world_camera`` at ``eye`` with +z towards ``target``, image "up" (-y) as
    close to ``world_up`` as the view allows, then turned by ``roll_rad`` about the optical
    axis."""
    eye, target = np.asarray(eye, dtype=float), np.asarray(target, dtype=float)
    z = target - eye
    if np.linalg.norm(z) < 1e-9:
        raise InputError("a camera cannot look at its own position")
    z = z / np.linalg.norm(z)
    up = np.asarray(world_up, dtype=float)
    if abs(up @ z) > 0.999:  # straight down or up: any image "up" will do
        up = np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)  # right = forward x up, so -y (image up) leans to world up
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    rotation = np.column_stack([x, y, z])
    if roll_rad:
        rotation = rotation @ Rotation.from_rotvec([0.0, 0.0, roll_rad]).as_matrix()
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = eye
    return transform


# ---------------------------------------------------------------------------- the head


@lru_cache(maxsize=1)
def _torso_in_base() -> np.ndarray:
    """``T_base_torso_lift_link`` of the shipped TIAGo model at the torso lift zero."""
    from graspsim.assets import robot
    from graspsim.scene import compile_model

    model = compile_model(robot.tiago_mjcf())
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base_link")
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso_lift_link")
    T_world_base, T_world_torso = np.eye(4), np.eye(4)
    T_world_base[:3, :3] = data.xmat[base].reshape(3, 3)
    T_world_base[:3, 3] = data.xpos[base]
    T_world_torso[:3, :3] = data.xmat[torso].reshape(3, 3)
    T_world_torso[:3, 3] = data.xpos[torso]
    return np.linalg.inv(T_world_base) @ T_world_torso


def torso_pose_world(
    torso_lift_m: float = HEAD_TORSO_LIFT_M, base_shift_m: np.ndarray | None = None
) -> np.ndarray:
    """``T_world_torso_lift_link`` of the robot where the arm world stands it at the table
    (``scene.arm_world.BASE_POSITION``, facing +x), moved by ``base_shift_m`` (world), torso
    lifted by ``torso_lift_m``."""
    from graspsim.scene.arm_world import BASE_POSITION, BASE_YAW_RAD

    T_world_base = np.eye(4)
    T_world_base[:3, :3] = Rotation.from_euler("z", BASE_YAW_RAD).as_matrix()
    T_world_base[:3, 3] = BASE_POSITION
    if base_shift_m is not None:
        T_world_base[:3, 3] += np.asarray(base_shift_m, dtype=float)
    lift = np.eye(4)
    lift[2, 3] = torso_lift_m  # the slide is along the base's z
    return T_world_base @ lift @ _torso_in_base()


def head_rgb_pose(T_world_torso: np.ndarray, pan_rad: float, tilt_rad: float) -> np.ndarray:
    """OpenCV ``T_world_camera`` of the head's RGB optical frame at head joint angles
    ``pan_rad`` (head_1, about torso z) and ``tilt_rad`` (head_2, positive up)."""
    pan = Rotation.from_euler("z", pan_rad).as_matrix()
    tilt = Rotation.from_euler("y", -tilt_rad).as_matrix()  # about head_1's -y
    head_2 = HEAD_1_IN_TORSO + pan @ HEAD_2_IN_HEAD_1
    R_torso_xtion = pan @ tilt  # xtion_link: x forward, y left, z up
    position = head_2 + R_torso_xtion @ RGB_IN_HEAD_2
    # Optical frame: z = xtion x (forward), x = -xtion y (right), y = -xtion z (down).
    optical = R_torso_xtion @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    local = np.eye(4)
    local[:3, :3], local[:3, 3] = optical, position
    return T_world_torso @ local


def head_angles_towards(
    target_world: np.ndarray, T_world_torso: np.ndarray, iterations: int = 8
) -> tuple[float, float]:
    """(pan, tilt) that put ``target_world`` on the head camera's optical axis, within the
    joint limits. The optical centre is off the joint axes, so the angles are a fixed point:
    aim from where the camera is, move it, aim again (the offsets are centimetres against a
    target about a metre away: a few rounds converge to micro-radians)."""
    target = (np.linalg.inv(T_world_torso) @ np.append(target_world, 1.0))[:3]
    pan = tilt = 0.0
    for _ in range(iterations):
        eye = (np.linalg.inv(T_world_torso) @ head_rgb_pose(T_world_torso, pan, tilt))[:3, 3]
        d = target - eye
        # The optical axis is (cos t cos p, cos t sin p, sin t) in the torso frame.
        pan = float(np.clip(math.atan2(d[1], d[0]), *HEAD_PAN_LIMITS_RAD))
        tilt = float(np.clip(math.atan2(d[2], math.hypot(d[0], d[1])), *HEAD_TILT_LIMITS_RAD))
    return pan, tilt


def head_camera(
    target_world: np.ndarray,
    width: int = DEFAULT_IMAGE_SIZE[0],
    height: int = DEFAULT_IMAGE_SIZE[1],
    *,
    torso_lift_m: float = HEAD_TORSO_LIFT_M,
    base_shift_m: np.ndarray | None = None,
) -> Camera:
    """The TIAGo head camera, robot at the table (moved by ``base_shift_m``), looking at
    ``target_world``."""
    torso = torso_pose_world(torso_lift_m, base_shift_m)
    pan, tilt = head_angles_towards(np.asarray(target_world, dtype=float), torso)
    return Camera("head", width, height, intrinsics_from_fov(width, height),
                  head_rgb_pose(torso, pan, tilt))  # fmt: skip


# ---------------------------------------------------------------------------- the shell

SHELL_DISTANCE_M = (0.4, 1.2)
SHELL_ELEVATION_DEG = (20.0, 80.0)
SHELL_TARGET_JITTER = 0.25  # of the object's extent along each axis, uniform +-
SHELL_ROLL_JITTER_DEG = 5.0  # uniform +-, about the optical axis


def shell_camera(
    rng: np.random.Generator,
    target_world: np.ndarray,
    extents_m: np.ndarray,
    width: int = DEFAULT_IMAGE_SIZE[0],
    height: int = DEFAULT_IMAGE_SIZE[1],
) -> Camera:
    """A seeded viewpoint on a shell around ``target_world`` (the object's box centre):
    distance U(0.4, 1.2) m, elevation U(20, 80) deg, azimuth U(0, 360) deg, looking at the
    centre moved by U(-0.25, 0.25) of the object's ``extents_m`` per axis, rolled by
    U(-5, 5) deg. The draws come from ``rng`` in that order."""
    distance = rng.uniform(*SHELL_DISTANCE_M)
    elevation = math.radians(rng.uniform(*SHELL_ELEVATION_DEG))
    azimuth = rng.uniform(0.0, 2 * math.pi)
    jitter = rng.uniform(-SHELL_TARGET_JITTER, SHELL_TARGET_JITTER, 3) * np.asarray(extents_m)
    roll = math.radians(rng.uniform(-SHELL_ROLL_JITTER_DEG, SHELL_ROLL_JITTER_DEG))
    centre = np.asarray(target_world, dtype=float)
    eye = centre + distance * np.array(
        [
            math.cos(elevation) * math.cos(azimuth),
            math.cos(elevation) * math.sin(azimuth),
            math.sin(elevation),
        ]
    )
    return Camera("shell", width, height, intrinsics_from_fov(width, height),
                  look_at(eye, centre + jitter, roll_rad=roll))  # fmt: skip


__all__ = [
    "CAMERA_NAMES",
    "DEFAULT_IMAGE_SIZE",
    "VERTICAL_FOV_DEG",
    "Camera",
    "field_of_view_deg",
    "frustum",
    "head_angles_towards",
    "head_camera",
    "head_rgb_pose",
    "intrinsics_from_fov",
    "intrinsics_from_frustum",
    "look_at",
    "mujoco_camera_matrix",
    "mujoco_to_opencv",
    "opencv_to_mujoco",
    "parse_image_size",
    "project",
    "shell_camera",
    "torso_pose_world",
]
