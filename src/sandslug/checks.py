"""Checks of a spec that need more than its own fields: time-step limits and the target's own.

:func:`check_run` raises :class:`~sandslug.errors.SandslugError` for a ``run.dt`` above the
discs' stability limit (the FE scenarios check theirs with :func:`check_dt`, as it depends on the
mesh) and returns the target's warnings (one line each, e.g. a plate core's mesh too coarse for
its shock), also issued as :class:`MeshWarning`.

For tests only, ``SANDSLUG_UNSAFE_DT=1`` in the environment lets an unstable ``run.dt`` through,
to exercise the blow-up diagnostics.
"""

from __future__ import annotations

import os
import warnings

from .dem.laws import hooke
from .errors import SandslugError
from .spec import Spec


class MeshWarning(UserWarning):
    """The mesh is too coarse for what it must resolve."""


def unsafe_dt_allowed() -> bool:
    return os.environ.get("SANDSLUG_UNSAFE_DT") == "1"


def check_dt(dt: float, limit: float, which: str, why: str = "", default: str = "") -> None:
    """Refuse ``run.dt`` = ``dt`` above the ``which`` stability limit ``limit``: one message for
    every engine (``why``: how the limit is computed; ``default``: what leaving run.dt out
    gives)."""
    if dt > limit and not unsafe_dt_allowed():
        why = f" ({why})" if why else ""
        default = f" for {default}" if default else ""
        raise SandslugError(
            f"run.dt = {dt:.4g} s exceeds the {which} stability limit {limit:.4g} s{why}; "
            f"give run.dt <= {limit:.4g} s, or leave it out{default}", "run.dt")


def check_fe_dt(dt: float, limit: float) -> None:
    """Refuse ``run.dt`` above the FE stability limit of the mesh (pulse and coupled runs)."""
    check_dt(dt, limit, "FE")


def dem_dt_limit(spec: Spec) -> float:
    """Stability limit of velocity Verlet for the stiffest contact (the contact law's
    :func:`~sandslug.dem.laws.hooke.verlet_dt_limit`), the disc–disc m_eff = m_p/2."""
    s = spec.sand
    return hooke.verlet_dt_limit(s.normal_stiffness(), 0.5 * s.particle_mass)


def check_run(spec: Spec) -> list[str]:
    if spec.run.load == "sand" and spec.run.dt is not None:
        check_dt(spec.run.dt, dem_dt_limit(spec), "discs'", "2 sqrt(m_eff/K_n)",
                 f"{spec.run.dt_fraction:g} t_e")
    msgs = spec.target.checks(spec.sand)
    for m in msgs:
        warnings.warn(m, MeshWarning, stacklevel=2)
    return msgs
