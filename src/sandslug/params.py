"""The paper's normalised groups and their dimensional values, in one place.

Everything inside sandslug is SI. The normalised groups of Liu, Wadley & Deshpande (2014) are

* ``sigma_bar`` = σ_c ε_s / (ρ̄ ρ_s v_0²)          Eq. (2.7)
* ``psi``       = ρ̄ ρ_s H / m_f                    Eq. (2.7)
* ``H_bar``     = H / c                            Eq. (2.8)
* ``m_bar``     = m_f / (ρ_c c)                    Eq. (2.8)
* ``eps_s``     = 1 − ρ̄ / ρ̄_max                    Eq. (2.16)

and the output normalisations t̄ = t v_0 / H, v̄ = v / v_0, p̄ = p ε_s / (ρ̄ ρ_s v_0²) (Eqs 3.13–3.14),
I_0 = ρ̄ ρ_s H v_0. The core viscosity follows from the shock width l = η ε_D / (ρ_c v_0) = c/10
(Eq. 3.12). The face sheet is 1 mm of steel, m_f = 8 kg/m² (docs/paper-notes.md C5: the paper's
"10 mm" is a typo).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from .errors import SandslugError, check_positive

# Reference values of §3.2 (SI).
V0 = 400.0  # m/s, sand impact velocity
RHO_S = 2700.0  # kg/m³, sand grain density
RHO_BAR = 0.2  # slug relative density
RHO_MAX = 0.9  # maximum packing of discs, Eq. (2.16)
EPS_D = 0.8  # core densification strain
# regime IV from σ̄_c ≥ 1 (paper-notes C2), to round-off: a σ̄_c a few ulps below 1 (σ_c and p_0
# from dimensional inputs) has no crush and I_t = I_0 on either side, and is called IV
SIGMA_BAR_IV = 1.0 - 1e-12
PSI = 0.7
M_BAR = 1.0
RHO_STEEL = 8000.0  # kg/m³
E_STEEL = 210e9  # Pa
NU_STEEL = 0.3
FACE_THICKNESS = 1e-3  # m (docs/paper-notes.md C5)
M_F = RHO_STEEL * FACE_THICKNESS  # 8 kg/m²
E_CORE = 20e9  # Pa
NU_CORE = 0.25
SHOCK_WIDTH_FRACTION = 0.1  # l = c/10, Eq. (3.12)
DIAMETER = 200e-6  # m


def eps_s(rho_bar: float, rho_max: float = RHO_MAX) -> float:
    """Densification strain of the slug, ε_s = 1 − ρ̄/ρ̄_max (Eq. 2.16): the one place it is
    computed (the spec's, the groups' and the dimensional problem's ``eps_s`` call it)."""
    check_rho_bar(rho_bar, rho_max)
    return 1.0 - rho_bar / rho_max


def check_rho_bar(rho_bar: float, rho_max: float) -> None:
    check_positive("rho_max", rho_max)
    if not (0.0 < rho_max <= 1.0):
        raise SandslugError(f"rho_max = {rho_max!r} must lie in (0, 1]", "rho_max")
    if not (0.0 < rho_bar < rho_max):
        raise SandslugError(
            f"rho_bar = {rho_bar!r} must lie in (0, rho_max) = (0, {rho_max:g})", "rho_bar"
        )


def rigid_pressure(rho_bar: float, rho_s: float, v0: float, rho_max: float = RHO_MAX) -> float:
    """Pressure of a slug on a rigid stationary face, ρ̄ ρ_s v_0² / ε_s (Pingle et al.)."""
    return rho_bar * rho_s * v0**2 / eps_s(rho_bar, rho_max)


@dataclass(frozen=True)
class Groups:
    """The normalised groups that define a lumped-model problem."""

    sigma_bar: float
    H_bar: float
    psi: float = PSI
    m_bar: float = M_BAR
    rho_bar: float = RHO_BAR
    eps_D: float = EPS_D
    rho_max: float = RHO_MAX

    def __post_init__(self):
        if not math.isfinite(self.sigma_bar) or self.sigma_bar < 0.0:
            raise SandslugError(
                f"sigma_bar = {self.sigma_bar!r} must be a finite number >= 0", "sigma_bar"
            )
        check_positive("H_bar", self.H_bar)
        check_positive("psi", self.psi)
        check_positive("m_bar", self.m_bar)
        check_rho_bar(self.rho_bar, self.rho_max)
        check_positive("eps_D", self.eps_D)
        if self.eps_D >= 1.0:
            raise SandslugError(f"eps_D = {self.eps_D!r} must lie in (0, 1)", "eps_D")

    @property
    def eps_s(self) -> float:
        return eps_s(self.rho_bar, self.rho_max)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Dimensional:
    """A sand slug and buffer plate in SI units, per unit area of plate (per metre depth in 2D)."""

    m_f: float  # kg/m², face sheet areal mass
    rho_c: float  # kg/m³, core density
    c: float  # m, core thickness
    sigma_c: float  # Pa, core crush strength
    H: float  # m, slug height
    v0: float  # m/s
    rho_bar: float = RHO_BAR
    rho_s: float = RHO_S
    eps_D: float = EPS_D
    rho_max: float = RHO_MAX
    extra: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        for name in ("m_f", "rho_c", "c", "H", "v0", "rho_s"):
            check_positive(name, getattr(self, name))
        if not math.isfinite(self.sigma_c) or self.sigma_c < 0.0:
            raise SandslugError(f"sigma_c = {self.sigma_c!r} must be a finite number >= 0", "sigma_c")
        check_rho_bar(self.rho_bar, self.rho_max)
        if not (0.0 < self.eps_D < 1.0):
            raise SandslugError(f"eps_D = {self.eps_D!r} must lie in (0, 1)", "eps_D")

    @property
    def eps_s(self) -> float:
        return eps_s(self.rho_bar, self.rho_max)

    @property
    def I0(self) -> float:
        """Areal momentum of the slug, I_0 = ρ̄ ρ_s H v_0."""
        return self.rho_bar * self.rho_s * self.H * self.v0

    @property
    def p0(self) -> float:
        """Rigid-face slug pressure ρ̄ ρ_s v_0² / ε_s, the unit of p̄."""
        return self.rho_bar * self.rho_s * self.v0**2 / self.eps_s

    @property
    def time_unit(self) -> float:
        """H / v_0, the unit of t̄."""
        return self.H / self.v0

    @property
    def eta(self) -> float:
        """Core viscosity from the shock width l = c/10, Eq. (3.12): η = ρ_c v_0 l / ε_D."""
        return self.rho_c * self.v0 * SHOCK_WIDTH_FRACTION * self.c / self.eps_D

    def groups(self) -> Groups:
        return to_groups(self)


def to_dimensional(
    g: Groups, v0: float = V0, rho_s: float = RHO_S, m_f: float = M_F
) -> Dimensional:
    """Dimensional values of a problem given by its groups, for a face sheet m_f and v_0, ρ_s."""
    check_positive("v0", v0)
    check_positive("rho_s", rho_s)
    check_positive("m_f", m_f)
    H = g.psi * m_f / (g.rho_bar * rho_s)  # Eq. (2.7)
    c = H / g.H_bar  # Eq. (2.8)
    rho_c = m_f / (g.m_bar * c)  # Eq. (2.8)
    sigma_c = g.sigma_bar * g.rho_bar * rho_s * v0**2 / g.eps_s  # Eq. (2.7)
    return Dimensional(
        m_f=m_f, rho_c=rho_c, c=c, sigma_c=sigma_c, H=H, v0=v0, rho_bar=g.rho_bar,
        rho_s=rho_s, eps_D=g.eps_D, rho_max=g.rho_max,
    )


def to_groups(d: Dimensional) -> Groups:
    """The normalised groups of a dimensional problem (Eqs 2.7, 2.8, 2.16)."""
    return Groups(
        sigma_bar=d.sigma_c * d.eps_s / (d.rho_bar * d.rho_s * d.v0**2),
        H_bar=d.H / d.c,
        psi=d.rho_bar * d.rho_s * d.H / d.m_f,
        m_bar=d.m_f / (d.rho_c * d.c),
        rho_bar=d.rho_bar,
        eps_D=d.eps_D,
        rho_max=d.rho_max,
    )


# The reference geometries of Fig. 5a, placed as docs/paper-notes.md §3 says.
REFERENCE_GEOMETRIES: dict[str, dict[str, float]] = {
    "G-I": {"sigma_bar": 0.10, "H_bar": 35.0},
    "G-II": {"sigma_bar": 0.05, "H_bar": 1.0},
    "G-III": {"sigma_bar": 0.35, "H_bar": 1.0},
    "G-IV": {"sigma_bar": 2.0, "H_bar": 1.0},
}


def reference_groups(name: str, **overrides) -> Groups:
    """Groups of a reference geometry G-I … G-IV (ψ = 0.7, m̄ = 1, ρ̄ = 0.2 unless overridden)."""
    try:
        base = REFERENCE_GEOMETRIES[name]
    except KeyError:
        valid = ", ".join(REFERENCE_GEOMETRIES)
        raise SandslugError(f"unknown geometry {name!r}; valid: {valid}", "geometry") from None
    return Groups(**{**base, **overrides})
