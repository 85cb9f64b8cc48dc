"""Closed forms of clamped plates: elastic fundamental frequencies and Jones' rigid-plastic
approximate method for a uniform impulse (issue 23; the beams' are in :mod:`.beams`).

**Frequencies** (Kirchhoff plates, Leissa, *Vibration of Plates*, NASA SP-160, 1969):
f_1 = (k/2π) √(D/(ρH))/L², D = E H³/(12(1 − ν²)), with k = 10.2158 and L = R for the clamped
circular plate, k = 35.99 and L = a for the clamped square plate of side a.

**Jones' approximate method, clamped circular plate** (Jones, *Structural Impact*, 1989, Ch. 7,
§7.9, the method of §7.4 applied to a plate): the static collapse profile w = W(1 − r/R), the
square yield curve |M_r|, |M_θ| ≤ M_0, |N_r| ≤ N_0 (M_0 = σ_0H²/4, N_0 = σ_0H, no
circumferential stretch), a uniform impulse V_0 on the areal mass m = ρH. The energy rate of the
profile, (π m R²/6) Ẅ Ẇ = −D, with the dissipation D = 2π M_0 Ẇ (the rim's hinge)
+ 2π M_0 Ẇ (κ̇_θ = Ẇ/(R r) over the plate) + π N_0 W Ẇ (ε̇_r = W Ẇ/R²), is

    Ẅ = −ω² (W + H),   ω² = 24 M_0/(m R² H) = 6 σ_0/(ρ R²),

with the initial Ẇ_0 = 2 V_0 that conserves the moment of momentum about the rim
(∫ m V_0 (R − r) 2πr dr = ∫ m Ẇ_0 (1 − r/R)(R − r) 2πr dr). So (W + H)² = H² + Ẇ_0²/ω² and

    W_f/H = (1 + 2λ/3)^½ − 1,   λ = ρ V_0² R²/(σ_0 H²),   T = arctan(2V_0/(ωH))/ω.

The square yield curve **circumscribes** the exact interaction curve of a solid section
(M/M_0 + (N/N_0)² = 1): the plate it describes is too strong and W_circ is a lower bound on
the rigid-plastic deflection; the curve 0.618× as large **inscribes** it (Jones Ch. 7, as for
the beams) and gives the upper bound, λ/0.618 in the same formula. A sandwich (faces h, centroid
distance d) is the same with M_0 = σ_0 h d, N_0 = 2σ_0 h, its areal mass, and H → 4M_0/N_0 = 2d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import SandslugError
from .beams import INSCRIBING_FACTOR, YIELD_CURVES

K_CIRCULAR = 10.2158  # clamped circular plate, f_1 = (k/2π) √(D/ρH)/R² (Leissa 1969)
K_SQUARE = 35.99  # clamped square plate, /a²


def flexural_rigidity(E: float, nu: float, H: float) -> float:
    """D = E H³/(12(1 − ν²))."""
    return E * H ** 3 / (12.0 * (1.0 - nu * nu))


def clamped_frequency(shape: str, D: float, areal_mass: float, size: float) -> float:
    """f_1 (Hz) of a clamped Kirchhoff plate: ``shape`` circular (``size`` = R) or square
    (``size`` = a), bending stiffness D, mass per area ρH."""
    if shape == "circular":
        k = K_CIRCULAR
    elif shape == "square":
        k = K_SQUARE
    else:
        raise SandslugError(f"shape = {shape!r}; valid: circular, square", "shape")
    return k / (2.0 * math.pi) * math.sqrt(D / areal_mass) / size ** 2


def impulse_parameter(rho: float, V0: float, R: float, sigma_0: float, H: float) -> float:
    """λ = ρ V_0² R²/(σ_0 H²)."""
    return rho * V0 * V0 * R * R / (sigma_0 * H * H)


@dataclass(frozen=True)
class ImpulsivePlate:
    lam: float  # ρV_0²R²/(σ_0 H²) (monolithic); the sandwich's Ẇ_0²/(ω² H_e²)·3/2
    W_circ: float  # m, the circumscribing yield curve (lower bound)
    W_insc: float  # m, the inscribing one (upper bound)
    T: float  # s, the approximate method's response time (circumscribing)


def impulsive_circular_plate(areal_mass: float, V0: float, R: float, M0: float,
                             N0: float) -> ImpulsivePlate:
    """Jones' approximate method (module docstring) with fully plastic moment M_0 and membrane
    force N_0 per unit length, areal mass m, initial velocity V_0."""
    if not (areal_mass > 0 and R > 0 and M0 > 0 and N0 > 0):
        raise SandslugError("impulsive_circular_plate needs m, R, M_0, N_0 > 0", "plate")
    He = 4.0 * M0 / N0
    Wd = 2.0 * abs(V0)
    out = []
    for curve in YIELD_CURVES:
        f = INSCRIBING_FACTOR if curve == "inscribing" else 1.0
        w2 = 24.0 * f * M0 / (areal_mass * R * R * He)
        out.append((He * (math.sqrt(1.0 + Wd * Wd / (w2 * He * He)) - 1.0),
                    math.atan(Wd / (math.sqrt(w2) * He)) / math.sqrt(w2)))
    w2 = 24.0 * M0 / (areal_mass * R * R * He)
    return ImpulsivePlate(lam=1.5 * Wd * Wd / (w2 * He * He), W_circ=out[0][0],
                          W_insc=out[1][0], T=out[0][1])


def monolithic(rho: float, V0: float, R: float, H: float, sigma_0: float) -> ImpulsivePlate:
    """:func:`impulsive_circular_plate` of a solid plate: M_0 = σ_0H²/4, N_0 = σ_0H, m = ρH;
    then W_circ/H = (1 + 2λ/3)^½ − 1."""
    return impulsive_circular_plate(rho * H, V0, R, 0.25 * sigma_0 * H * H, sigma_0 * H)
