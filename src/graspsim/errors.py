"""Exception types of graspsim.

Every error a user can cause (a broken mesh, an unknown object, a bad flag) is an
:class:`InputError`; the CLI prints it as one ``error: ...`` line and exits with code 2.
"""


class GraspsimError(Exception):
    """Base class of every exception graspsim raises on purpose."""


class InputError(GraspsimError):
    """Input the user supplied cannot be used (bad mesh, unknown name, invalid value)."""


class MeshError(InputError):
    """A mesh cannot be imported: empty, not a mesh, non-finite, degenerate or unrepairable."""


class UnknownObjectError(InputError):
    """No object of that name is in the built-in or the user library."""


class ModelError(GraspsimError):
    """An MJCF model failed to compile or violates an invariant graspsim relies on."""


class SimulationError(GraspsimError):
    """A rollout was asked of a state that cannot give it (an action from a lift that did not
    hold the object)."""
