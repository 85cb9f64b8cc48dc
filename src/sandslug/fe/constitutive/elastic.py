"""Isotropic linear (hypo)elasticity: the steel block and face sheet (paper §3.2).

The elastic predictor of this module is every law's elastic part (Eq. 3.10 with ε̇^p = 0):
σ ← R σ R^T + C:D dt with the isotropic stiffness C (Lamé λ, μ), plane strain (dε_33 = 0).
"""

from __future__ import annotations

import math

import numba as nb

from .layout import Material, material

LAW_ID = 0
NAME = "elastic"
N_CON = 0  # per-call constants beyond λ, μ
N_HIST = 0  # history columns
CRUSHES = False  # the critical dt needs no allowance for a crushed state


def elastic(density: float, modulus: float, poisson: float, name: str = "steel") -> Material:
    """Isotropic linear elastic solid (the steel block and face sheet, §3.2)."""
    return material(name, density, modulus, poisson, LAW_ID)


@nb.njit(cache=True, inline="always")
def p_wave_speed(E_, nu, rho):
    """The plane-strain dilatational (P-wave) speed c_p = √(E(1−ν)/((1+ν)(1−2ν)ρ)): the one
    formula of the critical dt (CST and quad kernels), the transit times and the dispersion rows
    (:func:`sandslug.fe.materials.p_wave_speed` of a material row). c_p² ρ is the constrained
    modulus :func:`sandslug.fe.materials.constrained_modulus` (kept in its own rounding order)."""
    return math.sqrt(E_ * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))


@nb.njit(cache=True, inline="always")
def predictor(r11, r22, s33, r12, d11, d22, g12, lam, mu):
    """The rotated stress (r11, r22, s33, r12) plus C:D dt (d11, d22 and g12 = 2 D_12 dt)."""
    tr = d11 + d22
    t11 = r11 + lam * tr + 2.0 * mu * d11
    t22 = r22 + lam * tr + 2.0 * mu * d22
    t33 = s33 + lam * tr
    t12 = r12 + mu * g12
    return t11, t22, t33, t12


@nb.njit(cache=True, inline="always")
def prepare(mtab, k, dt, mcon):
    """Nothing beyond λ, μ."""
    return


@nb.njit(cache=True, inline="always")
def yields(t11, t22, t33, t12, mtab, k, hist, e):
    """Never: the trial stress is the answer."""
    return False


@nb.njit(cache=True, inline="always")
def flow(t11, t22, t33, t12, mtab, mcon, k, hist, e):
    """Not reached (:func:`yields` is False); the interface's signature and result."""
    return t11, t22, t33, t12, 0.0, 0.0, False
