"""Hertz–Mindlin contact of elastic spheres, with a viscous dashpot of constant restitution.

* Normal (Hertz): F_n = k_h δ^{3/2} + α √(m_eff k_h) δ^{1/4} δ̇ with k_h = (4/3) E* √R*
  (Tsuji, Tanaka & Ishida 1992: this dashpot makes the restitution e independent of the impact
  speed; α(e) is found once by integrating the dimensionless contact, :func:`alpha_for`).
  E* = E/(2(1 − ν²)) between equal spheres, E/(1 − ν²) against a rigid plane; R* = r/2 and r.
* Tangential (Mindlin, no-slip stiffness): k_t = 8 G* √(R* δ), the spring s a vector in the
  tangent plane advanced by the slip velocity, turned with the contact and capped at μ|F_n| as in
  :mod:`.hooke`; G* = G/(2(2 − ν)) between equal spheres, G/(2 − ν) against a rigid plane,
  G = E/(2(1 + ν)).
* Elastic collision time (Hertz): t_c = 2.868 (m_eff²/(R* E*² v))^{1/5} for the approach speed v.

**Spheres only.** Discs (2D, per metre of depth) keep :mod:`.hooke`: the Hertz line contact of
two cylinders has no closed force–indentation law (the approach depends logarithmically on the
bodies' size, not on the contact alone), so no record-local force exists to give them; a spec
asking for it in 2D is refused (:data:`REFUSE_2D`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

from .base import register

REFUSE_2D = ("sand.contact_law = 'hertz_mindlin' needs spheres (sand.dimension = 3): the Hertz "
             "line contact of discs has no local force-indentation law (its approach depends "
             "on the bodies' size), so discs use 'hooke'")
T_C = 2.8683  # Hertz's elastic collision time constant: 2.94 (5/4)^{2/5} ... = 2.868


def _restitution(alpha: float) -> float:
    """e of the dimensionless contact x'' = −x^{3/2} − α x^{1/4} x', x(0) = 0, x'(0) = 1 (RK4)."""
    h = 2e-3
    x, v = 0.0, 1.0

    def acc(x, v):
        xp = max(x, 0.0)
        return -(xp**1.5) - alpha * (xp**0.25) * v

    for _ in range(200000):
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if xn <= 0.0 and vn < 0.0:
            return -vn
        x, v = xn, vn
    return 0.0


@lru_cache(maxsize=64)
def alpha_for(e: float) -> float:
    """α of the Tsuji dashpot that gives restitution e (bisection on :func:`_restitution`).

    The dimensionless contact above is the Hertz contact in units where m_eff = k_h = v = 1; α
    is independent of the speed by construction (Tsuji et al. 1992)."""
    if e >= 1.0:
        return 0.0
    lo, hi = 0.0, 5.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _restitution(mid) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def collision_time(m_eff: float, r_eff: float, e_eff: float, v: float) -> float:
    """Hertz's elastic contact time t_c = 2.868 (m_eff²/(R* E*² v))^{1/5}."""
    return T_C * (m_eff**2 / (r_eff * e_eff**2 * v)) ** 0.2


class HertzParams(NamedTuple):
    """The kernels' view: E*, G* of this contact type, α of the dashpot, the frictions."""

    e_eff: float
    g_eff: float
    alpha: float
    mu: float
    mu_w: float
    mu_lat: float


@dataclass(frozen=True)
class HertzMindlinModel:
    """Elastic spheres: Young's modulus E, Poisson's ratio ν, restitution e, frictions."""

    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    wall_friction: float
    lateral_friction: float = 0.0
    v_ref: float = 1.0  # the approach speed t_e and γ_n are quoted at (the slug's v_0)

    @property
    def e_pair(self) -> float:
        """E* between two equal spheres."""
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio**2))

    @property
    def g_pair(self) -> float:
        """G* between two equal spheres."""
        nu = self.poisson_ratio
        return self.youngs_modulus / (2.0 * (1.0 + nu)) / (2.0 * (2.0 - nu))

    def params(self) -> HertzParams:
        return HertzParams(self.e_pair, self.g_pair, alpha_for(self.restitution),
                           self.friction, self.wall_friction, self.lateral_friction)

    def wall_params(self) -> HertzParams:
        """Against a rigid plane: E* and G* twice the pair's."""
        return HertzParams(2.0 * self.e_pair, 2.0 * self.g_pair, alpha_for(self.restitution),
                           self.friction, self.wall_friction, self.lateral_friction)

    def collision_time(self, m_eff: float, r_eff: float, v: float | None = None,
                       wall: bool = False) -> float:
        """t_c at approach speed v (default ``v_ref``), pair or wall contact."""
        e = self.e_pair * (2.0 if wall else 1.0)
        return collision_time(m_eff, r_eff, e, self.v_ref if v is None else v)

    def t_e(self, m_eff: float, r_eff: float = 1e-4) -> float:
        return self.collision_time(m_eff, r_eff)

    def gamma_n(self, m_eff: float, r_eff: float = 1e-4) -> float:
        """An equivalent γ_n (1/s) at the reference speed: α √(k_h/m_eff) δ_max^{1/4}."""
        kh = 4.0 / 3.0 * self.e_pair * math.sqrt(r_eff)
        dmax = (1.25 * m_eff * self.v_ref**2 / kh) ** 0.4
        return alpha_for(self.restitution) * math.sqrt(kh / m_eff) * dmax**0.25

    @property
    def kn(self) -> float:
        return float("nan")

    @property
    def ks(self) -> float:
        return float("nan")


def model_from(sand) -> HertzMindlinModel:
    """The law with the numbers of a ``[sand]`` (read by attribute: youngs_modulus,
    poisson_ratio, restitution, friction, wall_friction, lateral_friction, velocity)."""
    return HertzMindlinModel(
        youngs_modulus=sand.youngs_modulus, poisson_ratio=sand.poisson_ratio,
        restitution=sand.restitution, friction=sand.friction,
        wall_friction=sand.friction if sand.wall_friction is None else sand.wall_friction,
        lateral_friction=sand.lateral_friction, v_ref=sand.velocity)


# ---------------------------------------------------------------------------------- kernels
def record_normal(law, m_eff, r_eff, delta, ddelta):
    """Hertz with the Tsuji dashpot: (F_n, dashpot coefficient)."""
    kh = 4.0 / 3.0 * law.e_eff * math.sqrt(r_eff)
    sd = math.sqrt(delta)
    c = law.alpha * math.sqrt(m_eff * kh) * math.sqrt(sd)
    return kh * delta * sd + c * ddelta, c


def record_tangential(law, mu, r_eff, delta, fn, dt, s, n, vt):
    """Mindlin's no-slip stiffness k_t = 8 G* √(R* δ) on the incremental spring, turned into
    the tangent plane and capped at μ|F_n| (as :func:`.hooke.record_tangential`)."""
    s0 = s[0] + vt[0] * dt
    s1 = s[1] + vt[1] * dt
    s2 = s[2] + vt[2] * dt
    sn = s0 * n[0] + s1 * n[1] + s2 * n[2]
    s0 -= sn * n[0]
    s1 -= sn * n[1]
    s2 -= sn * n[2]
    kt = 8.0 * law.g_eff * math.sqrt(r_eff * delta)
    f0 = -kt * s0
    f1 = -kt * s1
    f2 = -kt * s2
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
    """((2/5) k_h δ^{5/2}, ½ k_t |s|² at the current k_t)."""
    kh = 4.0 / 3.0 * law.e_eff * math.sqrt(r_eff)
    kt = 8.0 * law.g_eff * math.sqrt(r_eff * delta)
    return 0.4 * kh * delta * delta * math.sqrt(delta), 0.5 * kt * s2


register(HertzParams, record_normal=record_normal, record_tangential=record_tangential,
         record_energy=record_energy)
