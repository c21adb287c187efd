"""The built-in kitchen rebuilt from its generator specs (``graspsim objects build``): records
rewritten, hulls decomposed only when no shipped or cached decomposition has the same key.

Shipped assets are the source of truth: nothing at run time rebuilds or checks them against
the generator; ``tests/test_library.py`` compares a rebuild with them by geometry.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import asdict
from pathlib import Path

from graspsim.assets import decomposition, families
from graspsim.assets.objects import (
    builtin_dir,
    write_object_folder,
)
from graspsim.config import DEFAULT, Config
from graspsim.errors import UnknownObjectError


def build_builtin(
    names: Iterable[str] | None = None,
    *,
    out_dir: Path | None = None,
    config: Config = DEFAULT,
    force: bool = False,
    on_progress: Callable[[str], None] | None = None,
) -> list[Path]:
    """(Re)build built-in objects from their generator specs into ``out_dir``.

    Every record is rewritten from the generator; hulls are decomposed only when no shipped or
    cached decomposition has the same content key (``force`` decomposes regardless).
    """
    out_dir = out_dir or builtin_dir()
    wanted = set(names) if names is not None else None
    specs = [s for s in families.BUILTIN_OBJECTS if wanted is None or s.name in wanted]
    if wanted is not None and (missing := wanted - {s.name for s in specs}):
        raise UnknownObjectError(f"no built-in spec named {', '.join(sorted(missing))}")
    written = []
    for spec in specs:
        generated = families.generate(spec)
        folder = out_dir / spec.name
        # The record is always rewritten (cheap); hulls are reused whenever the content key of
        # (mesh, decomposition parameters) matches the shipped or cached ones.
        shipped = None if force else folder / "hulls.npz"
        cache = None if not force else Path(tempfile.mkdtemp(prefix="graspsim-force-"))
        hulls, key = decomposition.cached_decomposition(
            generated.mesh, config.decomposition, shipped=shipped, cache_dir=cache
        )
        provenance = {
            "generator": "graspsim.assets.families",
            "family": spec.family,
            "params": dict(generated.params),
            "seed": spec.seed,
            "material": generated.material,
            "decomposition": asdict(config.decomposition),
        }
        write_object_folder(
            folder, spec.name, spec.family, generated.mesh, hulls, key,
            generated.density_kg_m3, generated.opening, provenance, overwrite=True,
        )  # fmt: skip
        if cache is not None:
            shutil.rmtree(cache, ignore_errors=True)
        written.append(folder)
        if on_progress:
            on_progress(spec.name)
    return written
