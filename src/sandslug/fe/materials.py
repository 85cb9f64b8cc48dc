"""Materials of the FE models: isotropic elastic steel, the foam core of Eqs (3.7)–(3.12) and
J2 (von Mises) elastic–plastic metal.

A material is one row of a float64 table (so the numba kernels take a plain array); the columns
are named in :mod:`sandslug.fe.constitutive.layout` (RHO, E, NU, KIND) and in each law's module
(the foam's Y, EPS_D, H_T, ETA in :mod:`sandslug.fe.constitutive.foam_overstress`, J2's SIG_Y,
H_ISO, CS_D, CS_Q in :mod:`sandslug.fe.constitutive.j2`). This module
gathers them with the constructors for the scenarios, tests and benchmarks:

===== ======== =========================================================================
col   name     meaning
===== ======== =========================================================================
0     RHO      initial density ρ (kg/m³)
1     E        Young's modulus (E or E_c)
2     NU       Poisson's ratio (ν or ν_c)
3     KIND     the law: ELASTIC (0), FOAM (1) (decoupled orthotropic over-stress plasticity) or
               J2 (2) (von Mises plasticity, isotropic hardening, optional Cowper–Symonds)
4     Y        foam: strength Y_i = σ_c of every component (Eq. 3.9)
5     EPS_D    foam: densification threshold of the transverse plastic strain, as a logarithmic
               strain: −ln(1 − ε_D) for the paper's nominal ε_D (the kernel integrates D dt)
6     H_T      foam: plastic hardening modulus beyond ε_D, dY_2/d(−ε^p_2); inf: elastic
               lock-up at ε_D (see :func:`foam`)
7     ETA      foam: viscosity η (Pa s) of the over-stress law (3.9)
4     SIG_Y    J2: initial yield stress σ_y (Pa)
5     H_ISO    J2: linear isotropic hardening (plastic) modulus H = dσ_Y/dε̄^p (Pa)
6     CS_D     J2: Cowper–Symonds D (1/s); 0: rate independent
7     CS_Q     J2: Cowper–Symonds exponent q; 0: rate independent
===== ======== =========================================================================
"""

from __future__ import annotations

from .constitutive import ELASTIC, FOAM, J2
from .constitutive.elastic import elastic
from .constitutive.elastic import p_wave_speed as _p_wave_speed
from .constitutive.foam_overstress import EPS_D, ETA, H_T, Y, foam, locks, plastic_modulus
from .constitutive.j2 import CS_D, CS_Q, H_ISO, SIG_Y, j2, rate_sensitive
from .constitutive.layout import E, KIND, N_COLS, NU, RHO, Material, table

__all__ = ["RHO", "E", "NU", "KIND", "Y", "EPS_D", "H_T", "ETA", "SIG_Y", "H_ISO", "CS_D", "CS_Q",
           "N_COLS", "ELASTIC", "FOAM", "J2", "Material", "elastic", "foam", "j2", "locks",
           "plastic_modulus", "rate_sensitive", "table", "p_wave_speed", "constrained_modulus"]


def p_wave_speed(row) -> float:
    """Plane-strain dilatational speed of a material row, c_p² = E(1−ν)/((1+ν)(1−2ν)ρ)
    (:func:`sandslug.fe.constitutive.elastic.p_wave_speed`, the kernels' own)."""
    return float(_p_wave_speed(float(row[E]), float(row[NU]), float(row[RHO])))


def constrained_modulus(E_: float, nu: float) -> float:
    """M = E(1−ν)/((1+ν)(1−2ν)), the modulus of uniaxial strain (laterally held, plane strain):
    ρ c_p² of :func:`p_wave_speed`."""
    return E_ * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
