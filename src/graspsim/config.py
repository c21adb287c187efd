"""Every physics setting and threshold of graspsim, in typed objects.

A config is plain data: it serialises to a dict (and so to JSON or an HDF5 attribute) and back,
so a dataset records exactly the settings that produced its labels.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, is_dataclass
from typing import Any


@dataclass(frozen=True)
class PhysicsConfig:
    """MuJoCo options and contact parameters that held grasps on these machines (facts/STACK.md)."""

    timestep: float = 0.002
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    impratio: float = 10.0
    friction: tuple[float, float, float] = (0.8, 0.01, 0.0001)
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    condim: int = 4


@dataclass(frozen=True)
class DecompositionConfig:
    """CoACD parameters. Part of the cache key: change one and hulls are recomputed."""

    threshold: float = 0.05
    max_convex_hull: int = 32
    preprocess_resolution: int = 50
    resolution: int = 2000
    mcts_nodes: int = 20
    mcts_iterations: int = 150
    mcts_max_depth: int = 3
    seed: int = 0


@dataclass(frozen=True)
class ImportConfig:
    """Limits and repair settings of ``graspsim objects add``."""

    max_extent_m: float = 2.0
    min_extent_m: float = 0.01
    # Voxel remesh (the ACRONYM route) when pymeshfix cannot close a mesh: cells per longest side.
    voxel_resolution: int = 128
    wall_m: float = 0.003
    default_density_kg_m3: float = 700.0


@dataclass(frozen=True)
class Config:
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    decomposition: DecompositionConfig = field(default_factory=DecompositionConfig)
    mesh_import: ImportConfig = field(default_factory=ImportConfig)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Config:
        return _from_dict(cls, data)


def _from_dict(cls: type, data: dict[str, Any]) -> Any:
    kwargs = {}
    for f in fields(cls):
        if f.name not in data:
            continue
        value = data[f.name]
        default = f.default_factory() if callable(f.default_factory) else f.default
        if is_dataclass(default):
            value = _from_dict(type(default), value)
        elif isinstance(default, tuple):
            value = tuple(value)
        kwargs[f.name] = value
    return cls(**kwargs)


DEFAULT = Config()
