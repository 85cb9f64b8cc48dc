"""Checks of a spec that need more than its own fields: time-step limits and mesh resolution.

:func:`check_run` raises :class:`~sandslug.errors.SandslugError` for a ``run.dt`` above the
discs' stability limit (the FE engines check theirs, which depend on the mesh) and returns
warnings (one line each) for a mesh that cannot resolve the foam's shock.

For tests only, ``SANDSLUG_UNSAFE_DT=1`` in the environment lets an unstable ``run.dt`` through,
to exercise the blow-up diagnostics.
"""

from __future__ import annotations

import math
import os
import warnings

from .errors import SandslugError
from .spec import Spec


class MeshWarning(UserWarning):
    """The mesh is too coarse for what it must resolve."""


def unsafe_dt_allowed() -> bool:
    return os.environ.get("SANDSLUG_UNSAFE_DT") == "1"


def dem_dt_limit(spec: Spec) -> float:
    """Stability limit of velocity Verlet for the stiffest contact: 2/ω, ω² = K_n/m_eff, with the
    disc–disc m_eff = m_p/2."""
    s = spec.sand
    return 2.0 * math.sqrt(0.5 * s.particle_mass / s.normal_stiffness())


def check_run(spec: Spec) -> list[str]:
    msgs: list[str] = []
    if spec.run.load == "sand" and spec.run.dt is not None and not unsafe_dt_allowed():
        lim = dem_dt_limit(spec)
        if spec.run.dt > lim:
            raise SandslugError(
                f"run.dt = {spec.run.dt:.4g} s exceeds the discs' stability limit {lim:.4g} s "
                f"(2 sqrt(m_eff/K_n)); give run.dt <= {lim:.4g} s, or leave it out for t_e/10",
                "run.dt")
    t = spec.target
    if t.kind == "plate":
        d = t.plate(spec.sand)
        eta = t.core_viscosity_for(spec.sand)
        l_shock = eta * t.eps_D / (d.rho_c * spec.sand.velocity)  # Eq. (3.12)
        h_el = d.c / t.core_layers
        if l_shock < 2.0 * h_el:
            msgs.append(
                f"the core's mesh (c/{t.core_layers} = {h_el:.3g} m) is too coarse for its shock "
                f"width l = {l_shock:.3g} m (Eq. 3.12): use core_layers >= "
                f"{math.ceil(2.0 * d.c / l_shock)} to resolve it with 2 elements")
    for m in msgs:
        warnings.warn(m, MeshWarning, stacklevel=2)
    return msgs
