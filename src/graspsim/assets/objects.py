"""The object library: built-in kitchen objects and the user's own, as plain records on disk.

Each object is a folder::

    <name>/object.json   the record (family, mass, inertia, extents, opening, provenance)
    <name>/mesh.stl      the watertight mesh in the object frame (mass and looks come from it)
    <name>/hulls.npz     its CoACD convex decomposition (collision), one vertex array per hull
    <name>/hulls.key     the content key of (mesh, decomposition parameters) that made the hulls

Built-ins live in the package's ``kitchen/`` asset folder and are rebuilt from their generator
spec by :func:`build_builtin`; user objects live under ``$GRASPSIM_HOME/objects``.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
import shutil
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from graspsim import paths
from graspsim.assets import decomposition, families, meshes
from graspsim.assets.hollow import hollow
from graspsim.assets.opening import Opening, detect_cavity_opening, top_face_opening
from graspsim.config import DEFAULT, Config
from graspsim.errors import InputError, MeshError, UnknownObjectError

CONTAINER_FAMILIES = frozenset(
    {"cup", "mug", "glass", "bottle", "jug", "can", "bowl", "pot", "pan"}
)
USER_FAMILIES = frozenset(families.FAMILIES) | {"other"}
_NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_-]{0,63}$")


@dataclass(frozen=True)
class ObjectRecord:
    """One library object. Lengths in metres, mass in kg, inertia in kg m^2 about the COM."""

    name: str
    family: str
    source: str  # "builtin" or "user"
    folder: Path
    density_kg_m3: float
    mass_kg: float
    volume_m3: float
    com_m: tuple[float, float, float]
    inertia_kg_m2: tuple[tuple[float, float, float], ...]
    extents_m: tuple[float, float, float]
    watertight: bool
    n_hulls: int
    opening: Opening | None
    provenance: dict[str, Any]

    @property
    def mesh_path(self) -> Path:
        return self.folder / "mesh.stl"

    @property
    def hulls_path(self) -> Path:
        return self.folder / "hulls.npz"

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        return trimesh.load(self.mesh_path, force="mesh")

    @cached_property
    def outline_vertices(self) -> np.ndarray:
        """Vertices of the mesh's convex hull: the extreme points in any direction, fewer."""
        return np.asarray(self.mesh.convex_hull.vertices)

    @cached_property
    def hulls(self) -> list[np.ndarray]:
        return decomposition.load_hulls(self.hulls_path)

    @property
    def is_container(self) -> bool:
        return self.opening is not None

    @cached_property
    def content_sha256(self) -> str:
        """sha256 of the files that decide the physics: the record, the mesh and the hulls."""
        digest = hashlib.sha256()
        for path in (self.folder / "object.json", self.mesh_path, self.hulls_path):
            digest.update(path.read_bytes())
        return digest.hexdigest()

    def require_opening(self) -> Opening:
        """The opening; :class:`InputError` for an object without one (nothing to pour from)."""
        if self.opening is None:
            raise InputError(f"object {self.name!r} has no opening")
        return self.opening

    def to_row(self) -> dict[str, Any]:
        """The row of ``graspsim objects list --json``."""
        return {
            "name": self.name,
            "family": self.family,
            "source": self.source,
            "mass_kg": round(self.mass_kg, 5),
            "extents_m": [round(v, 5) for v in self.extents_m],
            "watertight": self.watertight,
            "n_hulls": self.n_hulls,
            "opening": None if self.opening is None else self.opening.to_dict(),
            "density_kg_m3": self.density_kg_m3,
        }

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data.pop("folder")
        data["opening"] = None if self.opening is None else self.opening.to_dict()
        return data

    @classmethod
    def from_folder(cls, folder: Path, source: str) -> ObjectRecord:
        data = json.loads((folder / "object.json").read_text())
        opening = data.get("opening")
        return cls(
            name=data["name"],
            family=data["family"],
            source=source,
            folder=folder,
            density_kg_m3=float(data["density_kg_m3"]),
            mass_kg=float(data["mass_kg"]),
            volume_m3=float(data["volume_m3"]),
            com_m=tuple(data["com_m"]),
            inertia_kg_m2=tuple(tuple(row) for row in data["inertia_kg_m2"]),
            extents_m=tuple(data["extents_m"]),
            watertight=bool(data["watertight"]),
            n_hulls=int(data["n_hulls"]),
            opening=None if opening is None else Opening.from_dict(opening),
            provenance=data.get("provenance", {}),
        )


# --------------------------------------------------------------------------- library lookup


def builtin_dir() -> Path:
    return paths.assets_dir() / "kitchen"


def _records_in(folder: Path, source: str) -> list[ObjectRecord]:
    if not folder.is_dir():
        return []
    return [
        ObjectRecord.from_folder(entry, source)
        for entry in sorted(folder.iterdir())
        if (entry / "object.json").is_file() and not entry.name.startswith(".")
    ]


def list_objects() -> list[ObjectRecord]:
    """Every object: built-ins first, then the user library, each sorted by name."""
    return _records_in(builtin_dir(), "builtin") + _records_in(paths.user_objects_dir(), "user")


def get_object(name: str) -> ObjectRecord:
    """The object called ``name``; :class:`UnknownObjectError` with suggestions otherwise."""
    for source, folder in (("builtin", builtin_dir()), ("user", paths.user_objects_dir())):
        if _NAME_PATTERN.match(name) and (folder / name / "object.json").is_file():
            return ObjectRecord.from_folder(folder / name, source)
    names = [record.name for record in list_objects()]
    close = difflib.get_close_matches(name, names, n=3)
    hint = f" (did you mean {', '.join(close)}?)" if close else " (see `graspsim objects list`)"
    raise UnknownObjectError(f"unknown object {name!r}{hint}")


# --------------------------------------------------------------------------- writing records


def _write_entry(
    final: Path,
    name: str,
    family: str,
    mesh: trimesh.Trimesh,
    hulls: list[np.ndarray],
    key: str,
    density_kg_m3: float,
    opening: Opening | None,
    provenance: dict[str, Any],
    overwrite: bool,
) -> Path:
    """Write an object folder under a temporary name, then rename it into place (atomic)."""
    props = meshes.mass_properties(mesh, density_kg_m3)
    record = {
        "name": name,
        "family": family,
        "density_kg_m3": density_kg_m3,
        "mass_kg": props.mass_kg,
        "volume_m3": props.volume_m3,
        "com_m": props.com_m.tolist(),
        "inertia_kg_m2": props.inertia_kg_m2.tolist(),
        "extents_m": mesh.extents.tolist(),
        "watertight": bool(mesh.is_watertight),
        "n_hulls": len(hulls),
        "opening": None if opening is None else opening.to_dict(),
        "provenance": provenance,
    }
    with paths.staged_folder(final) as staging:
        mesh.export(staging / "mesh.stl")
        decomposition.save_hulls(staging / "hulls.npz", hulls)
        (staging / "hulls.key").write_text(key + "\n")
        (staging / "object.json").write_text(json.dumps(record, indent=2) + "\n")
        if final.exists() and not overwrite:
            raise InputError(f"object {name!r} exists (use --overwrite to replace it)")
    return final


# --------------------------------------------------------------------------- built-ins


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
        _write_entry(
            folder, spec.name, spec.family, generated.mesh, hulls, key,
            generated.density_kg_m3, generated.opening, provenance, overwrite=True,
        )  # fmt: skip
        if cache is not None:
            shutil.rmtree(cache, ignore_errors=True)
        written.append(folder)
        if on_progress:
            on_progress(spec.name)
    return written


# --------------------------------------------------------------------------- generated objects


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
    if not all(_NAME_PATTERN.match(name) for name in names):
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
            made.mesh, config.decomposition, shipped=_shipped_hulls(key)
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
        folder = _write_entry(
            paths.user_objects_dir() / spec.name, spec.name, spec.family, made.mesh, hulls, key,
            made.density_kg_m3, made.opening, provenance, overwrite=request.overwrite,
        )  # fmt: skip
        records.append(ObjectRecord.from_folder(folder, "user"))
        if on_progress:
            on_progress("added", spec.name)
    return records


def _shipped_hulls(key: str) -> Path | None:
    """A built-in's shipped hulls with this content key (a jitter-0 instance is a built-in)."""
    for key_file in sorted(builtin_dir().glob("*/hulls.key")):
        if key_file.read_text().strip() == key:
            return key_file.with_suffix(".npz")
    return None


# --------------------------------------------------------------------------- user meshes


@dataclass(frozen=True)
class ImportRequest:
    """Arguments of ``graspsim objects add``."""

    mesh_path: Path
    name: str
    family: str
    scale: float = 1.0
    up: str = "z"
    opening: str = "auto"  # auto | top | none | "X,Y,Z,R"
    wall_m: float | None = None
    density_kg_m3: float | None = None
    overwrite: bool = False


def _check_request(request: ImportRequest) -> None:
    if not _NAME_PATTERN.match(request.name):
        raise InputError(
            f"invalid name {request.name!r}: use lower-case letters, digits, '_' and '-'"
        )
    if (builtin_dir() / request.name).exists():
        raise InputError(f"{request.name!r} is a built-in object; choose another name")
    if request.family not in USER_FAMILIES:
        raise InputError(
            f"unknown family {request.family!r} (choose from {', '.join(sorted(USER_FAMILIES))})"
        )
    target = paths.user_objects_dir() / request.name
    if target.exists() and not request.overwrite:
        raise InputError(f"object {request.name!r} exists (use --overwrite to replace it)")
    if request.density_kg_m3 is not None and not request.density_kg_m3 > 0:
        raise InputError(f"--density must be positive, got {request.density_kg_m3}")


def _explicit_opening(text: str, mesh: trimesh.Trimesh) -> Opening:
    """Parse ``X,Y,Z,R`` and check the rim centre lies on the object's top."""
    try:
        x, y, z, radius = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--opening must be auto, top, none or X,Y,Z,R; got {text!r}") from None
    center = np.array([x, y, z])
    if not (np.all(np.isfinite(center)) and np.isfinite(radius) and radius > 0):
        raise InputError("--opening X,Y,Z,R needs finite values and R > 0")
    if not _on_top(mesh, center, radius):
        top = _top_centre(mesh)
        if top is not None and _on_top(mesh, top, 0.0):
            hint = f" (its top centre is at {_csv(top)})"
        elif detect_cavity_opening(mesh) is not None:
            hint = " (or --opening auto: it has a cavity open at the top)"
        else:
            hint = ""
        raise InputError(
            f"the opening cannot be placed at ({x}, {y}, {z}) with radius {radius}: the rim centre "
            "must lie on the object's upper surface (within 1 cm) and the rim inside its "
            f"footprint; pass --opening X,Y,Z,R with such a centre{hint}"
        )
    lower, upper = mesh.bounds
    outer = float(
        min(center[0] - lower[0], upper[0] - center[0], center[1] - lower[1], upper[1] - center[1])
    )
    return Opening(
        center_m=(x, y, z), normal=(0.0, 0.0, 1.0), inner_radius_m=radius,
        outer_radius_m=max(outer, radius),
    )  # fmt: skip


def _on_top(mesh: trimesh.Trimesh, center: np.ndarray, radius: float) -> bool:
    """Within 1 cm of the surface, in the upper half, the rim inside the footprint."""
    lower, upper = mesh.bounds
    inside_footprint = np.all(center[:2] - radius >= lower[:2] - 1e-3) and np.all(
        center[:2] + radius <= upper[:2] + 1e-3
    )
    distance = abs(float(trimesh.proximity.signed_distance(mesh, center[None])[0]))
    return bool(inside_footprint and distance <= 0.01 and center[2] >= 0.5 * upper[2])


def _has_cavity_at(mesh: trimesh.Trimesh, opening: Opening, min_depth_m: float = 0.01) -> bool:
    """Does a ray straight down through the rim centre travel ``min_depth_m`` before a hit?"""
    origin = np.asarray(opening.center_m) + [0.0, 0.0, 1e-3]
    hits, _, _ = mesh.ray.intersects_location(origin[None], np.array([[0.0, 0.0, -1.0]]))
    if len(hits) == 0:
        return False
    first = hits[np.argmax(hits[:, 2])]
    return bool(origin[2] - first[2] > min_depth_m)


def _place_opening(
    mesh: trimesh.Trimesh, request: ImportRequest, wall_m: float
) -> tuple[trimesh.Trimesh, Opening | None, str]:
    """Find or declare the opening; hollow a solid container. Returns (mesh, opening, how)."""
    mode = request.opening
    if mode == "none" or (mode == "auto" and request.family not in CONTAINER_FAMILIES):
        return mesh, None, "none"
    if mode == "auto":
        found = detect_cavity_opening(mesh)
        if found is not None:
            return mesh, found, "cavity"
        opening = top_face_opening(mesh)
    elif mode == "top":
        opening = top_face_opening(mesh)
    else:
        opening = _explicit_opening(mode, mesh)
    if _has_cavity_at(mesh, opening):
        return mesh, opening, "declared"
    try:
        hollowed, opening = hollow(mesh, opening, wall_m)
    except MeshError as exc:
        ways = _ways_past(mesh, opening, wall_m)
        raise MeshError(f"the container's opening cannot be placed: {exc}; {ways}") from None
    return hollowed, opening, "hollowed"


def _ways_past(mesh: trimesh.Trimesh, opening: Opening, wall_m: float) -> str:
    """The options that would get this mesh past hollowing, each one tried on it."""
    ways = ["--opening none to keep it solid (nothing is poured from it)"]
    thinner = [round(wall_m * f, 4) for f in (0.75, 0.5, 0.33) if wall_m * f >= 0.001]
    wall = next((w for w in thinner if _hollows(mesh, opening, w)), None)
    if wall is not None:
        ways.append(f"--wall {wall:g} (a thinner wall)")
    top = _top_centre(mesh)
    if top is not None:
        half_width = float(mesh.extents[:2].min()) / 2
        radius = np.floor(1000 * 0.5 * (half_width - wall_m)) / 1000  # whole millimetres
        mouth = Opening(tuple(top), (0.0, 0.0, 1.0), radius, half_width) if radius > 0 else None
        if mouth is not None and _hollows(mesh, mouth, wall_m):
            ways.append(
                f"--opening {_csv([*top, radius])} (a {1000 * radius:.0f} mm mouth at the top "
                "centre)"
            )
    return "pass " + (", ".join(ways[:-1]) + " or " + ways[-1] if len(ways) > 1 else ways[0])


def _hollows(mesh: trimesh.Trimesh, opening: Opening, wall_m: float) -> bool:
    try:
        hollow(mesh, opening, wall_m)
    except MeshError:
        return False
    return True


def _top_centre(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """Where a vertical ray down the middle of the footprint first meets the mesh."""
    lower, upper = mesh.bounds
    origin = np.array([(lower[0] + upper[0]) / 2, (lower[1] + upper[1]) / 2, upper[2] + 0.01])
    hits, _, _ = mesh.ray.intersects_location(origin[None], np.array([[0.0, 0.0, -1.0]]))
    if len(hits) == 0:
        return None
    return np.round(hits[np.argmax(hits[:, 2])], 4)


def _csv(values: Iterable[float]) -> str:
    """``0,0,0.16``: how an --opening value is typed (metres, 4 significant digits)."""
    return ",".join(f"{float(v) + 0.0:.4g}" for v in values)


def add_user_object(request: ImportRequest, config: Config = DEFAULT) -> tuple[ObjectRecord, dict]:
    """Import a user mesh into the user library. Nothing is written unless every step succeeds.

    Steps: read and validate; scale and rotate ``up`` to +z; check the size; make watertight;
    translate into the object frame; find, declare or cut the opening (hollowing a solid
    container); decompose; write the folder atomically. Returns the record and a report.
    """
    _check_request(request)
    settings = config.mesh_import
    raw = meshes.load_mesh(request.mesh_path)
    oriented = meshes.orient_and_scale(raw, request.scale, request.up)
    meshes.check_size(oriented, settings.min_extent_m, settings.max_extent_m)
    solid, repair = meshes.make_watertight(oriented, settings.voxel_resolution)
    placed, translation = meshes.to_object_frame(solid)
    wall = settings.wall_m if request.wall_m is None else request.wall_m
    final, opening, how = _place_opening(placed, request, wall)
    final, _ = meshes.to_object_frame(final)  # hollowing keeps bounds; re-centre against drift
    hulls, key = decomposition.cached_decomposition(final, config.decomposition)
    density = request.density_kg_m3 or families.FAMILY_DENSITY.get(
        request.family, settings.default_density_kg_m3
    )
    report = {
        "repair": repair.to_dict(),
        "translation_m": [round(float(v), 6) for v in translation],
        "scale": request.scale,
        "up": request.up,
        "opening": how,
        "wall_m": wall if how == "hollowed" else None,
        "source_file": request.mesh_path.name,
    }
    folder = _write_entry(
        paths.user_objects_dir() / request.name, request.name, request.family, final, hulls,
        key, density, opening, {"import": report}, overwrite=request.overwrite,
    )  # fmt: skip
    return ObjectRecord.from_folder(folder, "user"), report


def remove_user_object(name: str) -> None:
    folder = paths.user_objects_dir() / name
    if not (_NAME_PATTERN.match(name) and (folder / "object.json").is_file()):
        raise UnknownObjectError(f"no user object named {name!r}")
    shutil.rmtree(folder)
