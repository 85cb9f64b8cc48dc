"""The lumped screen: designs the constraints exclude, found before a coupled run is spent.

What the screen knows, and how exactly (docs/howto/design.md derives each form):

* **exact** (geometry and the threat, no model): ``areal_mass`` = m_f + ρ_c c (face sheet and
  core per unit area of face), ``I0`` = ρ̄ρ_s H v_0 and ``p0`` = ρ̄ρ_s v_0²/ε_s. A design outside
  a bound on these is screened out, with no tolerance.
* **the lumped model** (§2, :func:`sandslug.lumped.solve_dimensional`; exact *for that model*):
  the final core compression ε_c^max (``eps_c_max``, ``eps_c_max_over_eps_D``), the stroke
  ``stroke_max`` = ε_c^max c (= ε_D s_f^max, the face's travel: the plastic shock has swept
  s_f^max of core and compressed it by ε_D), and the regime. The coupled run differs from the
  lumped model (its first-contact transient, the core's elastic strain, the discs' packing:
  docs/reproduction.md, Fig. 5a spot runs), so a design is screened out on these only where the
  lumped value lies beyond the bound by more than ``screen_tolerance`` (relative; default 10 %),
  and on the regime only where the lumped regime stays outside the allowed set with σ_c and c
  each moved by that tolerance.
* :func:`thinnest_core`: the thinnest core that does not densify (regime III rather than I/II)
  for the design's face, core density and strength, c_min; the reason of a design screened for
  densifying quotes it. In the weak-core limit (σ̄_c → 0, ρ_c c ≪ m_f + ρ̄ρ_s H) it tends to
  c_min = I_0² / (2 (m_f + ρ̄ρ_s H) σ_c ε_D) (:func:`thinnest_core_weak_limit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..lumped import solve_dimensional
from ..spec import Spec
from .evaluate import areal_mass
from .problem import Constraint, Design

EXACT = ("areal_mass", "I0", "p0")
LUMPED = ("eps_c_max", "eps_c_max_over_eps_D", "stroke_max")


@dataclass
class Screen:
    """What the screen found for one design: values by key, the lumped regime, and the reason it
    was screened out (None: it goes on to the coupled run)."""

    values: dict = field(default_factory=dict)
    regime_lumped: str | None = None
    reason: str | None = None
    violations: dict = field(default_factory=dict)


def exact_values(spec: Spec) -> dict:
    """The keys known exactly from the spec alone."""
    p0, I0 = spec.target.scales(spec.sand)[:2]
    out = {"I0": float(I0), "p0": float(p0)}
    m = areal_mass(spec)
    if m is not None:
        out["areal_mass"] = float(m)
    return out


def _problem(spec: Spec):
    """The plate's lumped problem in SI (:class:`sandslug.params.Dimensional`); None where the
    target is not a plate."""
    return spec.target.lumped_plate(spec.sand)


def _solve(d, c=None, sigma_c=None):
    return solve_dimensional(d.m_f, d.rho_c, d.c if c is None else c,
                             d.sigma_c if sigma_c is None else sigma_c, d.H, d.v0, d.rho_bar,
                             d.rho_s, d.eps_D, d.rho_max)


def lumped_values(d) -> tuple[dict, str]:
    """ε_c^max, ε_c^max/ε_D and the stroke ε_c^max c of the lumped model, and its regime."""
    r = _solve(d)
    return ({"eps_c_max": r.eps_c_max, "eps_c_max_over_eps_D": r.eps_c_max / d.eps_D,
             "stroke_max": r.eps_c_max * d.c}, regime_of(r, d))


def regime_of(r, d) -> str:
    """The lumped regime of a :func:`solve_dimensional` answer ``r`` for ``d``: its own, but II
    where it says III with ε_c^max at ε_D. (With a very light core, ρ_c c ≪ m_f, phase B can step
    over the densification event and stop at the arrest with s_f > c; the solver then caps
    ε_c^max at ε_D and calls it III: the cap says the core densified.)"""
    if r.regime == "III" and r.eps_c_max >= d.eps_D * (1.0 - 1e-12):
        return "II"
    return r.regime


def densifies(d, c: float) -> bool:
    """The lumped core of thickness ``c`` (the rest of ``d`` kept) fully densifies (I or II)."""
    return regime_of(_solve(d, c=c), d) in ("I", "II")


def thinnest_core(d, rtol: float = 1e-7) -> float:
    """c_min (m): the thinnest core that the lumped model does not densify, for the face, core
    density and strength of ``d`` (bisection in log c on :func:`densifies`; 0 for σ̄_c ≥ 1, where
    the core does not crush). Phase A of the lumped model does not depend on c, so below c_min
    the core densifies and above it it does not: the bisection is well posed."""
    if d.sigma_c >= d.p0:
        return 0.0
    lo = hi = max(d.c, 1e-6)
    while not densifies(d, lo) and lo > 1e-9:
        lo /= 4.0
    while densifies(d, hi):
        hi *= 4.0
        if hi > 1e6:
            return math.inf
    while hi / lo - 1.0 > rtol:
        mid = math.sqrt(lo * hi)
        if densifies(d, mid):
            lo = mid
        else:
            hi = mid
    return hi


def thinnest_core_weak_limit(d) -> float:
    """The weak-core limit of c_min: I_0² / (2 (m_f + ρ̄ρ_s H) σ_c ε_D).

    After the slug has densified (event ii) face, slug and crushed core move together with the
    momentum I_0 − σ_c t_1 and the mass M_1; the crush work σ_c ε_D (c − s_f1) takes their kinetic
    energy, P_1²/(2 M_1), as the momentum flux ρ_c v²/ε_D only carries mass onto M (with ρ_c → 0).
    As σ_c → 0 the core needed grows as 1/σ_c while t_1, s_f1 stay finite: P_1 → I_0,
    M_1 → m_f + ρ̄ρ_s H, and c_min → I_0²/(2 M σ_c ε_D)."""
    M = d.m_f + d.rho_bar * d.rho_s * d.H
    return d.I0**2 / (2.0 * M * d.sigma_c * d.eps_D)


def _beyond(c: Constraint, value: float, tol: float) -> bool:
    """``value`` lies outside the bound by more than ``tol`` (relative)."""
    if c.max is not None and value > c.max * (1 + tol) + (tol if c.max == 0 else 0.0):
        return True
    if c.min is not None and value < c.min * (1 - tol) - (tol if c.min == 0 else 0.0):
        return True
    return False


def _regime_excluded(d, allowed, tol: float) -> tuple[bool, str]:
    base = regime_of(_solve(d), d)
    if base in allowed:
        return False, base
    for fs in (1 - tol, 1 + tol):
        for fc in (1 - tol, 1 + tol):
            if regime_of(_solve(d, c=d.c * fc, sigma_c=d.sigma_c * fs), d) in allowed:
                return False, base
    return True, base


def screen(design: Design, spec: Spec) -> Screen:
    """Screen one design against the constraints (see the module docstring)."""
    out = Screen(values=exact_values(spec))
    d = _problem(spec)
    if d is not None:
        lv, out.regime_lumped = lumped_values(d)
        out.values.update(lv)
    if not design.search.screen:
        return out
    tol = design.search.screen_tolerance
    reasons = []
    for c in design.constraints:
        if c.key in EXACT and c.key in out.values:
            v = out.values[c.key]
            viol = c.violation(v)
            if viol > 1e-12:
                out.violations[c.key] = viol
                reasons.append(f"{c.key} = {v:.4g} (exact) violates {c.describe()}")
        elif c.key in LUMPED and c.key in out.values:
            v = out.values[c.key]
            if _beyond(c, v, tol):
                out.violations[c.key] = max(c.violation(v), 1e-9)
                reasons.append(f"lumped {c.key} = {v:.4g} violates {c.describe()} by more than "
                               f"{tol:.0%}")
        elif c.key == "regime" and d is not None:
            excluded, reg = _regime_excluded(d, c.allowed, tol)
            if excluded:
                out.violations["regime"] = 1.0
                why = f"lumped regime {reg} not in {{{', '.join(c.allowed)}}}"
                if reg in ("I", "II") and "III" in c.allowed:
                    why += (f" (the core densifies: c = {d.c * 1e3:.4g} mm < c_min = "
                            f"{thinnest_core(d) * 1e3:.4g} mm)")
                reasons.append(why + f", also with σ_c and c moved by {tol:.0%}")
    if reasons:
        out.reason = "; ".join(reasons)
    return out
