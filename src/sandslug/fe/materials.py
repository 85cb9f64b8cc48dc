"""Material tables for the FE kernels: isotropic elastic steel and the foam core of Eqs (3.7)–(3.12).

A material is one row of a float64 table (so the numba kernels take a plain array):

===== ======== =========================================================================
col   name     meaning
===== ======== =========================================================================
0     RHO      initial density ρ (kg/m³)
1     E        Young's modulus (E or E_c)
2     NU       Poisson's ratio (ν or ν_c)
3     KIND     0: linear elastic, 1: foam (decoupled orthotropic over-stress plasticity)
4     Y        strength Y_i = σ_c of every component (Eq. 3.9, "isotropic plastic response")
5     EPS_D    densification threshold of the transverse plastic strain, as a logarithmic
               strain: −ln(1 − ε_D) for the paper's nominal ε_D (the kernel integrates D dt)
6     H_T      plastic hardening modulus beyond ε_D, dY_2/d(−ε^p_2) (see :func:`foam`)
7     ETA      viscosity η (Pa s) of the over-stress law (3.9)
===== ======== =========================================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SandslugError

RHO, E, NU, KIND, Y, EPS_D, H_T, ETA = range(8)
N_COLS = 8
ELASTIC, FOAM = 0, 1


@dataclass(frozen=True)
class Material:
    name: str
    row: tuple

    @property
    def kind(self) -> int:
        return int(self.row[KIND])


def elastic(density: float, modulus: float, poisson: float, name: str = "steel") -> Material:
    """Isotropic linear elastic solid (the steel block and face sheet, §3.2)."""
    _check(density, modulus, poisson)
    return Material(name, (density, modulus, poisson, ELASTIC, 0.0, 0.0, 0.0, 0.0))


def foam(
    density: float, modulus: float, poisson: float, sigma_c: float, eps_D: float,
    E_t: float, eta: float, name: str = "foam",
) -> Material:
    """The core of §3.2: isotropic elasticity (Eq. 3.11), over-stress plasticity per component (3.9).

    All strengths are Y_i = σ_c; only the transverse component hardens, linearly beyond the
    compressive plastic strain ε_D. The paper gives the hardening as a *tangent modulus* E_t
    (paper-notes C10: default 0.1 E_c); we read it as the slope of the uniaxial-stress curve, so
    the plastic hardening modulus is H_t = E_c E_t / (E_c − E_t) (then E_c H_t/(E_c + H_t) = E_t).

    Strain measure: the kernel's strains are integrals of the rate of deformation D (logarithmic
    in uniaxial strain). ε_D is the paper's *nominal* densification strain (the lumped model's
    Δc/c of fully crushed foam, Eqs 2.3, 2.5), so the threshold stored is −ln(1 − ε_D): the foam
    densifies when it is crushed to (1 − ε_D) of its thickness. H_t is per unit logarithmic
    plastic strain.
    """
    _check(density, modulus, poisson)
    if not (sigma_c >= 0 and math.isfinite(sigma_c)):
        raise SandslugError(f"sigma_c = {sigma_c!r} must be >= 0", "sigma_c")
    if not (0 < eps_D < 1):
        raise SandslugError(f"eps_D = {eps_D!r} must lie in (0, 1)", "eps_D")
    if not (0 <= E_t < modulus):
        raise SandslugError(f"E_t = {E_t!r} must lie in [0, E_c = {modulus!r})", "hardening_modulus")
    if not (eta >= 0 and math.isfinite(eta)):
        raise SandslugError(f"eta = {eta!r} must be >= 0", "core_viscosity")
    H = modulus * E_t / (modulus - E_t)
    return Material(name, (density, modulus, poisson, FOAM, sigma_c, -math.log(1.0 - eps_D), H, eta))


def _check(rho, E_, nu):
    if not (rho > 0 and E_ > 0 and math.isfinite(rho) and math.isfinite(E_)):
        raise SandslugError(f"density {rho!r} and modulus {E_!r} must be > 0", "material")
    if not (-1 < nu < 0.5):
        raise SandslugError(f"poisson = {nu!r} must lie in (-1, 0.5)", "material")


def table(materials: list[Material]) -> np.ndarray:
    """The (n_materials, N_COLS) float64 table the kernels read (row index = material id)."""
    return np.ascontiguousarray(np.array([m.row for m in materials], dtype=np.float64))


def p_wave_speed(row) -> float:
    """Plane-strain dilatational speed c_p² = E(1−ν)/((1+ν)(1−2ν)ρ)."""
    E_, nu, rho = row[E], row[NU], row[RHO]
    return math.sqrt(E_ * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho))
