"""What a parametric object is: an :class:`ObjectSpec` (family, parameters, seed), the
:class:`GeneratedObject` it becomes, each family's defaults and material, and how parameters
are checked and jittered.

Jitter. Every family takes ``jitter`` (default 0, at most 0.2): each size parameter except the
wall and floor thicknesses is multiplied by its own factor drawn uniformly from
``[1 - jitter, 1 + jitter]`` with ``numpy.random.default_rng(seed)``, in sorted parameter
order, so the same spec always gives the same mesh and the built-ins (jitter 0) are exact.
Factors that give an impossible shape (a handle above the rim, a plate well 10 mm deep) are
drawn again from the same stream, up to 20 times, which keeps generation deterministic.

Materials (masses are ``mesh.volume * density``; the built-ins' are listed above
:data:`~graspsim.assets.families.catalogue.BUILTIN_OBJECTS`):

* cup, mug, plate, bowl: ceramic, 2300 kg/m^3;
* glass, bottle: soda-lime glass, 2500 kg/m^3;
* jug: polypropylene, 950 kg/m^3;
* can: aluminium at an *effective* 200 kg/m^3: a real can wall is ~0.1 mm thick, the mesh wall
  2.5 mm, so the density is scaled down until the empty ``coke_can`` weighs ~15 g;
* pan: aluminium, 2700 kg/m^3 (in steel the 3 mm walls and rod handle would weigh ~2 kg);
* pot: aluminium, 2700 kg/m^3 (in steel the 2.5 mm walls would weigh 1.3 to 1.9 kg, more than
  a 2 x 16 N parallel gripper holds by friction);
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import trimesh

from graspsim.assets.opening import Opening
from graspsim.errors import InputError

MIN_WALL_M = 0.0025

MAX_JITTER = 0.2

_JITTER_ATTEMPTS = 20

# Parameters that set a wall or floor thickness: never jittered, never below MIN_WALL_M.
_THICKNESS_KEYS = frozenset({"wall", "base", "thickness"})

FAMILY_MATERIAL: dict[str, str] = {
    "cup": "ceramic",
    "mug": "ceramic",
    "glass": "glass",
    "bottle": "glass",
    "jug": "plastic",
    "can": "aluminium",
    "plate": "ceramic",
    "bowl": "ceramic",
    "pan": "aluminium",
    "pot": "aluminium",
}

FAMILY_DENSITY: dict[str, float] = {
    "cup": 2300.0,
    "mug": 2300.0,
    "glass": 2500.0,
    "bottle": 2500.0,
    "jug": 950.0,
    "can": 200.0,
    "plate": 2300.0,
    "bowl": 2300.0,
    "pan": 2700.0,
    "pot": 2700.0,
}

_DEFAULTS: dict[str, dict[str, float]] = {
    "cup": {
        "bottom_radius": 0.026,
        "top_radius": 0.036,
        "height": 0.085,
        "wall": 0.003,
        "base": 0.005,
    },
    "mug": {
        "bottom_radius": 0.040,
        "top_radius": 0.041,
        "height": 0.095,
        "wall": 0.004,
        "base": 0.006,
        "handle_radius": 0.028,
        "handle_tube": 0.006,
        "handle_z": 0.050,
    },
    "glass": {
        "bottom_radius": 0.030,
        "top_radius": 0.034,
        "height": 0.100,
        "wall": 0.0025,
        "base": 0.008,
    },
    "bottle": {
        "body_radius": 0.0375,
        "body_height": 0.190,
        "shoulder_height": 0.060,
        "neck_radius": 0.0145,
        "height": 0.300,
        "wall": 0.0025,
        "base": 0.004,
    },
    "jug": {
        "bottom_radius": 0.062,
        "top_radius": 0.056,
        "height": 0.210,
        "wall": 0.003,
        "base": 0.004,
        "handle_radius": 0.050,
        "handle_tube": 0.008,
        "handle_z": 0.125,
        "spout_length": 0.018,
        "spout_width": 0.032,
        "spout_rise": 0.006,
    },
    "can": {
        "radius": 0.033,
        "height": 0.122,
        "wall": 0.0025,
        "mouth_radius": 0.009,
        "mouth_offset": 0.020,
    },
    "plate": {"radius": 0.135, "foot_radius": 0.080, "height": 0.013, "thickness": 0.005},
    "bowl": {
        "top_radius": 0.075,
        "foot_radius": 0.035,
        "height": 0.065,
        "wall": 0.004,
        "base": 0.005,
    },
    "pan": {
        "top_radius": 0.120,
        "bottom_radius": 0.105,
        "height": 0.045,
        "wall": 0.003,
        "base": 0.003,
        "handle_length": 0.200,
        "handle_radius": 0.011,
        "handle_drop": 0.006,
        "handle_rise_deg": 15.0,
    },
    "pot": {
        "radius": 0.090,
        "height": 0.120,
        "wall": 0.0025,
        "base": 0.003,
        "handle_radius": 0.020,
        "handle_tube": 0.005,
        "handle_drop": 0.015,
    },
}


@dataclass(frozen=True)
class ObjectSpec:
    """One object instance: ``family`` generator, its ``params`` (metres) and ``seed``.

    ``params`` only overrides the family's defaults (see the ``make_<family>`` docstrings). It is
    copied on construction and left out of the hash, so specs hash by name, family and seed.
    """

    name: str
    family: str
    params: dict[str, float] = field(default_factory=dict, hash=False)
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", dict(self.params))


@dataclass
class GeneratedObject:
    """A generated mesh in the object frame, its opening (None: no container) and material.

    ``params`` are the values actually used: the defaults, overridden, after jitter.
    """

    mesh: trimesh.Trimesh
    family: str
    opening: Opening | None
    density_kg_m3: float
    material: str
    params: dict[str, float] = field(default_factory=dict)


def family_defaults(family: str) -> dict[str, float]:
    """The default parameters of ``family`` (a copy), without ``jitter``."""
    if family not in _DEFAULTS:
        raise InputError(f"unknown object family {family!r}; known: {', '.join(_DEFAULTS)}")
    return dict(_DEFAULTS[family])


def build_checked(
    family: str,
    params: Mapping[str, float],
    rng: np.random.Generator,
    build: Callable[[dict[str, float]], GeneratedObject],
) -> GeneratedObject:
    """Check ``params``, jitter them and build; redraw jitter that gives an impossible shape."""
    values = _checked(family, params)
    jitter = values.pop("jitter")
    error = InputError(f"no {family} could be built")
    for _ in range(_JITTER_ATTEMPTS if jitter > 0 else 1):
        try:
            return build(_jittered(values, jitter, rng))
        except InputError as exc:
            error = exc
    raise error


def _checked(family: str, params: Mapping[str, float]) -> dict[str, float]:
    """Defaults overridden by ``params``; names, types and ranges checked."""
    defaults = _DEFAULTS[family]
    unknown = sorted(str(key) for key in params if key not in defaults and key != "jitter")
    if unknown:
        known = ", ".join([*defaults, "jitter"])
        raise InputError(f"unknown parameter(s) {unknown} for family {family!r}; known: {known}")
    merged = {"jitter": 0.0, **defaults, **params}
    values = {key: _number(family, key, value) for key, value in merged.items()}
    if not 0.0 <= values["jitter"] <= MAX_JITTER:
        raise InputError(f"{family}.jitter must be in [0, {MAX_JITTER}], got {values['jitter']}")
    for key, value in values.items():
        if key != "jitter" and value <= 0:
            raise InputError(f"{family}.{key} must be > 0, got {value}")
        if key in _THICKNESS_KEYS and value < MIN_WALL_M:
            raise InputError(f"{family}.{key} must be >= {MIN_WALL_M} m, got {value}")
    return values


def _jittered(
    values: dict[str, float], jitter: float, rng: np.random.Generator
) -> dict[str, float]:
    """Each size parameter times its own factor in ``[1 - jitter, 1 + jitter]``."""
    result = dict(values)
    for key in sorted(values):
        # Draw for thicknesses too, so each key takes the same place in the stream whatever it is.
        factor = 1.0 + jitter * rng.uniform(-1.0, 1.0)
        if key not in _THICKNESS_KEYS:
            result[key] *= factor
    return result


def _number(family: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{family}.{key} must be a number, got {value!r}")
    if not math.isfinite(float(value)):
        raise InputError(f"{family}.{key} must be finite, got {value!r}")
    return float(value)
