"""Discrete-particle (DEM) engine: 2D discs, contact law of §3.1, rigid walls, the sand slug.

Public API::

    run_rigid_target(spec, progress=None) -> SimResult      # the slug against a rigid target
    export_lammps(spec, out_dir, wall_friction=None) -> dict # LAMMPS input + data, same slug
    make_slug(sand) -> Slug                                  # the random slug at ρ̄
    DemSystem, ContactModel                                  # the engine (for coupled runs)
"""

from __future__ import annotations

from .lammps import export_lammps
from .packing import Slug, make_slug
from .rigid import run_rigid_target
from .state import ContactModel, DemSystem

__all__ = ["run_rigid_target", "export_lammps", "make_slug", "Slug", "DemSystem", "ContactModel"]
