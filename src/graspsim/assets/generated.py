"""Generated objects (``graspsim objects generate``): jittered instances of a family, each from
its own seeded stream, added to the user library.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from graspsim import paths
from graspsim.assets import decomposition, families
from graspsim.assets.objects import (
    NAME_PATTERN,
    ObjectRecord,
    builtin_dir,
    write_object_folder,
)
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError

MAX_GENERATE_COUNT = 1000


@dataclass(frozen=True)
class GenerateRequest:
    """Arguments of ``graspsim objects generate``: ``count`` jittered instances of ``family``."""

    family: str
    count: int
    jitter: float = 0.1
    seed: int = 0
    name_prefix: str = "gen_"
    overwrite: bool = False

    def names(self) -> list[str]:
        return [f"{self.name_prefix}{self.family}_{i:03d}" for i in range(self.count)]


def instance_seed(seed: int, index: int) -> int:
    """The generator seed of instance ``index`` of a batch seeded ``seed``.

    Each instance has its own stream, so ``gen_mug_003`` is the same shape whatever the count.
    """
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def generated_specs(request: GenerateRequest) -> list[families.ObjectSpec]:
    """The specs of a batch, checked: family, jitter, count, names (none written yet)."""
    if request.family not in families.FAMILIES:
        raise InputError(
            f"unknown family {request.family!r} (choose from {', '.join(families.FAMILIES)})"
        )
    if not 0.0 <= request.jitter <= families.MAX_JITTER:
        raise InputError(f"--jitter must be in [0, {families.MAX_JITTER}], got {request.jitter}")
    if not 1 <= request.count <= MAX_GENERATE_COUNT:
        raise InputError(f"--count must be 1 to {MAX_GENERATE_COUNT}, got {request.count}")
    if request.seed < 0:
        raise InputError(f"--seed must be >= 0, got {request.seed}")
    names = request.names()
    if not all(NAME_PATTERN.match(name) for name in names):
        raise InputError(
            f"invalid --name-prefix {request.name_prefix!r}: names like {names[0]!r} must use "
            "lower-case letters, digits, '_' and '-' (64 characters at most)"
        )
    if taken := [name for name in names if (builtin_dir() / name).exists()]:
        raise InputError(f"{taken[0]!r} is a built-in object; choose another --name-prefix")
    existing = [name for name in names if (paths.user_objects_dir() / name).exists()]
    if existing and not request.overwrite:
        which = (
            f"object {existing[0]!r} exists"
            if len(existing) == 1
            else f"objects {existing[0]!r} and {len(existing) - 1} more exist"
        )
        raise InputError(f"{which} (use --overwrite to replace, or another --name-prefix)")
    params = {"jitter": request.jitter}
    return [
        families.ObjectSpec(name, request.family, params, instance_seed(request.seed, i))
        for i, name in enumerate(names)
    ]


def generate_user_objects(
    request: GenerateRequest,
    config: Config = DEFAULT,
    on_progress: Callable[[str, str], None] | None = None,
) -> list[ObjectRecord]:
    """Add ``request.count`` jittered instances of a family to the user library.

    Every instance is generated before anything is written, so a bad family, jitter, name or
    an impossible shape is refused with nothing written; each one is then decomposed (CoACD,
    cached by content; a jitter-0 instance reuses its built-in twin's shipped hulls) and
    written atomically, so an interrupted batch leaves whole entries only.
    ``on_progress(stage, name)`` is called as each instance is "generated", then "added".
    """
    specs = generated_specs(request)
    generated = []
    for spec in specs:
        generated.append(families.generate(spec))
        if on_progress:
            on_progress("generated", spec.name)
    records = []
    for index, (spec, made) in enumerate(zip(specs, generated, strict=True)):
        key = decomposition.mesh_key(made.mesh, config.decomposition)
        hulls, key = decomposition.cached_decomposition(
            made.mesh, config.decomposition, shipped=shipped_hulls(key)
        )
        provenance = {
            "generator": "graspsim.assets.families",
            "family": spec.family,
            "params": dict(made.params),
            "seed": spec.seed,
            "jitter": request.jitter,
            "batch": {"seed": request.seed, "index": index, "prefix": request.name_prefix},
            "material": made.material,
            "decomposition": asdict(config.decomposition),
        }
        folder = write_object_folder(
            paths.user_objects_dir() / spec.name, spec.name, spec.family, made.mesh, hulls, key,
            made.density_kg_m3, made.opening, provenance, overwrite=request.overwrite,
        )  # fmt: skip
        records.append(ObjectRecord.from_folder(folder, "user"))
        if on_progress:
            on_progress("added", spec.name)
    return records


def shipped_hulls(key: str) -> Path | None:
    """A built-in's shipped hulls with this content key (a jitter-0 instance is a built-in)."""
    for key_file in sorted(builtin_dir().glob("*/hulls.key")):
        if key_file.read_text().strip() == key:
            return key_file.with_suffix(".npz")
    return None
