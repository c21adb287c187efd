"""What a robot sees: RGB-D views of an object where its labels are simulated.

- :mod:`~graspsim.views.cameras`: camera poses (OpenCV axes) and intrinsics, the TIAGo head
  camera and the seeded shell cameras, conversions to and from MuJoCo's camera convention;
- :mod:`~graspsim.views.render`: RGB, depth in metres and segmentation of a compiled scene;
- :mod:`~graspsim.views.noise`: the structured-light depth noise model (``--depth-noise``);
- :mod:`~graspsim.views.cloud`: back-projection into point clouds (pure numpy);
- :mod:`~graspsim.views.observe`: one view of an object on the trial table, and its npz.

``docs/views.md`` documents the cameras, the noise model and the npz layout.
"""

from graspsim.views.cloud import back_project, point_cloud, view_point_cloud

__all__ = ["back_project", "point_cloud", "view_point_cloud"]
