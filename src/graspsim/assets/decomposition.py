"""Convex decomposition with CoACD, cached by content.

MuJoCo collides a mesh geom as its convex hull, so a mug or a bowl needs a decomposition into
convex parts. CoACD takes seconds to a minute per mesh, so every result is stored under a key

    sha256(rounded vertices, faces, decomposition parameters)

and nothing is decomposed twice. Hulls are kept as a ``.npz`` of vertex arrays (``hull_000``,
``hull_001``, ...): MuJoCo builds each hull from its vertices alone.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from graspsim import paths
from graspsim.config import DecompositionConfig

Hulls = list[np.ndarray]


def mesh_key(mesh: trimesh.Trimesh, params: DecompositionConfig) -> str:
    """Content hash of a mesh and the decomposition parameters (hex, 16 characters)."""
    digest = hashlib.sha256()
    # Rounded to 0.1 um so that float noise of an identical rebuild gives the same key.
    digest.update(np.round(np.asarray(mesh.vertices, dtype=float), 7).tobytes())
    digest.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    digest.update(json.dumps(asdict(params), sort_keys=True).encode())
    return digest.hexdigest()[:16]


def decompose(mesh: trimesh.Trimesh, params: DecompositionConfig) -> Hulls:
    """Run CoACD; return one ``(n_i, 3)`` vertex array per convex part."""
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int)),
        threshold=params.threshold,
        max_convex_hull=params.max_convex_hull,
        preprocess_resolution=params.preprocess_resolution,
        resolution=params.resolution,
        mcts_nodes=params.mcts_nodes,
        mcts_iterations=params.mcts_iterations,
        mcts_max_depth=params.mcts_max_depth,
        seed=params.seed,
    )
    return [np.asarray(vertices, dtype=np.float64) for vertices, _faces in parts]


def save_hulls(path: Path, hulls: Hulls) -> None:
    """Write hulls atomically (temporary file, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
    os.close(fd)
    try:
        arrays: dict[str, Any] = {
            f"hull_{i:03d}": h.astype(np.float32) for i, h in enumerate(hulls)
        }
        np.savez_compressed(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_hulls(path: Path) -> Hulls:
    with np.load(path) as data:
        return [data[name].astype(np.float64) for name in sorted(data.files)]


def cached_decomposition(
    mesh: trimesh.Trimesh,
    params: DecompositionConfig,
    *,
    cache_dir: Path | None = None,
    shipped: Path | None = None,
) -> tuple[Hulls, str]:
    """Hulls of ``mesh``: from ``shipped`` or the cache if the key matches, else decomposed now.

    ``shipped`` is a hulls file that ships with the package together with its key in a
    ``<file>.key`` sibling; it is used only when its key equals this mesh's key.
    Returns the hulls and the key.
    """
    key = mesh_key(mesh, params)
    if shipped is not None and shipped.is_file():
        key_file = shipped.with_suffix(".key")
        if key_file.is_file() and key_file.read_text().strip() == key:
            return load_hulls(shipped), key
    cache_path = (cache_dir or paths.cache_dir() / "coacd") / f"{key}.npz"
    if cache_path.is_file():
        return load_hulls(cache_path), key
    hulls = decompose(mesh, params)
    save_hulls(cache_path, hulls)
    return hulls, key
