"""Depth noise of a structured-light RGB-D sensor (``--depth-noise none|default``).

``default`` is the Kinect (v1) noise model of Nguyen, Izadi and Lovell, "Modeling Kinect
Sensor Noise for Improved 3D Reconstruction and Tracking", 3DIMPVT 2012 (the Asus Xtion of
the TIAGo head uses the same PrimeSense structured-light design), fitted there for depths of
0.5 to 3 m and surface angles ``theta`` (between the camera ray and the surface normal) below
about 70 degrees:

- axial (along the optical axis), in metres:
  ``sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2``;
- lateral (in the image), in pixels: ``sigma_L = 0.8 + 0.035 theta / (pi/2 - theta)``.

``theta`` is estimated per pixel from the noiseless depth (the normal of the back-projected
neighbours' cross product) and clipped at :attr:`DepthNoise.max_theta_deg` in the formulas.
Lateral noise moves each pixel's depth reading to a neighbour: the reading at ``(u, v)`` is the
noiseless depth at ``(u + du, v + dv)`` rounded to the nearest pixel, ``du, dv ~ N(0,
sigma_L)``; axial noise ``N(0, sigma_z)`` is then added. Dropout (depth 0, as the sensor
returns no reading): pixels at depth edges, where the depth differs from a 4-neighbour's by more
than ``edge_jump_fraction`` of itself (the projector's pattern is shadowed or smeared there),
are lost with probability ``edge_dropout`` (their ``theta``, meaningless across the jump, is
taken as 0); surfaces seen at a grazing angle above
``grazing_deg`` are lost; and readings outside ``range_m`` are lost. Everything is drawn from
the generator given (the caller seeds it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.errors import InputError

NOISE_MODELS = ("none", "default")


@dataclass(frozen=True)
class DepthNoise:
    """Parameters of the noise model (module docstring); the defaults are Nguyen et al.'s."""

    axial_base_m: float = 0.0012
    axial_quadratic_m: float = 0.0019  # per m^2, about z0
    axial_z0_m: float = 0.4
    axial_angle_m: float = 0.0001  # times theta^2 / (pi/2 - theta)^2 / sqrt(z)
    lateral_base_px: float = 0.8
    lateral_angle_px: float = 0.035  # times theta / (pi/2 - theta)
    max_theta_deg: float = 80.0  # the formulas' angle is clipped here (they diverge at 90)
    grazing_deg: float = 85.0  # surfaces seen more obliquely return nothing
    edge_jump_fraction: float = 0.03  # a neighbour this much nearer or farther is an edge
    edge_dropout: float = 0.5  # probability an edge pixel is lost
    range_m: tuple[float, float] = (0.3, 8.0)  # readings outside are lost

    def axial_sigma_m(self, z: np.ndarray, theta: np.ndarray) -> np.ndarray:
        t = np.minimum(theta, np.radians(self.max_theta_deg))
        angle = t**2 / (np.pi / 2 - t) ** 2
        z = np.maximum(z, 1e-6)
        return (
            self.axial_base_m
            + self.axial_quadratic_m * (z - self.axial_z0_m) ** 2
            + self.axial_angle_m * angle / np.sqrt(z)
        )

    def lateral_sigma_px(self, theta: np.ndarray) -> np.ndarray:
        t = np.minimum(theta, np.radians(self.max_theta_deg))
        return self.lateral_base_px + self.lateral_angle_px * t / (np.pi / 2 - t)


DEFAULT_NOISE = DepthNoise()


def noise_model(name: str) -> DepthNoise | None:
    """The model ``--depth-noise`` names: None for "none"."""
    if name == "none":
        return None
    if name == "default":
        return DEFAULT_NOISE
    raise InputError(f"unknown depth noise {name!r}: one of {', '.join(NOISE_MODELS)}")


def surface_angle(depth: np.ndarray, intrinsics: np.ndarray) -> np.ndarray:
    """Per-pixel angle (radians) between the camera ray and the surface normal, from central
    differences of the back-projected depth (pi/2 beside a pixel without depth; the image border
    copies its inner neighbour)."""
    h, w = depth.shape
    K = np.asarray(intrinsics, dtype=np.float64)
    z = depth.astype(np.float64)
    u = (np.arange(w) - K[0, 2]) / K[0, 0]
    v = (np.arange(h) - K[1, 2]) / K[1, 1]
    rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((h, w))), axis=-1)
    points = rays * z[..., None]
    if h < 3 or w < 3:
        return np.zeros((h, w))  # too small to tell: face-on
    du = points[1:-1, 2:] - points[1:-1, :-2]
    dv = points[2:, 1:-1] - points[:-2, 1:-1]
    normal = np.cross(du, dv)
    ray = rays[1:-1, 1:-1]
    cos = np.abs(np.sum(normal * ray, axis=-1)) / np.maximum(
        np.linalg.norm(normal, axis=-1) * np.linalg.norm(ray, axis=-1), 1e-12
    )
    inner = np.arccos(np.clip(cos, 0.0, 1.0))
    valid = (z[1:-1, 2:] > 0) & (z[1:-1, :-2] > 0) & (z[2:, 1:-1] > 0) & (z[:-2, 1:-1] > 0)
    # The border takes its inner neighbour's angle (no central difference there).
    return np.pad(np.where(valid, inner, np.pi / 2), 1, mode="edge")


def depth_edges(depth: np.ndarray, jump_fraction: float) -> np.ndarray:
    """Pixels whose depth differs from a 4-neighbour's by more than ``jump_fraction`` of the
    nearer of the two (a pixel beside "nothing seen" is an edge too)."""
    z = depth.astype(np.float64)
    edge = np.zeros(z.shape, dtype=bool)
    for a, b in (
        (np.s_[:, 1:], np.s_[:, :-1]),
        (np.s_[1:, :], np.s_[:-1, :]),
    ):
        za, zb = z[a], z[b]
        near = np.minimum(za, zb)
        jump = (np.abs(za - zb) > jump_fraction * np.maximum(near, 1e-9)) & (np.maximum(za, zb) > 0)
        edge[a] |= jump
        edge[b] |= jump
    return edge


def apply_depth_noise(
    depth: np.ndarray,
    intrinsics: np.ndarray,
    rng: np.random.Generator,
    model: DepthNoise = DEFAULT_NOISE,
) -> np.ndarray:
    """A noisy float32 copy of ``depth`` (metres along the optical axis, 0: nothing seen)
    under ``model`` (module docstring), drawn from ``rng``."""
    clean = np.asarray(depth, dtype=np.float32)
    h, w = clean.shape
    edges = depth_edges(clean, model.edge_jump_fraction)
    # Across an edge the normal estimate means nothing: edges have their own dropout, and their
    # noise is the face-on one.
    theta = np.where(edges, 0.0, surface_angle(clean, intrinsics))
    sigma_l = model.lateral_sigma_px(theta)
    rows = np.rint(np.arange(h)[:, None] + rng.normal(size=(h, w)) * sigma_l).astype(int)
    cols = np.rint(np.arange(w)[None, :] + rng.normal(size=(h, w)) * sigma_l).astype(int)
    rows, cols = np.clip(rows, 0, h - 1), np.clip(cols, 0, w - 1)
    z = clean[rows, cols].astype(np.float64)
    theta = theta[rows, cols]
    seen = z > 0
    z = z + rng.normal(size=(h, w)) * model.axial_sigma_m(z, theta)
    lost = edges[rows, cols] & (rng.random((h, w)) < model.edge_dropout)
    lost |= theta > np.radians(model.grazing_deg)
    lost |= (z < model.range_m[0]) | (z > model.range_m[1])
    return np.where(seen & ~lost, z, 0.0).astype(np.float32)


__all__ = [
    "DEFAULT_NOISE",
    "NOISE_MODELS",
    "DepthNoise",
    "apply_depth_noise",
    "depth_edges",
    "noise_model",
    "surface_angle",
]
