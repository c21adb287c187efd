"""A folder of meshes in one call (``graspsim objects add DIR|GLOB... [--manifest FILE.csv]``).

Each source is a folder (its mesh files, searched recursively), a glob pattern or a file. Each
file becomes one :class:`~graspsim.assets.mesh_import.ImportRequest`: its options from the
manifest's row for it (a CSV with a header row, columns ``file, name, family, scale, up,
opening, wall, density``, any of them but ``file`` left empty for the default; ``file`` relative
to the manifest's folder), else the defaults: the name from the file's stem (lower-cased, other
characters as ``_``), the family the first family name inside that name (``other`` if none).

The files are imported on a process pool, one object each, independently: a refused file does
not stop the batch, and an object whose name is already in the library is skipped (so a second
run imports only what the first refused or never reached). Each import whose result a person
would doubt carries warnings that name the fix (:func:`doubts`).
"""

from __future__ import annotations

import csv
import glob
import re
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from functools import cache
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from graspsim import paths
from graspsim.assets import families
from graspsim.assets.mesh_import import ImportRequest, add_user_object
from graspsim.assets.objects import ObjectRecord, list_objects
from graspsim.errors import GraspsimError, InputError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")
MANIFEST_COLUMNS = ("file", "name", "family", "scale", "up", "opening", "wall", "density")
CONTAINERS = ("cup", "mug", "glass", "bottle", "jug", "can", "bowl", "pan", "pot")
# A mass this many times above the family's heaviest built-in (or below its lightest) is doubted.
MASS_FACTOR = 4.0
# A mouth narrower than this share of the body's half-width is likely a spout or a seam.
MOUTH_SHARE = 0.25


@dataclass(frozen=True)
class BatchItem:
    """One file of a batch: its request, or why it is refused before any work."""

    file: Path
    request: ImportRequest | None
    error: str | None = None


def expand_sources(sources: Sequence[str]) -> list[Path]:
    """The mesh files of ``sources`` (folders searched recursively, globs expanded), each once,
    in the order given (a folder's and a glob's sorted); a source matching nothing is refused."""
    files: list[Path] = []
    for source in sources:
        path = Path(source)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*") if p.suffix.lower() in MESH_SUFFIXES)
            what = f"no mesh file ({', '.join(MESH_SUFFIXES)}) in the folder {source}"
        elif path.is_file():
            found = [path]
            what = ""
        elif glob.has_magic(source):
            found = sorted(Path(p) for p in glob.glob(source, recursive=True) if Path(p).is_file())
            what = f"the pattern {source!r} matches no file"
        else:
            raise InputError(f"no such file, folder or pattern: {source}")
        if not found:
            raise InputError(what)
        files.extend(found)
    seen: set[Path] = set()
    unique = []
    for file in files:
        if file.resolve() not in seen:
            seen.add(file.resolve())
            unique.append(file)
    return unique


def read_manifest(path: Path) -> dict[Path, dict[str, str]]:
    """The manifest's rows by resolved file path (values stripped; empty ones left out)."""
    if not path.is_file():
        raise InputError(f"no manifest file {path}")
    try:
        with open(path, newline="") as stream:
            reader = csv.DictReader(stream)
            header = [c.strip() for c in reader.fieldnames or []]
            if "file" not in header:
                raise InputError(f"{path}: the manifest's header has no 'file' column")
            unknown = [c for c in header if c not in MANIFEST_COLUMNS]
            if unknown:
                raise InputError(
                    f"{path}: unknown manifest column(s) {', '.join(unknown)} "
                    f"(columns: {', '.join(MANIFEST_COLUMNS)})"
                )
            rows: dict[Path, dict[str, str]] = {}
            for line, raw in enumerate(reader, start=2):
                row = {k.strip(): (v or "").strip() for k, v in raw.items() if k is not None}
                if not row.get("file"):
                    raise InputError(f"{path}, line {line}: the 'file' column is empty")
                file = (path.parent / row["file"]).resolve()
                rows[file] = {k: v for k, v in row.items() if v and k != "file"}
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{path} is not a readable CSV manifest: {exc}") from None
    return rows


def name_from_file(path: Path) -> str:
    """An object name from a file's stem: lower case, runs of other characters as ``_``."""
    name = re.sub(r"[^a-z0-9_-]+", "_", path.stem.lower()).strip("_-")
    return (name or "mesh")[:64]


def guess_family(name: str) -> str:
    """The first family whose name appears in ``name`` (``other`` if none)."""
    for family in families.FAMILIES:
        if family in name:
            return family
    return "other"


def _request(file: Path, row: dict[str, str], defaults: dict[str, Any]) -> ImportRequest:
    def number(key: str) -> float | None:
        if key not in row:
            return defaults.get(key)
        try:
            return float(row[key])
        except ValueError:
            raise InputError(f"manifest: {key} {row[key]!r} is not a number") from None

    name = row.get("name") or name_from_file(file)
    family = row.get("family") or defaults.get("family") or guess_family(name)
    up = row.get("up", defaults.get("up", "z"))
    if up not in ("x", "y", "z"):
        raise InputError(f"manifest: up must be x, y or z, got {up!r}")
    scale = number("scale")
    if scale is not None and not scale > 0:
        raise InputError(f"manifest: scale must be positive, got {scale}")
    return ImportRequest(
        mesh_path=file, name=name, family=family,
        scale=1.0 if scale is None else scale, up=up,
        opening=row.get("opening", defaults.get("opening", "auto")),
        wall_m=number("wall"), density_kg_m3=number("density"),
        overwrite=bool(defaults.get("overwrite", False)),
    )  # fmt: skip


def plan_batch(
    sources: Sequence[str],
    manifest: Path | None = None,
    defaults: dict[str, Any] | None = None,
) -> tuple[list[BatchItem], list[str]]:
    """The batch's items, in order, and notes (manifest rows that match no file). A file whose
    row is malformed, or whose name another file of the batch already took, is refused."""
    defaults = dict(defaults or {})
    files = expand_sources(sources)
    rows = read_manifest(manifest) if manifest is not None else {}
    taken: dict[str, Path] = {}
    items = []
    for file in files:
        try:
            request = _request(file, rows.get(file.resolve(), {}), defaults)
        except InputError as exc:
            items.append(BatchItem(file, None, str(exc)))
            continue
        if request.name in taken:
            items.append(
                BatchItem(
                    file,
                    None,
                    f"the name {request.name!r} is taken by {taken[request.name]} "
                    "in this batch: give it a name in the manifest",
                )  # fmt: skip
            )
            continue
        taken[request.name] = file
        items.append(BatchItem(file, request))
    matched = {f.resolve() for f in files}
    notes = [f"the manifest's row for {f} matches no file given" for f in rows if f not in matched]
    return items, notes


def already_imported(request: ImportRequest) -> bool:
    """Whether the library holds a user object of that name (and no overwrite was asked)."""
    return not request.overwrite and (paths.user_objects_dir() / request.name).exists()


@cache  # the built-ins do not change while a batch runs
def family_mass_range(family: str) -> tuple[float, float] | None:
    """The lightest and heaviest built-in object of ``family`` (kg), None for none."""
    masses = [r.mass_kg for r in list_objects() if r.family == family and r.source == "builtin"]
    return (min(masses), max(masses)) if masses else None


def doubts(record: ObjectRecord) -> list[str]:
    """What a person would question about an import, each naming the option that fixes it: a
    mass far outside the family's built-ins, a container without a mouth, a mouth much narrower
    than the body (a spout, a seam)."""
    found = []
    span = family_mass_range(record.family)
    if span is not None:
        low, high = span
        if record.mass_kg > MASS_FACTOR * high or record.mass_kg < low / MASS_FACTOR:
            found.append(
                f"{record.mass_kg:.3g} kg is far from the built-in {record.family}s' "
                f"{low:.3g} to {high:.3g} kg: a solid import of a hollow thing? hollow it with "
                "--wall M (and --opening), or set --density"
            )
    if record.family in CONTAINERS:
        if record.opening is None:
            found.append(
                f"a {record.family} without a mouth: nothing pours from it or spills; name it "
                "with --opening top or --opening X,Y,Z,R"
            )
        else:
            half_width = min(record.extents_m[0], record.extents_m[1]) / 2
            if record.opening.inner_radius_m < MOUTH_SHARE * half_width:
                found.append(
                    f"its mouth (radius {1000 * record.opening.inner_radius_m:.0f} mm) is narrow "
                    f"for a body {2000 * half_width:.0f} mm across: found at a spout or a seam? "
                    "name the mouth with --opening X,Y,Z,R"
                )
    return found


def import_one(request: ImportRequest) -> dict[str, Any]:
    """Import one file; the batch's entry for it (run in a worker)."""
    started = time.perf_counter()
    entry: dict[str, Any] = {"file": str(request.mesh_path), "name": request.name}
    try:
        record, _ = add_user_object(request)
    except GraspsimError as exc:
        return {**entry, "status": "refused", "error": str(exc),
                "seconds": round(time.perf_counter() - started, 2)}  # fmt: skip
    warnings = doubts(record)
    entry.update(status="imported", family=record.family, mass_kg=round(record.mass_kg, 4))
    if warnings:
        entry["warnings"] = warnings
    entry["seconds"] = round(time.perf_counter() - started, 2)
    return entry


def run_batch(
    items: Sequence[BatchItem],
    workers: int = 1,
    on_done: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Every item's entry (``{"file", "name", "status", "error"?, "warnings"?, "seconds"}``),
    in the items' order; the imports on ``workers`` processes (1: here)."""
    entries: list[dict[str, Any] | None] = [None] * len(items)

    def done(index: int, entry: dict[str, Any]) -> None:
        entries[index] = entry
        if on_done is not None:
            on_done(entry)

    work = []
    for index, item in enumerate(items):
        if item.request is None:
            done(index, {"file": str(item.file), "name": None, "status": "refused",
                         "error": item.error, "seconds": 0.0})  # fmt: skip
        elif already_imported(item.request):
            done(index, {"file": str(item.file), "name": item.request.name,
                         "status": "skipped", "seconds": 0.0})  # fmt: skip
        else:
            work.append((index, item.request))
    if workers <= 1 or len(work) <= 1:
        for index, request in work:
            done(index, import_one(request))
    else:
        context = get_context("spawn")  # CoACD and MuJoCo are not fork-safe
        with ProcessPoolExecutor(min(workers, len(work)), mp_context=context) as pool:
            futures = {pool.submit(import_one, request): index for index, request in work}
            for future in as_completed(futures):
                done(futures[future], future.result())
    return [entry for entry in entries if entry is not None]


__all__ = [
    "BatchItem",
    "doubts",
    "expand_sources",
    "guess_family",
    "import_one",
    "name_from_file",
    "plan_batch",
    "read_manifest",
    "run_batch",
]
