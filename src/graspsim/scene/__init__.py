"""Scenes: the kitchen arena and the models attached into it (object, floating gripper, robot).

``kitchen`` composes MJCF (what is where); ``hand_world`` compiles the kitchen with one object and
the floating gripper once and gives trials and samplers named access to it.
"""

from graspsim.scene.kitchen import (
    BIN_CENTER,
    COLLISION_GROUP,
    OBJECT_SPOT,
    TABLE_TOP_Z,
    TARGET_GLASS_CENTER,
    VISUAL_GROUP,
    add_object,
    compile_model,
    kitchen_arena,
    object_model,
    object_scene,
)

__all__ = [
    "BIN_CENTER",
    "COLLISION_GROUP",
    "OBJECT_SPOT",
    "TABLE_TOP_Z",
    "TARGET_GLASS_CENTER",
    "VISUAL_GROUP",
    "add_object",
    "compile_model",
    "kitchen_arena",
    "object_model",
    "object_scene",
]
