"""Labelled grasp datasets in HDF5: the schema, a crash-safe writer, and the reader.

``graspsim.dataset.open(path)`` returns a :class:`Dataset` (grasps, labels per action, metrics,
the stored objects, ``to_frame()``). The layout is documented in ``docs/dataset.md`` and can be
read with plain h5py.
"""

from graspsim.dataset.objects import StoredObject
from graspsim.dataset.reader import (
    FRAME_COLUMNS,
    ROBUST_FRAME_COLUMNS,
    Dataset,
    differences,
    open,
)
from graspsim.dataset.schema import FORMAT_VERSION, REASONS

__all__ = [
    "FORMAT_VERSION",
    "FRAME_COLUMNS",
    "REASONS",
    "ROBUST_FRAME_COLUMNS",
    "Dataset",
    "StoredObject",
    "differences",
    "open",
]
