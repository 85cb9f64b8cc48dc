"""The slug of a spec's ``[sand]`` as the DEM engine's plain inputs: the packed discs or spheres
and the contact law's model (the only place that reads ``[sand]`` for the engine)."""

from __future__ import annotations

from ..dem.laws import LAWS
from ..dem.packing import Slug, make_slug
from ..dem.packing3d import Slug3, make_slug3
from ..errors import SpecError
from ..spec import SandSpec


def slug_for(sand: SandSpec, y0: float = 0.0) -> Slug:
    """The random slug of discs of ``sand`` with its front at x_2 = ``y0`` (:func:`make_slug`)."""
    if sand.dimension != 2:
        raise SpecError("this target takes 2D sand (sand.dimension = 2); 3D sand strikes the "
                        "rigid targets (kind rigid or rigid_disc)", "sand.dimension")
    return make_slug(sand.width, sand.height, sand.diameter, sand.rho_bar, sand.particle_mass,
                     sand.velocity, sand.tail_velocity, sand.seed, sand.lateral, y0=y0)


def slug3_for(sand: SandSpec, z0: float = 0.0) -> Slug3:
    """The random slug of spheres of ``sand`` (3D) with its front at x_3 = ``z0``
    (:func:`sandslug.dem.packing3d.make_slug3`), the model of ``sand.model_symmetry``."""
    return make_slug3(sand.shape, sand.width, sand.height, sand.diameter, sand.rho_bar,
                      sand.density, sand.velocity, sand.tail_velocity, sand.seed,
                      sand.model_symmetry, sand.depth, z0, sand.diameter_spread)


def contact_model(sand: SandSpec):
    """The contact law ``sand.contact_law`` with the numbers of ``sand`` (each law module's
    ``model_from``: one place per law)."""
    return LAWS[sand.contact_law].model_from(sand)
