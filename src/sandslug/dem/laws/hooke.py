"""The linear spring–dashpot contact law of §3.1, Eqs (3.1)–(3.4) (LAMMPS's gran/hooke/history).

Written once here; the disc–disc and disc–wall kernels (:mod:`sandslug.dem.contact`) and the
disc–structure kernel (:mod:`sandslug.coupling`) reach it through the generic functions of
:mod:`sandslug.dem.laws` with a :class:`HookeParams` as the law argument.

* Normal (Eq. 3.1): F_n = K_n δ + m_eff γ_n δ̇ with the overlap δ > 0 in contact and δ̇ > 0 while
  approaching (docs/paper-notes.md C9: the paper's δ_n = r − D < 0 with the sign flipped). F_n is
  **not clipped at zero**: like gran/hooke/history without ``limit_damping`` it may turn slightly
  attractive at the very end of a contact; this keeps the closed forms e = exp(−γ_n t_e/2) and
  t_e = π/√(K_n/m_eff − γ_n²/4) exact.
* Damping: γ_n comes from the restitution e for each contact's own m_eff (docs/paper-notes.md C8),
  so e is the same for disc–disc (m_eff = m_i m_j/(m_i + m_j)) and disc–wall or disc–structure
  (m_eff = m_i) contacts: m_eff γ_n = β √(K_n m_eff) with β = 2 ln(1/e)/√(π² + ln² e).
* Tangential (Eq. 3.2): a spring K_s = stiffness_ratio × K_n on the slip δ_s accumulated along the
  contact's tangent, F_s = −K_s δ_s, capped at μ|F_n|; on slip δ_s is rescaled so that
  |F_s| = μ|F_n| (Cundall–Strack, as LAMMPS). No tangential dashpot.
* Energy: ½ K_n δ² in the normal spring, ½ K_s δ_s² in the tangential one.
* K_n by default (docs/paper-notes.md C12): the paper's 7300 kN/m is the stiffness of 3D spheres of
  D = 200 µm; keeping the sphere's K_n/m_p for unit-depth discs gives K_n = 7.3e6 × 1.5 (1 m)/D.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional

from .base import normal_force as generic_normal_force
from .base import register


# ---------------------------------------------------------------------------------- closed forms
def damping_factor(e: float) -> float:
    """β with m_eff γ_n = β √(K_n m_eff): inverts Eq. (3.3) for any m_eff
    (docs/paper-notes.md C8)."""
    if e >= 1.0:
        return 0.0
    le = -math.log(e)
    return 2.0 * le / math.sqrt(math.pi**2 + le**2)


def damping_from_restitution(kn: float, e: float, m_eff: float) -> float:
    """γ_n of F_n = K_n δ + m_eff γ_n δ̇ that gives restitution e (inverts Eq. 3.3 for m_eff).

    For the damped oscillator m_eff δ̈ + m_eff γ δ̇ + K_n δ = 0, e = exp(−γ t_e / 2) with
    t_e = π / sqrt(K_n/m_eff − γ²/4) (Eq. 3.4); hence γ = 2 ln(1/e) sqrt(K_n/m_eff) / sqrt(π² + ln²e).
    """
    if e >= 1.0:
        return 0.0
    le = -math.log(e)
    return 2.0 * le * math.sqrt(kn / m_eff) / math.sqrt(math.pi**2 + le**2)


def collision_time(kn: float, e: float, m_eff: float) -> float:
    """Contact duration t_e of a binary collision, Eq. (3.4) generalised to m_eff."""
    g = damping_from_restitution(kn, e, m_eff)
    return math.pi / math.sqrt(kn / m_eff - g**2 / 4.0)


def stiffness_from_collision_time(te: float, e: float, m_eff: float) -> float:
    """K_n that gives the collision time t_e at restitution e (Eq. 3.4 inverted)."""
    le = -math.log(e) if e < 1.0 else 0.0
    return m_eff * (math.pi**2 + le**2) / te**2


def verlet_dt_limit(kn: float, m_eff: float) -> float:
    """The stability limit of velocity Verlet on this law's stiffest contact of reduced mass
    m_eff: 2/ω with ω² = K_n/m_eff (the dashpot only lowers it)."""
    return 2.0 * math.sqrt(m_eff / kn)


def default_stiffness(diameter: float) -> float:
    """K_n per metre of disc depth for discs of this diameter (docs/paper-notes.md C12)."""
    return 7.3e6 * 1.5 * 1.0 / diameter


def sphere_stiffness(kn_disc: float, diameter: float) -> float:
    """K_n (N/m) of spheres with the collision time t_e of discs of K_n = ``kn_disc`` (N/m per
    metre of depth) and the same diameter: K_n,3D = K_n,2D (πD³/6)/(πD²/4), the ratio of the
    masses, so that K_n/m_p and hence t_e (Eq. 3.4) are the same. For the default of
    :func:`default_stiffness` it is the paper's 7300 kN/m."""
    return kn_disc * (math.pi * diameter**3 / 6.0) / (math.pi * diameter**2 / 4.0)


def stiffness(diameter: float, density: float, restitution: float, dimension: int = 2,
              kn: Optional[float] = None, t_e: Optional[float] = None) -> float:
    """K_n of a spec (the one rule, docs/paper-notes.md C12): ``kn`` as given, or from the
    collision time ``t_e`` of a particle–particle contact (Eq. 3.4 inverted for m_eff = m_p/2),
    or the default for this diameter (per metre of depth for discs, N/m for spheres)."""
    if kn is not None:
        return kn
    if t_e is not None:
        return stiffness_from_collision_time(
            t_e, restitution, particle_mass(diameter, density, dimension) / 2.0)
    k2 = default_stiffness(diameter)
    return k2 if dimension == 2 else sphere_stiffness(k2, diameter)


def particle_mass(diameter: float, density: float, dimension: int = 2) -> float:
    """m_p: ρ_s π D²/4 per metre of depth (discs), ρ_s π D³/6 (spheres)."""
    if dimension == 2:
        return density * math.pi * diameter**2 / 4.0
    return density * math.pi * diameter**3 / 6.0


def lammps_coefficients(kn: float, e: float, ks_over_kn: float, m_p: float) -> dict:
    """The gran/hooke/history numbers of this law for particles of mass m_p: K_n, K_t, and
    γ_n of LAMMPS's F_n = K_n δ − m_eff γ_n v_n for the pair (m_eff = m_p/2) and for a wall
    (m_eff = m_p: γ_n/√2, the same e; docs/paper-notes.md C8)."""
    beta = damping_factor(e)
    return dict(kn=kn, kt=ks_over_kn * kn, gamma_n_pair=beta * math.sqrt(kn / (m_p / 2.0)),
                gamma_n_wall=beta * math.sqrt(kn / m_p))


# ---------------------------------------------------------------------------------- the law
class HookeParams(NamedTuple):
    """What the kernels read (SI, per metre of disc depth): K_n, K_s, β of the dashpot and the
    friction between discs (mu), against the target or the structure (mu_w) and against the
    lateral walls (mu_lat)."""

    kn: float
    ks: float
    beta: float
    mu: float
    mu_w: float
    mu_lat: float


@dataclass(frozen=True)
class ContactModel:
    """Parameters of the contact law, Eqs (3.1)–(3.4); SI, per metre of disc depth."""

    kn: float  # K_n, N/m
    restitution: float  # e, both contact types (docs/paper-notes.md C8)
    friction: float  # μ between discs
    wall_friction: float  # μ against the target face (and a lid) or the structure
    stiffness_ratio: float = 2.0 / 7.0  # K_s / K_n
    lateral_friction: Optional[float] = None  # μ against the lateral walls; None: wall_friction

    @property
    def mu_lateral(self) -> float:
        return self.wall_friction if self.lateral_friction is None else self.lateral_friction

    @property
    def ks(self) -> float:
        return self.stiffness_ratio * self.kn

    @property
    def beta(self) -> float:
        """m_eff γ_n = β √(K_n m_eff) for every contact (docs/paper-notes.md C8)."""
        return damping_factor(self.restitution)

    def gamma_n(self, m_eff: float) -> float:
        """γ_n (1/s) of Eq. (3.1) for a contact of reduced mass m_eff."""
        return self.beta * math.sqrt(self.kn / m_eff)

    def t_e(self, m_eff: float) -> float:
        """Duration of a binary collision, Eq. (3.4) generalised: π/√(K_n/m_eff − γ_n²/4)."""
        return collision_time(self.kn, self.restitution, m_eff)

    def params(self) -> HookeParams:
        """The kernels' view of the law."""
        return HookeParams(float(self.kn), float(self.ks), float(self.beta), float(self.friction),
                           float(self.wall_friction), float(self.mu_lateral))

    def wall_params(self) -> HookeParams:
        """The law against a rigid plane (the same: a Hooke contact has no material modulus)."""
        return self.params()

    def collision_time(self, m_eff: float, r_eff: float = 0.0, v: float = 0.0) -> float:
        """t_e of a binary contact (Eq. 3.4: independent of the radius and the speed)."""
        return self.t_e(m_eff)


def model_from(sand) -> ContactModel:
    """The law with the numbers of a ``[sand]`` (read by attribute: diameter, density,
    restitution, dimension, stiffness, collision_time, friction, wall_friction, stiffness_ratio,
    lateral_friction); K_n by :func:`stiffness` (docs/paper-notes.md C12)."""
    return ContactModel(
        kn=stiffness(sand.diameter, sand.density, sand.restitution, sand.dimension,
                     sand.stiffness, sand.collision_time),
        restitution=sand.restitution,
        friction=sand.friction,
        wall_friction=sand.friction if sand.wall_friction is None else sand.wall_friction,
        stiffness_ratio=sand.stiffness_ratio,
        lateral_friction=sand.lateral_friction,
    )


# ---------------------------------------------------------------------------------- kernels
# plain Python, compiled into each kernel that calls the generic functions of .base
def normal_force(law, m_eff, delta, ddelta):
    """Eq. (3.1): (F_n, m_eff γ_n) with m_eff γ_n = β √(K_n m_eff)."""
    c = law.beta * math.sqrt(law.kn * m_eff)
    return law.kn * delta + c * ddelta, c


def tangential_force(law, mu, xs, vt, dt, fn):
    """Eq. (3.2): the spring advanced by the slip rate vt over dt, capped at μ|F_n| (on slip it is
    rescaled so that |F_s| = μ|F_n|). Returns (F_s, new spring)."""
    xs = xs + vt * dt
    ft = -law.ks * xs
    cap = mu * abs(fn)
    if abs(ft) > cap:
        ft = cap if ft > 0.0 else -cap
        xs = -ft / law.ks if law.ks > 0.0 else 0.0
    return ft, xs


def normal_energy(law, delta):
    """½ K_n δ²."""
    return 0.5 * law.kn * delta * delta


def tangential_energy(law, a, b):
    """½ K_s a b: the energy at δ_s = a = b (:mod:`sandslug.dem.laws`: the (δ_s², 1) form)."""
    return 0.5 * law.ks * a * b


def record_normal(law, m_eff, r_eff, delta, ddelta):
    """Eq. (3.1) for a contact record: dimension-free, the same code as the discs'."""
    return generic_normal_force(law, m_eff, delta, ddelta)


def record_tangential(law, mu, r_eff, delta, fn, dt, s, n, vt):
    """The tangential spring as a vector, as LAMMPS gran/hooke/history: s += v_t dt, then s is
    turned into the tangent plane (s −= (s·n) n), F_s = −K_s s capped at μ|F_n| (on slip s is
    rescaled so that F_s = −K_s s holds). Returns (F_s,1, F_s,2, F_s,3, s_1, s_2, s_3): flat, as numba's
    parallel array analysis wants."""
    s0 = s[0] + vt[0] * dt
    s1 = s[1] + vt[1] * dt
    s2 = s[2] + vt[2] * dt
    sn = s0 * n[0] + s1 * n[1] + s2 * n[2]
    s0 -= sn * n[0]
    s1 -= sn * n[1]
    s2 -= sn * n[2]
    ks = law.ks
    f0 = -ks * s0
    f1 = -ks * s1
    f2 = -ks * s2
    fs = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    cap = mu * abs(fn)
    if fs > cap:
        a = cap / fs
        f0 *= a
        f1 *= a
        f2 *= a
        s0 *= a
        s1 *= a
        s2 *= a
    return f0, f1, f2, s0, s1, s2


def record_energy(law, r_eff, delta, s2):
    """(½ K_n δ², ½ K_s |s|²)."""
    return 0.5 * law.kn * delta * delta, 0.5 * law.ks * s2


register(HookeParams, normal_force=normal_force, tangential_force=tangential_force,
         normal_energy=normal_energy, tangential_energy=tangential_energy,
         record_normal=record_normal, record_tangential=record_tangential,
         record_energy=record_energy)
