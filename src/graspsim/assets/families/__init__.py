"""Parametric kitchen objects: one generator per family, and the built-in named objects.

The package, one concept a module: :mod:`.spec` (what an instance is: spec, parameters,
jitter, materials), :mod:`.profiles` (the geometry), :mod:`.builders` (one generator per
family, :func:`generate`), :mod:`.catalogue` (the built-ins).

An object instance is an :class:`ObjectSpec`: a family, its parameters (metres) and a seed.
:func:`generate` turns a spec into a :class:`GeneratedObject`: a single watertight,
winding-consistent triangle mesh in the object frame (origin at the centre of the bottom face of
the AABB, +z up, resting on its flat base), the container opening recorded exactly from the
parameters, and the family's material and density.

Geometry. Bodies are solids of revolution (``trimesh.creation.revolve`` of a closed half-section
in the (r, z) plane, 64 sections) whose section already holds the wall: the outer profile and an
inner profile offset from it perpendicular to each segment (by ``base`` under the floor, by
``wall`` inside vertical walls, blended by slope in between). So a container is a true
thin-walled solid with a cavity open at the top and a flat rim at ``z = height``. Handles (tori,
rods) and spouts (a convex beak with a groove) are cut back to the middle of the wall and
boolean-unioned into the body with manifold3d, so the result is one solid and no face of an
attachment coincides with a wall surface. Walls are at least 2.5 mm.

Jitter. Every family takes ``jitter`` (default 0, at most 0.2): each size parameter except the
wall and floor thicknesses is multiplied by its own factor drawn uniformly from
``[1 - jitter, 1 + jitter]`` with ``numpy.random.default_rng(seed)``, in sorted parameter
order, so the same spec always gives the same mesh and the built-ins (jitter 0) are exact.
Factors that give an impossible shape (a handle above the rim, a plate well 10 mm deep) are
drawn again from the same stream, up to 20 times, which keeps :func:`generate` deterministic.

Materials (masses are ``mesh.volume * density``; the built-ins' are listed above
:data:`BUILTIN_OBJECTS`):

* cup, mug, plate, bowl: ceramic, 2300 kg/m^3;
* glass, bottle: soda-lime glass, 2500 kg/m^3;
* jug: polypropylene, 950 kg/m^3;
* can: aluminium at an *effective* 200 kg/m^3: a real can wall is ~0.1 mm thick, the mesh wall
  2.5 mm, so the density is scaled down until the empty ``coke_can`` weighs ~15 g;
* pan: aluminium, 2700 kg/m^3 (in steel the 3 mm walls and rod handle would weigh ~2 kg);
* pot: aluminium, 2700 kg/m^3 (in steel the 2.5 mm walls would weigh 1.3 to 1.9 kg, more than
  a 2 x 16 N parallel gripper holds by friction);
"""

from graspsim.assets.families.builders import FAMILIES, generate
from graspsim.assets.families.catalogue import BUILTIN_OBJECTS
from graspsim.assets.families.profiles import rests_upright
from graspsim.assets.families.spec import (
    FAMILY_DENSITY,
    FAMILY_MATERIAL,
    MAX_JITTER,
    MIN_WALL_M,
    GeneratedObject,
    ObjectSpec,
    family_defaults,
)

__all__ = [
    "BUILTIN_OBJECTS",
    "FAMILIES",
    "FAMILY_DENSITY",
    "FAMILY_MATERIAL",
    "MAX_JITTER",
    "MIN_WALL_M",
    "GeneratedObject",
    "ObjectSpec",
    "family_defaults",
    "generate",
    "rests_upright",
]
