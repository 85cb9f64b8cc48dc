"""Discrete-particle (DEM) engine: 2D discs, contact law of §3.1, rigid walls, the sand slug.

Public API::

    run_rigid_target(spec, progress=None) -> SimResult      # the slug against a rigid target
    export_lammps(spec, out_dir, wall_friction=None) -> dict # LAMMPS input + data, same slug
    make_slug(sand) -> Slug                                  # the random slug at ρ̄
    DemSystem, ContactModel                                  # the engine (for coupled runs)
"""

from __future__ import annotations

from pathlib import Path


def _drop_stale_numba_cache() -> None:
    """numba's on-disk cache only tracks the file that defines a kernel, not the kernels it
    calls from other files: drop every cached kernel of this package when any of its sources is
    newer than the oldest cache index, so that an edited contact law is never run stale."""
    here = Path(__file__).parent
    cache = here / "__pycache__"
    try:
        idx = list(cache.glob("*.nbi"))
        if not idx:
            return
        newest = max(p.stat().st_mtime for p in here.glob("*.py"))
        if min(p.stat().st_mtime for p in idx) < newest:
            for p in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
                try:
                    p.unlink()
                except OSError:
                    pass
    except (OSError, ValueError):
        pass


_drop_stale_numba_cache()

from .lammps import export_lammps  # noqa: E402
from .packing import Slug, make_slug  # noqa: E402
from .rigid import run_rigid_target  # noqa: E402
from .state import ContactModel, DemSystem  # noqa: E402

__all__ = ["run_rigid_target", "export_lammps", "make_slug", "Slug", "DemSystem", "ContactModel"]
