"""graspsim: physics-validated, action-labelled grasp datasets for robot manipulation.

The pipeline flows one way::

    assets -> scene -> sampling -> simulation -> dataset -> learning -> planning

``graspsim.assets`` holds what things *are* (gripper, robot, kitchen objects, mesh import);
``graspsim.scene`` composes them into a MuJoCo model; later stages read only what earlier
stages produce.
"""

import os

# Off-screen rendering needs a GL backend chosen before mujoco or dm_control is imported;
# EGL works on the CPU (Mesa llvmpipe) where no display is present.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from graspsim.errors import GraspsimError, InputError  # noqa: E402

__version__ = "0.1.0"
__all__ = ["GraspsimError", "InputError", "__version__"]
