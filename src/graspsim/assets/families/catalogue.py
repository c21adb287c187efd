"""The built-in kitchen: the named objects that ship with graspsim (jitter 0)."""

from __future__ import annotations

from graspsim.assets.families.spec import ObjectSpec

# The built-in named objects (jitter 0). Masses at the family density, from mesh.volume:
#   cup_small 105 g, cup_large 185 g; mug_classic 289 g, mug_tall 312 g, mug_wide 335 g;
#   glass_tumbler 169 g, glass_highball 225 g; bottle_wine 400 g, bottle_beer 247 g;
#   jug_water 295 g, jug_milk 189 g; coke_can 14.9 g, can_slim 12.3 g;
#   plate_dinner 657 g, plate_side 325 g; bowl_cereal 339 g, bowl_small 194 g, bowl_salad 714 g;
#   pan_frying 742 g (24 cm), pan_small 340 g (18 cm, 2.5 mm walls, a 16 mm handle rising 25
#   deg: light enough to lift by its handle, see the README); pot_small 0.44 kg, pot_stock
#   0.67 kg (aluminium).
BUILTIN_OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("cup_small", "cup", {"bottom_radius": 0.024, "top_radius": 0.033, "height": 0.075}),
    ObjectSpec("cup_large", "cup", {"bottom_radius": 0.030, "top_radius": 0.042, "height": 0.105}),
    ObjectSpec("mug_classic", "mug", {}),
    ObjectSpec(
        "mug_tall",
        "mug",
        {
            "bottom_radius": 0.036,
            "top_radius": 0.038,
            "height": 0.120,
            "handle_radius": 0.032,
            "handle_z": 0.062,
        },
    ),
    ObjectSpec(
        "mug_wide",
        "mug",
        {
            "bottom_radius": 0.048,
            "top_radius": 0.050,
            "height": 0.085,
            "handle_radius": 0.026,
            "handle_z": 0.044,
        },
    ),
    ObjectSpec("glass_tumbler", "glass", {}),
    ObjectSpec(
        "glass_highball",
        "glass",
        {"bottom_radius": 0.029, "top_radius": 0.031, "height": 0.150, "base": 0.010},
    ),
    ObjectSpec("bottle_wine", "bottle", {}),
    ObjectSpec(
        "bottle_beer",
        "bottle",
        {
            "body_radius": 0.031,
            "body_height": 0.130,
            "shoulder_height": 0.055,
            "neck_radius": 0.013,
            "height": 0.230,
        },
    ),
    ObjectSpec("jug_water", "jug", {}),
    ObjectSpec(
        "jug_milk",
        "jug",
        {
            "bottom_radius": 0.050,
            "top_radius": 0.046,
            "height": 0.160,
            "handle_radius": 0.038,
            "handle_z": 0.095,
            "spout_width": 0.028,
        },
    ),
    ObjectSpec("coke_can", "can", {}),
    ObjectSpec(
        "can_slim",
        "can",
        {"radius": 0.0265, "height": 0.134, "mouth_radius": 0.0085, "mouth_offset": 0.014},
    ),
    ObjectSpec("plate_dinner", "plate", {}),
    ObjectSpec(
        "plate_side",
        "plate",
        {"radius": 0.100, "foot_radius": 0.060, "height": 0.012, "thickness": 0.0045},
    ),
    ObjectSpec("bowl_cereal", "bowl", {}),
    ObjectSpec("bowl_small", "bowl", {"top_radius": 0.058, "foot_radius": 0.027, "height": 0.048}),
    ObjectSpec("bowl_salad", "bowl", {"top_radius": 0.110, "foot_radius": 0.050, "height": 0.090}),
    ObjectSpec("pan_frying", "pan", {}),
    ObjectSpec(
        "pan_small",
        "pan",
        {
            "top_radius": 0.090,
            "bottom_radius": 0.078,
            "height": 0.035,
            "wall": 0.0025,
            "base": 0.0025,
            "handle_length": 0.160,
            "handle_radius": 0.008,
            "handle_rise_deg": 25.0,
        },
    ),
    ObjectSpec("pot_small", "pot", {"radius": 0.075, "height": 0.090}),
    ObjectSpec("pot_stock", "pot", {}),
)
