"""The lumped-parameter model of §2, point by point with ``scipy.integrate.solve_ivp``.

Sign: velocities positive towards the foundation. Phases (paper-notes §2, corrections C1–C4):

* Case I, σ̄_c < 1 — phase A, Eqs (2.1)–(2.6) combined:
  (m_f + ρ_c s_f + ρ̄ρ_s s_s) v̇ = ρ̄ρ_s (v_0 − v)²/ε_s − σ_c − ρ_c v²/ε_D,
  ṡ_f = v/ε_D (2.5), ṡ_s = (v_0 − v)/ε_s (2.6), from v = s_f = s_s = 0; until
  event (i) s_f = c (→ regime I) or event (ii) s_s = H.
* After event (i) (§2.1.2): the plate stops; the rest of the slug densifies at the pressure
  ρ̄ρ_s v_0²/ε_s (2.12) in ε_s (H − s_s0)/v_0 (C3).
* After event (ii) (§2.1.3), Eqs (2.1), (2.3), (2.5), (2.13):
  (m_f + ρ_c s_f + ρ̄ρ_s H) v̇ = −σ_c − ρ_c v²/ε_D until v = 0 with s_f < c (regime III,
  event ii-a) or s_f = c (regime II, event ii-b).
* Case II, σ̄_c ≥ 1 (C2): no plastic shock in the core (regime IV); the slug densifies against
  the stationary face at t = ε_s H/v_0 (C4).

The normalised form integrates Eqs (2.9)–(2.11) and (2.14)–(2.15) with s̄_f ≡ s_f/H (C1: the
paper's s̄_f ≡ s_f/c is inconsistent with its own equations): the core is fully densified at
s̄_f = 1/H̄ and ε_c = ε_D H̄ s̄_f. The dimensional form integrates Eqs (2.1)–(2.6) in SI; the two
are independent implementations and the tests check that they agree.

The transmitted momentum is built from the foundation's impulses (σ_c over the crushing time,
the arrest of the moving mass at a slap, the slug pressure on the stopped plate): it equals I_0
in every regime by momentum conservation, which makes it a check of the solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .. import params as P

REGIMES = ("I", "II", "III", "IV")
RTOL = 1e-11
ATOL = 1e-13


@dataclass
class LumpedResult:
    """Outcome of one lumped-model calculation (times normalised by H/v_0)."""

    regime: str
    eps_c_max_over_eps_D: float
    t_bar_end: float  # end of core compression (0 in regime IV)
    t_bar_core_densified: float | None  # event (i) or (ii-b); None if the core never densifies
    t_bar_sand_densified: float
    I_t_over_I0: float
    v_bar_sand_densified: float | None  # v̄_1 at event (ii); None if the core densified first
    groups: P.Groups
    t_bar: np.ndarray = field(repr=False)
    v_bar: np.ndarray = field(repr=False)
    eps_c_over_eps_D: np.ndarray = field(repr=False)

    @property
    def regime_number(self) -> int:
        return REGIMES.index(self.regime) + 1

    def to_dict(self) -> dict:
        """The scalars, with the keys of the CLI's ``--json`` contract."""
        return {
            "regime": self.regime,
            "eps_c_max_over_eps_D": self.eps_c_max_over_eps_D,
            "t_bar_end": self.t_bar_end,
            "t_bar_core_densified": self.t_bar_core_densified,
            "t_bar_sand_densified": self.t_bar_sand_densified,
            "I_t_over_I0": self.I_t_over_I0,
            "v_bar_sand_densified": self.v_bar_sand_densified,
            **{k: v for k, v in self.groups.to_dict().items()},
            "eps_s": self.groups.eps_s,
        }


# --------------------------------------------------------------------------------------------
# Normalised form
# --------------------------------------------------------------------------------------------


def _rhs_A(g: P.Groups):
    psi, mb, Hb, eD, es, sb = g.psi, g.m_bar, g.H_bar, g.eps_D, g.eps_s, g.sigma_bar

    def f(t, y):
        v, sf, ss = y
        # Eq. (2.9), with s̄_f = s_f/H (C1)
        num = psi * mb * eD * (1.0 - v) ** 2 - Hb * es * v * v - sb * psi * mb * eD
        den = Hb * eD * es * sf + psi * mb * eD * es * ss + mb * eD * es
        return [num / den, v / eD, (1.0 - v) / es]  # (2.9), (2.10), (2.11)

    return f


def _rhs_B(g: P.Groups):
    psi, mb, Hb, eD, es, sb = g.psi, g.m_bar, g.H_bar, g.eps_D, g.eps_s, g.sigma_bar

    def f(t, y):
        v, sf = y
        # Eq. (2.14) with s̄_f = s_f/H: (m̄ + ψm̄ + H̄ s̄_f) dv̄/dt̄ = −(σ̄_c m̄ ψ/ε_s + H̄ v̄²/ε_D)
        return [-(sb * mb * psi / es + Hb * v * v / eD) / (mb + psi * mb + Hb * sf), v / eD]

    return f


def _event(fun, terminal=True, direction=0):
    fun.terminal = terminal
    fun.direction = direction
    return fun


def _sample(sol, t0, t1, n):
    if t1 <= t0:
        return np.array([t0]), sol(t0)[:, None]
    t = np.linspace(t0, t1, n)
    return t, sol(t)


def solve(sigma_bar: float, H_bar: float, psi: float = P.PSI, m_bar: float = P.M_BAR,
          rho_bar: float = P.RHO_BAR, eps_D: float = P.EPS_D, rho_max: float = P.RHO_MAX,
          n_history: int = 400, method: str = "DOP853", rtol: float = RTOL,
          atol: float = ATOL) -> LumpedResult:
    """Solve the lumped model for the normalised groups (Eqs 2.9–2.15, corrected).

    Returns a :class:`LumpedResult`; histories ``t_bar``, ``v_bar`` (face velocity / v_0) and
    ``eps_c_over_eps_D`` run from impact to the end of the event (core arrest or densification
    and slug densification, whichever is later). ``method``, ``rtol``, ``atol`` go to
    ``solve_ivp`` (defaults: DOP853 at 1e-11, far tighter than the figures need).
    """
    g = P.Groups(sigma_bar=sigma_bar, H_bar=H_bar, psi=psi, m_bar=m_bar, rho_bar=rho_bar,
                 eps_D=eps_D, rho_max=rho_max)
    es, Hb, mb = g.eps_s, g.H_bar, g.m_bar
    sf_dense = 1.0 / Hb  # s̄_f at full core densification (C1)

    if g.sigma_bar >= P.SIGMA_BAR_IV:  # Case II (C2): regime IV
        t_s = es  # C4
        t = np.linspace(0.0, t_s, n_history)
        return LumpedResult("IV", 0.0, 0.0, None, t_s, 1.0, None, g, t, np.zeros_like(t),
                            np.zeros_like(t))

    core_dense = _event(lambda t, y: y[1] - sf_dense, direction=1)
    sand_dense = _event(lambda t, y: y[2] - 1.0, direction=1)
    # Phase A lasts at most until the slug densifies; ṡ_s ≥ (1 − v̄)/ε_s, v̄ < 1 keeps it finite.
    t_max = 1e3 * max(1.0, es) / max(1e-3, 1.0 - math.sqrt(max(g.sigma_bar, 0.0)))
    solA = solve_ivp(_rhs_A(g), (0.0, t_max), [0.0, 0.0, 0.0], method=method,
                     events=[core_dense, sand_dense], rtol=rtol, atol=atol, dense_output=True)
    hit_i = len(solA.t_events[0]) > 0
    hit_ii = len(solA.t_events[1]) > 0
    if not (hit_i or hit_ii):  # pragma: no cover - guarded by the analysis of §2.1.1
        raise RuntimeError(f"phase A reached neither event for {g}")
    tA = solA.t[-1]
    ts, ys = _sample(solA.sol, 0.0, tA, n_history)
    hist_t, hist_v, hist_e = [ts], [ys[0]], [ys[1] * Hb]  # ε_c/ε_D = H̄ s̄_f
    vA, sfA, ssA = solA.y[:, -1]

    def mass_over_slug(sf, ss):  # M / (ρ̄ρ_s H) for face + crushed core + shocked sand
        return 1.0 / g.psi + Hb * sf / (g.psi * mb) + ss

    if hit_i and (not hit_ii or solA.t_events[0][0] <= solA.t_events[1][0]):
        # Event (i): regime I. The plate stops; the slug densifies on it in ε_s(1 − s̄_s0) (C3).
        t0 = tA
        t_sand = t0 + es * (1.0 - ssA)
        I_t = (g.sigma_bar * t0 / es  # σ_c over the crushing time
               + mass_over_slug(sfA, ssA) * vA  # arrest of the moving mass (the slap)
               + (1.0 - ssA))  # p_0 on the stopped plate for ε_s(H − s_s0)/v_0
        t_after = np.linspace(t0, t_sand, max(2, n_history // 4))[1:]
        hist_t.append(t_after)
        hist_v.append(np.zeros_like(t_after))
        hist_e.append(np.ones_like(t_after))
        return LumpedResult("I", 1.0, t0, t0, t_sand, float(I_t), None, g,
                            *_cat(hist_t, hist_v, hist_e))

    # Event (ii): the slug has densified; phase B, Eqs (2.14)-(2.15).
    t1, v1, sf1 = tA, vA, sfA
    if not v1 > 0.0:
        # the face is already at rest (σ̄_c → 1⁻: σ_s and σ_f cancel to round-off, and phase A
        # can end a hair below 0, where the arrest event of phase B, a downward crossing of
        # v = 0, would never fire): arrested when the slug densifies, regime III
        return LumpedResult("III", float(min(max(sf1, 0.0) * Hb, 1.0)), t1, None, t1,
                            float(g.sigma_bar * t1 / es), 0.0, g, *_cat(hist_t, hist_v, hist_e))
    arrest = _event(lambda t, y: y[0], direction=-1)
    core_dense_B = _event(lambda t, y: y[1] - sf_dense, direction=1)
    # M v falls at the rate σ_c (momentum integral), so the arrest comes by t̄ = ε_s/σ̄_c
    tB_max = t1 + (2.0 * es / g.sigma_bar if g.sigma_bar > 0 else 1e3 + 1e3 / max(v1, 1e-12))
    solB = solve_ivp(_rhs_B(g), (t1, tB_max + 1.0), [v1, sf1], method=method,
                     events=[arrest, core_dense_B], rtol=rtol, atol=atol, dense_output=True)
    tB = solB.t[-1]
    vB, sfB = solB.y[:, -1]
    tb, yb = _sample(solB.sol, t1, tB, n_history)
    hist_t.append(tb[1:])
    hist_v.append(yb[0][1:])
    hist_e.append(yb[1][1:] * Hb)
    if len(solB.t_events[1]) > 0:  # event (ii-b): regime II, slap at full densification
        I_t = g.sigma_bar * tB / es + mass_over_slug(sfB, 1.0) * vB
        return LumpedResult("II", 1.0, tB, tB, t1, float(I_t), float(v1), g,
                            *_cat(hist_t, hist_v, hist_e))
    if len(solB.t_events[0]) == 0:  # pragma: no cover
        raise RuntimeError(f"phase B reached neither arrest nor densification for {g}")
    # event (ii-a): regime III
    I_t = g.sigma_bar * tB / es
    return LumpedResult("III", float(min(sfB * Hb, 1.0)), tB, None, t1, float(I_t), float(v1), g,
                        *_cat(hist_t, hist_v, hist_e))


def _cat(t, v, e):
    return np.concatenate(t), np.concatenate(v), np.concatenate(e)


# --------------------------------------------------------------------------------------------
# Dimensional form
# --------------------------------------------------------------------------------------------


@dataclass
class DimensionalResult:
    """The lumped model in SI: times in s, velocities in m/s, momenta in Pa s."""

    regime: str
    eps_c_max: float
    t_end: float
    t_core_densified: float | None
    t_sand_densified: float
    I_t: float
    problem: P.Dimensional

    def normalised(self) -> dict:
        d = self.problem
        tu = d.time_unit
        return {
            "regime": self.regime,
            "eps_c_max_over_eps_D": self.eps_c_max / d.eps_D,
            "t_bar_end": self.t_end / tu,
            "t_bar_core_densified": None if self.t_core_densified is None else self.t_core_densified / tu,
            "t_bar_sand_densified": self.t_sand_densified / tu,
            "I_t_over_I0": self.I_t / d.I0,
        }


def solve_dimensional(m_f: float, rho_c: float, c: float, sigma_c: float, H: float, v0: float,
                      rho_bar: float = P.RHO_BAR, rho_s: float = P.RHO_S, eps_D: float = P.EPS_D,
                      rho_max: float = P.RHO_MAX) -> DimensionalResult:
    """Solve the dimensional Eqs (2.1)–(2.6), (2.12), (2.13) in SI units (per unit area)."""
    d = P.Dimensional(m_f=m_f, rho_c=rho_c, c=c, sigma_c=sigma_c, H=H, v0=v0, rho_bar=rho_bar,
                      rho_s=rho_s, eps_D=eps_D, rho_max=rho_max)
    es = d.eps_s
    rs = rho_bar * rho_s  # ρ̄ρ_s
    p0 = rs * v0**2 / es  # Eq. (2.12)
    if sigma_c >= P.SIGMA_BAR_IV * p0:  # C2: σ̄_c ≥ 1, no plastic shock in the core
        t_s = es * H / v0  # C4
        return DimensionalResult("IV", 0.0, 0.0, None, t_s, p0 * t_s, d)

    eD = eps_D

    def rhsA(t, y):
        v, sf, ss = y
        sigma_f = sigma_c + rho_c * v * v / eD  # Eqs (2.3), (2.5)
        sigma_s = rs * (v0 - v) ** 2 / es  # Eqs (2.4), (2.6)
        return [(sigma_s - sigma_f) / (m_f + rho_c * sf + rs * ss), v / eD, (v0 - v) / es]

    ev_i = _event(lambda t, y: y[1] - c, direction=1)
    ev_ii = _event(lambda t, y: y[2] - H, direction=1)
    T = H / v0
    t_max = 1e3 * T / max(1e-3, 1.0 - math.sqrt(sigma_c / p0))
    sol = solve_ivp(rhsA, (0.0, t_max), [0.0, 0.0, 0.0], method="DOP853", events=[ev_i, ev_ii],
                    rtol=RTOL, atol=ATOL * v0)
    tA = sol.t[-1]
    v, sf, ss = sol.y[:, -1]
    hit_i = len(sol.t_events[0]) > 0
    hit_ii = len(sol.t_events[1]) > 0
    if hit_i and (not hit_ii or sol.t_events[0][0] <= sol.t_events[1][0]):
        t_sand = tA + es * (H - ss) / v0  # C3
        I_t = sigma_c * tA + (m_f + rho_c * sf + rs * ss) * v + p0 * (t_sand - tA)
        return DimensionalResult("I", eps_D, tA, tA, t_sand, I_t, d)

    M_H = m_f + rs * H
    if not v > 0.0:  # at rest when the slug densifies (σ̄_c → 1⁻, round-off): as in solve()
        return DimensionalResult("III", min(eps_D * max(sf, 0.0) / c, eps_D), tA, None, tA,
                                 sigma_c * tA, d)

    def rhsB(t, y):
        v, sf = y
        return [-(sigma_c + rho_c * v * v / eD) / (M_H + rho_c * sf), v / eD]

    arrest = _event(lambda t, y: y[0], direction=-1)
    dense = _event(lambda t, y: y[1] - c, direction=1)
    t_lim = tA + (2.0 * rs * H * v0 / sigma_c if sigma_c > 0 else 1e6 * T)
    solB = solve_ivp(rhsB, (tA, t_lim + T), [v, sf], method="DOP853", events=[arrest, dense],
                     rtol=RTOL, atol=ATOL * v0)
    tB = solB.t[-1]
    vB, sfB = solB.y[:, -1]
    if len(solB.t_events[1]) > 0:
        I_t = sigma_c * tB + (M_H + rho_c * sfB) * vB
        return DimensionalResult("II", eps_D, tB, tB, tA, I_t, d)
    return DimensionalResult("III", min(eps_D * sfB / c, eps_D), tB, None, tA, sigma_c * tB, d)
