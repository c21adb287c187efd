"""The depth noise model (graspsim.views.noise): its statistics, with margin, and its seeding."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.errors import InputError
from graspsim.views.cameras import intrinsics_from_fov
from graspsim.views.noise import (
    DEFAULT_NOISE,
    DepthNoise,
    apply_depth_noise,
    noise_model,
    surface_angle,
)

W, H = 320, 240
K = intrinsics_from_fov(W, H)


def test_axial_noise_follows_nguyen_et_al_on_a_face_on_plane():
    for z in (0.6, 1.0, 2.0):
        clean = np.full((H, W), z, dtype=np.float32)
        noisy = apply_depth_noise(clean, K, np.random.default_rng(0))
        error = (noisy - clean)[noisy > 0]
        expected = 0.0012 + 0.0019 * (z - 0.4) ** 2
        assert DEFAULT_NOISE.axial_sigma_m(np.array(z), np.array(0.0)) == pytest.approx(expected)
        assert np.std(error) == pytest.approx(expected, rel=0.05)
        assert abs(np.mean(error)) < 0.05 * expected
        assert (noisy > 0).mean() > 0.999  # a flat plane loses nothing


def test_lateral_noise_moves_readings_by_about_0_8_pixels():
    # A ramp of 0.1 mm per column tells which column a reading came from; axial noise off.
    model = DepthNoise(axial_base_m=0.0, axial_quadratic_m=0.0, axial_angle_m=0.0)
    columns = np.arange(W)
    clean = np.broadcast_to(1.0 + 1e-4 * columns, (H, W)).astype(np.float64)
    noisy = apply_depth_noise(clean.astype(np.float32), K, np.random.default_rng(1), model)
    shift = (noisy.astype(np.float64) - 1.0) / 1e-4 - columns
    inner = shift[:, 10:-10]
    assert np.abs(inner - np.rint(inner)).max() < 0.05  # whole pixels
    # N(0, 0.8) rounded to whole pixels: std sqrt(0.8^2 + 1/12) = 0.85.
    assert np.std(inner) == pytest.approx(0.85, abs=0.05)
    assert abs(np.mean(inner)) < 0.02


def test_depth_edges_drop_out_and_flat_parts_do_not():
    clean = np.full((H, W), 1.6, dtype=np.float32)
    clean[:, : W // 2] = 0.8  # a step of 0.8 m down the middle
    lost = np.zeros((H, W))
    for seed in range(4):
        lost += apply_depth_noise(clean, K, np.random.default_rng(seed)) == 0
    lost /= 4
    edge = lost[:, W // 2 - 1 : W // 2 + 1].mean()
    assert 0.2 < edge < 0.7  # edge_dropout 0.5, smeared by the lateral noise
    assert lost[:, : W // 2 - 5].max() == 0 and lost[:, W // 2 + 5 :].max() == 0


def _plane(angle_deg: float) -> np.ndarray:
    """Depth of a plane through (0, 0, 1) whose normal is turned by ``angle_deg`` from the
    optical axis about the camera's y: z = (n . p0) / (n . ray)."""
    a = np.radians(angle_deg)
    normal = np.array([np.sin(a), 0.0, np.cos(a)])
    x = (np.arange(W) - K[0, 2]) / K[0, 0]
    y = (np.arange(H) - K[1, 2]) / K[1, 1]
    rays = np.stack(np.broadcast_arrays(x[None, :], y[:, None], np.ones((H, W))), axis=-1)
    return (normal[2] / (rays @ normal)).astype(np.float32)


def test_surface_angle_of_a_tilted_plane_and_noise_growing_with_it():
    for angle in (0.0, 30.0, 60.0):
        theta = surface_angle(_plane(angle), K)
        assert np.degrees(theta[H // 2, W // 2]) == pytest.approx(angle, abs=0.5)
    error = []
    for angle in (0.0, 60.0):
        clean = _plane(angle)
        noisy = apply_depth_noise(clean, K, np.random.default_rng(2))
        centre = np.s_[H // 2 - 20 : H // 2 + 20, W // 2 - 20 : W // 2 + 20]
        error.append(np.std((noisy - clean)[centre]))
    assert error[1] > error[0]  # oblique surfaces are noisier (lateral and axial terms)


def test_nothing_seen_stays_nothing():
    clean = np.zeros((H, W), dtype=np.float32)
    clean[:, :100] = 1.0
    noisy = apply_depth_noise(clean, K, np.random.default_rng(0))
    assert np.all(noisy[:, 110:] == 0)
    assert (noisy[:, :95] > 0).mean() > 0.99


def test_noise_is_seeded():
    clean = np.full((H, W), 1.2, dtype=np.float32)
    a = apply_depth_noise(clean, K, np.random.default_rng(7))
    b = apply_depth_noise(clean, K, np.random.default_rng(7))
    c = apply_depth_noise(clean, K, np.random.default_rng(8))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.dtype == np.float32


def test_noise_names():
    assert noise_model("none") is None
    assert noise_model("default") is DEFAULT_NOISE
    with pytest.raises(InputError):
        noise_model("kinect2")
