"""The user's own hands: ``graspsim gripper add SPEC.toml`` (format: docs/grippers.md).

A spec file (TOML) names an MJCF file, relative to the TOML, and in it the finger joints and
actuators, the two pad geoms, the grasp site and the mount site, and the finger ctrl that opens
and closes the hand: the keys are :class:`~graspsim.assets.grippers.spec.GripperSpec`'s fields.
The hand is then checked against graspsim's frame rules and measured in simulation
(:func:`validate_gripper`); the measured figures, not any the spec claims, are stored.

A user hand lives under ``$GRASPSIM_HOME/grippers/<name>/``: ``gripper.json`` (the spec as
:func:`~graspsim.assets.gripper_json.spec_to_dict` writes it, the measured figures, where it came
from) and ``model/`` (the MJCF and every file it references, their paths relative to it kept).
The folder is staged and renamed into place whole (:func:`graspsim.paths.staged_folder`).
"""

from __future__ import annotations

import json
import math
import shutil
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from graspsim import paths
from graspsim.assets.grippers.spec import GripperSpec
from graspsim.errors import GraspsimError, InputError

SPEC_FILE = "gripper.json"
MODEL_DIR = "model"

# What a hand must measure up to (docs/grippers.md).
MIN_OPENING_M = 0.02  # the pads' inner faces at least 20 mm apart when open
MEASURE_BLOCK_M = 0.01  # measure_gripper's part: the fingers must close below it and squeeze
MIN_FORCE_N = 1.0  # each pad's squeeze on that part, at least
MAX_TILT_DEG = 3.0  # the pads' x axes: to each other and to the grasp site's x, open to closed
MAX_CENTRE_OFFSET_M = 0.002  # the grasp origin from the pads' midpoint, across (x and y)
MAX_SIDEWAYS_M = 0.002  # a pad's motion along the grasp site's y while closing
MIN_TRAVEL_M = 0.001  # each pad moves at least this far towards the other
FRAME_TOL_M = 1e-4  # the mount site at the flange's origin
FRAME_TOL_DEG = 1.0  # ... in its orientation; the approach along the flange's -z

_STRINGS = ("grasp_site", "mount_site")
_PAIRS = ("finger_joints", "pads")
_NUMBERS = ("open_ctrl", "closed_ctrl")
REQUIRED = ("mjcf", "finger_joints", "finger_actuators", "pads", *_STRINGS, *_NUMBERS)
# Figures graspsim cannot measure, and claims it measures instead (reported, never stored).
OPTIONAL = ("name", "palm_behind_grasp_m")
CLAIMS = ("max_opening_m", "finger_force_n", "pad_size_m")
_TEXTURE_FILES = ("file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback")


@dataclass(frozen=True)
class GripperRequest:
    """A spec file, read and type-checked; nothing simulated yet."""

    name: str
    toml_path: Path
    mjcf_path: Path
    fields: dict[str, Any]  # GripperSpec's name fields and ctrl values
    palm_behind_grasp_m: float | None
    claims: dict[str, Any]


def _name_ok(name: str) -> bool:
    from graspsim.assets.objects import NAME_PATTERN

    return bool(NAME_PATTERN.match(name))


def _string(data: dict[str, Any], key: str) -> str:
    value = data[key]
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"spec key {key!r} must be a non-empty string, got {value!r}")
    return value


def _strings(data: dict[str, Any], key: str, count: int | None) -> tuple[str, ...]:
    value = data[key]
    if isinstance(value, str) and count is None:
        value = [value]
    if (
        not isinstance(value, list)
        or not value
        or any(not isinstance(v, str) or not v.strip() for v in value)
        or (count is not None and len(value) != count)
    ):
        want = f"a list of {count} names" if count else "a name or a list of names"
        raise InputError(f"spec key {key!r} must be {want} (left, right), got {value!r}")
    if len(set(value)) != len(value):
        raise InputError(f"spec key {key!r} names {value[0]!r} twice")
    return tuple(value)


def _number(data: dict[str, Any], key: str) -> float:
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"spec key {key!r} must be a finite number, got {value!r}")
    return float(value)


def read_spec(toml_path: Path, name: str | None = None) -> GripperRequest:
    """Read and type-check a spec file; :class:`InputError` naming the bad or missing key."""
    toml_path = Path(toml_path)
    if not toml_path.is_file():
        raise InputError(f"no such spec file: {toml_path}")
    try:
        data = tomllib.loads(toml_path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{toml_path}: not valid TOML ({exc})") from None
    unknown = sorted(set(data) - set(REQUIRED) - set(OPTIONAL) - set(CLAIMS))
    if unknown:
        known = ", ".join((*REQUIRED, *OPTIONAL, *CLAIMS))
        raise InputError(f"{toml_path}: unknown key {unknown[0]!r} (the keys: {known})")
    missing = [key for key in REQUIRED if key not in data]
    if missing:
        raise InputError(f"{toml_path}: missing key {missing[0]!r}")
    if name is None:
        if "name" not in data:
            raise InputError(f"{toml_path}: no 'name' key, and no --name given")
        name = _string(data, "name")
    if not _name_ok(name):
        raise InputError(
            f"gripper name {name!r}: lower-case letters, digits, '_' and '-', at most 64"
        )
    from graspsim.assets.grippers import GRIPPERS

    if name in GRIPPERS:
        raise InputError(f"gripper name {name!r} is a built-in hand's: choose another --name")
    fields: dict[str, Any] = {key: _string(data, key) for key in _STRINGS}
    fields.update({key: _strings(data, key, 2) for key in _PAIRS})
    fields["finger_actuators"] = _strings(data, "finger_actuators", None)
    fields.update({key: _number(data, key) for key in _NUMBERS})
    if fields["open_ctrl"] == fields["closed_ctrl"]:
        raise InputError(f"{toml_path}: open_ctrl and closed_ctrl are equal")
    palm = None
    if "palm_behind_grasp_m" in data:
        palm = _number(data, "palm_behind_grasp_m")
        if palm <= 0:
            raise InputError("spec key 'palm_behind_grasp_m' must be positive")
    claims = {key: data[key] for key in CLAIMS if key in data}
    mjcf_file = _string(data, "mjcf")
    mjcf_path = (toml_path.parent / mjcf_file).resolve()
    if not mjcf_path.is_file():
        raise InputError(f"the spec's MJCF file is missing: {mjcf_path}")
    return GripperRequest(name, toml_path, mjcf_path, fields, palm, claims)


# ------------------------------------------------------------------------------ the model files


def _referenced_files(mjcf_path: Path) -> list[Path]:
    """Every file the MJCF (and the files it includes) names, as MuJoCo resolves them:
    ``<include>`` relative to the main file's folder, meshes, skins and height fields under
    the compiler's ``meshdir`` (else ``assetdir``), textures under ``texturedir``."""
    root_dir = mjcf_path.parent
    found: list[Path] = []
    pending = [mjcf_path]
    trees: list[ET.Element] = []
    while pending:
        current = pending.pop()
        try:
            tree = ET.parse(current).getroot()
        except (ET.ParseError, OSError) as exc:
            raise InputError(f"the MJCF {current.name} does not parse ({exc})") from None
        trees.append(tree)
        for include in tree.iter("include"):
            target = root_dir / include.get("file", "")
            if not target.is_file():
                raise InputError(f"the MJCF includes a missing file: {include.get('file')!r}")
            found.append(target)
            pending.append(target)
    dirs = {"meshdir": "", "texturedir": "", "assetdir": ""}
    for tree in trees:
        for compiler in tree.iter("compiler"):
            dirs.update({k: compiler.get(k, dirs[k]) for k in dirs})
    mesh_dir = dirs["meshdir"] or dirs["assetdir"]
    texture_dir = dirs["texturedir"] or dirs["assetdir"]
    for tree in trees:
        for element in tree.iter():
            if element.tag in ("mesh", "hfield", "skin") and element.get("file"):
                found.append(root_dir / mesh_dir / element.get("file", ""))
            elif element.tag == "texture":
                for key in _TEXTURE_FILES:
                    if element.get(key):
                        found.append(root_dir / texture_dir / element.get(key, ""))
    return found


def copy_model(mjcf_path: Path, target: Path) -> Path:
    """Copy the MJCF and every file it references into ``target``, each at its path relative
    to the MJCF's folder; the copied MJCF's path. A file outside that folder, or missing, is
    refused."""
    root_dir = mjcf_path.parent.resolve()
    target.mkdir(parents=True, exist_ok=True)
    for path in [mjcf_path, *_referenced_files(mjcf_path)]:
        resolved = path.resolve()
        if not resolved.is_relative_to(root_dir):
            raise InputError(
                f"the MJCF references {path.name}, outside its folder {root_dir}: keep the "
                "model's files under the MJCF's folder"
            )
        if not resolved.is_file():
            raise InputError(f"the MJCF references a missing file: {resolved}")
        destination = target / resolved.relative_to(root_dir)
        destination.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(resolved, destination)
    return target / mjcf_path.name


# ------------------------------------------------------------------------------ the checks


def _angle_deg(a: np.ndarray, b: np.ndarray, line: bool = False) -> float:
    """The angle between two vectors (``line``: between the lines along them), degrees."""
    cos = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    cos = abs(cos) if line else cos
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def _load(spec: GripperSpec):
    """The hand alone, fixed to the world, compiled; :class:`InputError` when it will not."""
    from dm_control import mjcf

    from graspsim.assets.mjcf_compile import compile_mjcf

    try:
        root = mjcf.from_path(str(spec.mjcf_path))
    except Exception as exc:  # dm_control raises many types for a bad file
        text = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise InputError(f"the MJCF {spec.mjcf_path.name} does not parse ({text})") from None
    if root.default.find("default", "collision") is None:
        raise InputError(
            "the MJCF has no default class 'collision' (graspsim writes its contact "
            "parameters there; the pads and every collider should use it)"
        )
    try:
        return compile_mjcf(spec.mjcf())
    except Exception as exc:  # MuJoCo's message may span lines: one line of it
        text = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise InputError(f"the MJCF {spec.mjcf_path.name} does not compile ({text})") from None


def _check_structure(model, spec: GripperSpec) -> None:
    """The named elements exist and are of the right kind; the frames follow the rules."""
    import mujoco

    obj = mujoco.mjtObj

    def ident(kind, name: str, what: str) -> int:
        index = mujoco.mj_name2id(model, kind, name)
        if index < 0:
            raise InputError(f"the MJCF has no {what} named {name!r}")
        return index

    for name in spec.finger_joints:
        joint = ident(obj.mjOBJ_JOINT, name, "joint")
        kinds = (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE))
        if int(model.jnt_type[joint]) not in kinds:
            raise InputError(f"finger joint {name!r} is not a slide or a hinge")
    for name in spec.finger_actuators:
        actuator = ident(obj.mjOBJ_ACTUATOR, name, "actuator")
        if model.actuator_ctrllimited[actuator]:
            low, high = model.actuator_ctrlrange[actuator]
            for key in ("open_ctrl", "closed_ctrl"):
                value = getattr(spec, key)
                if not low - 1e-9 <= value <= high + 1e-9:
                    raise InputError(
                        f"{key} {value:g} lies outside actuator {name!r}'s ctrlrange "
                        f"[{low:g}, {high:g}]"
                    )
    pads = [ident(obj.mjOBJ_GEOM, name, "geom") for name in spec.pads]
    for name, pad in zip(spec.pads, pads, strict=True):
        if int(model.geom_type[pad]) != int(mujoco.mjtGeom.mjGEOM_BOX):
            raise InputError(f"pad {name!r} is not a box")
        if not (model.geom_contype[pad] or model.geom_conaffinity[pad]):
            raise InputError(f"pad {name!r} collides with nothing (contype and conaffinity 0)")
    if not np.allclose(model.geom_size[pads[0]], model.geom_size[pads[1]]):
        raise InputError(
            f"the pads differ in size: {(2 * model.geom_size[pads]).round(5).tolist()} m"
        )
    grasp = ident(obj.mjOBJ_SITE, spec.grasp_site, "site")
    mount = ident(obj.mjOBJ_SITE, spec.mount_site, "site")
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(roots) != 1:
        raise InputError(f"the MJCF's worldbody holds {len(roots)} bodies: one, the flange")
    flange = roots[0]
    flange_name = mujoco.mj_id2name(model, obj.mjOBJ_BODY, flange)
    if model.body_jntnum[flange]:
        raise InputError(f"the flange body {flange_name!r} has a joint: it must be fixed")
    for site, name in ((mount, spec.mount_site), (grasp, spec.grasp_site)):
        if model.site_bodyid[site] != flange:
            raise InputError(f"site {name!r} is not on the flange, the root body {flange_name!r}")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    if np.linalg.norm(data.site_xpos[mount]) > FRAME_TOL_M or _angle_deg(
        data.site_xmat[mount].reshape(3, 3)[:, 0], np.array([1.0, 0, 0])
    ) + _angle_deg(data.site_xmat[mount].reshape(3, 3)[:, 2], np.array([0, 0, 1.0])) > (
        FRAME_TOL_DEG
    ):
        raise InputError(
            f"mount site {spec.mount_site!r} is not at the origin of the model, unrotated "
            "(the flange body and the site both at the origin)"
        )
    approach = data.site_xmat[grasp].reshape(3, 3)[:, 2]
    if _angle_deg(approach, np.array([0, 0, -1.0])) > FRAME_TOL_DEG:
        raise InputError(
            f"grasp site {spec.grasp_site!r}: its +z (the approach) is not the flange's -z "
            "(the fingers hang along the flange's -z)"
        )
    for body in range(1, model.nbody):
        if model.body_gravcomp[body] != 1:
            name = mujoco.mj_id2name(model, obj.mjOBJ_BODY, body)
            raise InputError(f'body {name!r} lacks gravcomp="1" (every body of a hand needs it)')


def _pad_frames(model, data, spec: GripperSpec) -> tuple[np.ndarray, np.ndarray]:
    """The pads' centres (2 x 3) and x axes (2 x 3), in the grasp frame."""
    import mujoco

    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, spec.grasp_site)
    pads = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    rotation = data.site_xmat[site].reshape(3, 3)
    centres = (data.geom_xpos[pads] - data.site_xpos[site]) @ rotation
    axes = np.array([rotation.T @ data.geom_xmat[p].reshape(3, 3)[:, 0] for p in pads])
    return centres, axes


def _check_closing(model, spec: GripperSpec) -> dict[str, float]:
    """Drive the hand open, then closed on nothing, and check that it closes as a parallel
    gripper: the pads' x axes within :data:`MAX_TILT_DEG` of each other and of the grasp site's
    x throughout, the left pad on -x, the right one on +x, the grasp origin midway between them
    (across), each pad moving towards the other along x. Returns the open and closed gaps."""
    import mujoco

    from graspsim.assets.grippers.measure import pad_gap
    from graspsim.assets.mjcf_compile import actuator_ids

    data = mujoco.MjData(model)
    fingers = actuator_ids(model, spec.finger_actuators)
    for name in spec.finger_joints:
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        data.qpos[model.jnt_qposadr[joint]] = spec.open_ctrl
    data.ctrl[fingers] = spec.open_ctrl
    steps = int(round(0.05 / model.opt.timestep))

    def check(stage: str) -> tuple[np.ndarray, np.ndarray]:
        if not np.all(np.isfinite(data.qpos)):
            raise InputError(f"the hand's simulation diverges ({stage})")
        centres, axes = _pad_frames(model, data, spec)
        tilt = max(
            _angle_deg(axes[0], axes[1], line=True),
            *(_angle_deg(a, np.eye(3)[0], line=True) for a in axes),
        )
        if tilt > MAX_TILT_DEG:
            raise InputError(
                f"the pads are not parallel to the grasp site's x ({stage}): their x axes "
                f"are {tilt:.1f} degrees apart (at most {MAX_TILT_DEG:g}; each pad's x axis "
                "is the closing axis)"
            )
        return centres, axes

    mujoco.mj_step(model, data, nstep=30 * steps)  # 1.5 s: settle open
    opened, _ = check("open")
    gap_open = pad_gap(model, data, spec)
    if not opened[0, 0] < 0 < opened[1, 0]:
        raise InputError(
            f"the left pad {spec.pads[0]!r} must sit on the grasp site's -x and the right pad "
            f"{spec.pads[1]!r} on its +x (open, they are at x = {1000 * opened[0, 0]:.1f} and "
            f"{1000 * opened[1, 0]:.1f} mm)"
        )
    middle = opened.mean(axis=0)
    if max(abs(middle[0]), abs(middle[1])) > MAX_CENTRE_OFFSET_M:
        raise InputError(
            f"grasp site {spec.grasp_site!r} is not midway between the pads: their midpoint "
            f"lies at x = {1000 * middle[0]:.1f}, y = {1000 * middle[1]:.1f} mm in its frame "
            f"(at most {1000 * MAX_CENTRE_OFFSET_M:g} mm)"
        )
    if gap_open < MIN_OPENING_M:
        raise InputError(
            f"the hand opens {1000 * gap_open:.1f} mm between the pads' inner faces at "
            f"open_ctrl {spec.open_ctrl:g} (at least {1000 * MIN_OPENING_M:g} mm)"
        )
    data.ctrl[fingers] = spec.closed_ctrl
    for k in range(30):  # 1.5 s of closing, checked every 50 ms
        mujoco.mj_step(model, data, nstep=steps)
        closed, _ = check(f"closing, at {50 * (k + 1)} ms")
    gap_closed = pad_gap(model, data, spec)
    moved = closed - opened
    if not (moved[0, 0] > MIN_TRAVEL_M and moved[1, 0] < -MIN_TRAVEL_M):
        raise InputError(
            "the fingers do not close towards each other along the grasp site's x: from "
            f"open_ctrl to closed_ctrl the left pad moves {1000 * moved[0, 0]:+.1f} mm and the "
            f"right one {1000 * moved[1, 0]:+.1f} mm along x (the left must move +x, the right -x)"
        )
    sideways = float(np.abs(moved[:, 1]).max())
    if sideways > MAX_SIDEWAYS_M:
        raise InputError(
            f"a pad moves {1000 * sideways:.1f} mm along the grasp site's y while closing "
            f"(at most {1000 * MAX_SIDEWAYS_M:g} mm)"
        )
    if gap_closed >= MEASURE_BLOCK_M:
        raise InputError(
            f"the fingers close only to {1000 * gap_closed:.1f} mm: graspsim measures the "
            f"squeeze on a {1000 * MEASURE_BLOCK_M:g} mm part (close below it)"
        )
    return {"open_gap_m": float(gap_open), "closed_gap_m": float(gap_closed)}


def palm_behind_grasp(model, spec: GripperSpec) -> float:
    """How far behind the grasp origin (along -approach) the centre of the palm's front
    collider lies: of the colliders fixed to the flange, the one that reaches furthest along
    the approach."""
    import mujoco

    from graspsim.assets.grippers.measure import _in_subtree, _reach

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, spec.grasp_site)
    mount = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, spec.mount_site)
    flange = int(model.site_bodyid[mount])
    approach = data.site_xmat[site].reshape(3, 3)[:, 2]
    palm = [
        g
        for g in range(model.ngeom)
        if _in_subtree(model, int(model.geom_bodyid[g]), flange)
        and model.body_weldid[model.geom_bodyid[g]] == model.body_weldid[flange]
        and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]
    if not palm:
        raise InputError("no collider is fixed to the flange: the hand has no palm")
    front = max(palm, key=lambda g: _reach(model, data, g, approach))
    rotation = data.geom_xmat[front].reshape(3, 3)
    centre = data.geom_xpos[front] + rotation @ model.geom_aabb[front][:3]
    return float((data.site_xpos[site] - centre) @ approach)


def validate_gripper(
    spec: GripperSpec, palm_behind_grasp_m: float | None = None
) -> tuple[GripperSpec, dict[str, Any]]:
    """Check ``spec``'s model against the frame rules and measure it (its figures are ignored).

    Returns the spec with the measured figures (``max_opening_m``, ``finger_force_n``,
    ``pad_size_m``, and ``palm_behind_grasp_m`` unless given) and what
    :func:`~graspsim.assets.grippers.measure.measure_gripper` measured, plus the closed gap.
    :class:`InputError` names the first rule broken."""
    from graspsim.assets.grippers.measure import measure_gripper

    model = _load(spec)
    _check_structure(model, spec)
    import mujoco

    pads = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, p) for p in spec.pads]
    x, y, z = (float(v) for v in 2 * model.geom_size[pads[0]])
    sizes = (x, y, z)
    spec = replace(spec, pad_size_m=sizes)
    gaps = _check_closing(model, spec)
    palm = palm_behind_grasp(model, spec) if palm_behind_grasp_m is None else palm_behind_grasp_m
    if palm <= 0:
        raise InputError(
            f"the palm's front collider lies {-1000 * palm:.1f} mm beyond the grasp origin"
        )
    try:
        figures = measure_gripper(spec, block_width_m=MEASURE_BLOCK_M)
    except GraspsimError as exc:
        raise InputError(f"the hand cannot be measured ({exc})") from None
    if not np.isfinite(figures["finger_force_n"]) or figures["finger_force_n"] < MIN_FORCE_N:
        raise InputError(
            f"the pads squeeze a {1000 * MEASURE_BLOCK_M:g} mm part with "
            f"{figures['finger_force_n']:.2f} N (at least {MIN_FORCE_N:g} N): do the finger "
            "actuators drive the finger joints, and does closed_ctrl close them?"
        )
    spec = replace(
        spec,
        max_opening_m=float(figures["max_opening_m"]),
        finger_force_n=float(figures["finger_force_n"]),
        pad_size_m=sizes,
        palm_behind_grasp_m=float(palm),
    )
    figures = {**figures, "palm_behind_grasp_m": float(palm), **gaps}
    return spec, figures


# ------------------------------------------------------------------------------ the store


def _claim_warnings(claims: dict[str, Any], figures: dict[str, Any]) -> list[str]:
    """The spec's claims that the measurement contradicts by more than 10 %."""
    notes = []
    for key, claimed in claims.items():
        measured = figures[key]
        try:
            a = np.asarray(claimed, dtype=float).reshape(-1)
            b = np.asarray(measured, dtype=float).reshape(-1)
            off = a.shape != b.shape or bool(np.any(np.abs(a - b) > 0.1 * np.abs(b) + 1e-9))
        except (TypeError, ValueError):
            off = True
        if off:
            notes.append(f"{key}: the spec says {claimed!r}, measured {measured!r} (stored)")
    return notes


def add_user_gripper(
    toml_path: Path, name: str | None = None, overwrite: bool = False
) -> tuple[GripperSpec, dict[str, Any], list[str]]:
    """Read, copy, validate and store a user hand; ``(spec, figures, warnings)``. Nothing is
    left under ``$GRASPSIM_HOME`` unless every check passes."""
    request = read_spec(toml_path, name)
    final = paths.user_grippers_dir() / request.name
    if final.exists() and not overwrite:
        raise InputError(f"gripper {request.name!r} exists (use --overwrite to replace it)")
    with paths.staged_folder(final) as staging:
        mjcf_path = copy_model(request.mjcf_path, staging / MODEL_DIR)
        provisional = GripperSpec(
            name=request.name,
            mjcf_path=mjcf_path,
            **request.fields,
            max_opening_m=0.0,
            finger_force_n=0.0,
            pad_size_m=(0.0, 0.0, 0.0),
            palm_behind_grasp_m=0.0,
        )
        spec, figures = validate_gripper(provisional, request.palm_behind_grasp_m)
        from graspsim.assets.gripper_json import spec_to_dict

        record = {
            "spec": spec_to_dict(spec),
            "figures": figures,
            "source": {"spec": str(request.toml_path.resolve()), "mjcf": str(request.mjcf_path)},
        }
        (staging / SPEC_FILE).write_text(json.dumps(record, indent=2) + "\n")
        if final.exists() and not overwrite:
            raise InputError(f"gripper {request.name!r} exists (use --overwrite to replace it)")
    stored = load_user_gripper(request.name)
    assert stored is not None
    return stored, figures, _claim_warnings(request.claims, figures)


def load_user_gripper(name: str) -> GripperSpec | None:
    """The user hand called ``name``, or None where there is none."""
    from graspsim.assets.gripper_json import spec_from_dict

    if not _name_ok(name):
        return None
    folder = paths.user_grippers_dir() / name
    record_path = folder / SPEC_FILE
    if not record_path.is_file():
        return None
    try:
        record = json.loads(record_path.read_text())
        spec = record["spec"]
        return spec_from_dict(spec, folder / MODEL_DIR / str(spec["mjcf_file"]))
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"user gripper {name!r}: its {record_path} is broken ({exc})") from None


def user_gripper_names() -> list[str]:
    """The user hands' names, sorted."""
    folder = paths.user_grippers_dir()
    if not folder.is_dir():
        return []
    return sorted(
        entry.name
        for entry in folder.iterdir()
        if not entry.name.startswith(".") and _name_ok(entry.name)
        and (entry / SPEC_FILE).is_file()
    )  # fmt: skip


def remove_user_gripper(name: str) -> None:
    """Delete the user hand called ``name``; :class:`InputError` where there is none."""
    from graspsim.assets.grippers import GRIPPERS

    if name in GRIPPERS:
        raise InputError(f"{name!r} is a built-in hand: only user hands can be removed")
    if not _name_ok(name) or not (paths.user_grippers_dir() / name / SPEC_FILE).is_file():
        raise InputError(f"no user gripper named {name!r}")
    shutil.rmtree(paths.user_grippers_dir() / name)
