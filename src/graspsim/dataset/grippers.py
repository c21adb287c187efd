"""Hands as a dataset stores them: the spec, the measured figures and the model's files.

A :class:`StoredGripper` holds everything that decides a hand's physics: its
:class:`~graspsim.assets.grippers.GripperSpec` (the names in its MJCF, its ctrl range and
figures), the figures :func:`~graspsim.assets.grippers.measure.measure_gripper` measured when the
dataset was made, and every file of the hand's model folder (the MJCF and its meshes), so that a
dataset file is self-contained: :meth:`StoredGripper.materialize` rebuilds the spec on a machine
that never had the hand. A built-in hand whose stored spec and model equal the package's is the
package's own spec.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from graspsim import paths
from graspsim.assets.gripper_json import spec_from_dict, spec_to_dict
from graspsim.errors import InputError

if TYPE_CHECKING:  # the hands' models load dm_control: imported where they are used
    from graspsim.assets.grippers import GripperSpec


def model_files(spec: GripperSpec) -> dict[str, bytes]:
    """Every file of the hand's model folder (the MJCF's folder), by path relative to it."""
    folder = Path(spec.mjcf_path).parent
    return {
        path.relative_to(folder).as_posix(): path.read_bytes()
        for path in sorted(folder.rglob("*"))
        if path.is_file() and not path.name.startswith(".")
    }


def files_sha256(files: Mapping[str, bytes]) -> str:
    """sha256 over the files in path order: each path (UTF-8), a NUL, its length, its bytes."""
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode() + b"\0" + str(len(files[name])).encode() + b"\0")
        digest.update(files[name])
    return digest.hexdigest()


@dataclass(frozen=True, eq=False)
class StoredGripper:
    """One hand of a dataset: ``spec`` (:func:`spec_to_dict`), ``figures`` (as measured), and
    ``files`` (the model folder)."""

    spec: dict[str, Any]
    figures: dict[str, Any]
    files: dict[str, bytes]

    @property
    def name(self) -> str:
        return str(self.spec["name"])

    @property
    def model_sha256(self) -> str:
        return files_sha256(self.files)

    @classmethod
    def from_spec(cls, spec: GripperSpec, figures: Mapping[str, Any] | None = None):
        """The stored form of a hand, its figures measured now unless given."""
        if figures is None:
            from graspsim.assets.grippers.measure import measure_gripper

            figures = measure_gripper(spec)
        return cls(spec_to_dict(spec), dict(figures), model_files(spec))

    @classmethod
    def default(cls) -> StoredGripper:
        """The hand of a file made before hands were stored: the default hand (TIAGo's), its
        figures those of its spec (nothing was measured then)."""
        from graspsim.assets.grippers import DEFAULT_GRIPPER

        spec = DEFAULT_GRIPPER
        figures = {
            "name": spec.name,
            "max_opening_m": spec.max_opening_m,
            "finger_force_n": spec.finger_force_n,
            "pad_size_m": list(spec.pad_size_m),
        }
        return cls(spec_to_dict(spec), figures, model_files(spec))

    def materialize(self, root: Path | None = None) -> GripperSpec:
        """The hand as a :class:`GripperSpec`: the package's own where the stored spec and
        model equal a built-in's, else its files written once into ``root`` (default: the
        graspsim cache) under a folder named by their content."""
        from graspsim.assets.grippers import GRIPPERS

        builtin = GRIPPERS.get(self.name)
        if (
            builtin is not None
            and spec_to_dict(builtin) == self.spec
            and files_sha256(model_files(builtin)) == self.model_sha256
        ):
            return builtin
        root = root or paths.cache_dir() / "dataset_grippers"
        folder = root / f"{self.name}-{self.model_sha256[:16]}"
        mjcf = folder / str(self.spec["mjcf_file"])
        if not mjcf.is_file():
            self._write(folder)
        return spec_from_dict(self.spec, mjcf)

    def _write(self, folder: Path) -> None:
        """The files under a temporary name, renamed into place (atomic, as objects are)."""
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".tmp-{self.name}-", dir=folder.parent))
        try:
            for name, data in self.files.items():
                target = staging / name
                if ".." in Path(name).parts or Path(name).is_absolute():
                    raise InputError(f"a stored gripper file has an unsafe path: {name!r}")
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
            try:
                os.replace(staging, folder)
            except OSError:
                if not folder.is_dir():
                    raise
        finally:
            if staging.exists():
                shutil.rmtree(staging, ignore_errors=True)
