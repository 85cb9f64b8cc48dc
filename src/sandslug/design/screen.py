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

import functools
import math
from dataclasses import dataclass, field, replace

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
    return _solve_cached(d.m_f, d.rho_c, d.c if c is None else c,
                         d.sigma_c if sigma_c is None else sigma_c, d.H, d.v0, d.rho_bar,
                         d.rho_s, d.eps_D, d.rho_max)


# A screen asks the lumped model for the same plate several times (its values, its regime, the
# regime with σ_c and c moved, the thinnest core), and a search for the same face and core many
# times: each answer is computed once (the solve is ~10–30 ms; the bisection of thinnest_core
# took 27 of them, 1–3 s a design, before this cache: issue 24).
@functools.lru_cache(maxsize=4096)
def _solve_cached(*args):
    return solve_dimensional(*args)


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


def thinnest_core(d) -> float:
    """c_min (m): the thinnest core that the lumped model does not densify, for the face, core
    density and strength of ``d`` (0 for σ̄_c ≥ 1, where the core does not crush).

    The lumped core enters the equations only through its back face, which the plastic shock
    reaches at s_f = c (densification): a core that does not densify moves exactly as an
    infinitely thick one. So c_min is the shock's travel s_f^max = ε_c^max c/ε_D at arrest in a
    core thick enough not to densify: one solve (a core 10 × the weak-core limit
    :func:`thinnest_core_weak_limit`, thickened until it does not densify), the same for every c
    of ``d`` (cached on the rest). Below c_min the core densifies, above it it does not
    (tests/test_design_screen.py checks both sides and the bisection of :func:`densifies`)."""
    return _thinnest_core(replace(d, c=1.0))


@functools.lru_cache(maxsize=1024)
def _thinnest_core(d) -> float:
    if d.sigma_c >= d.p0:
        return 0.0
    if d.sigma_c <= 0.0:
        return math.inf
    thick = 10.0 * max(thinnest_core_weak_limit(d), 1e-6)
    while True:
        r = _solve(d, c=thick)
        if regime_of(r, d) not in ("I", "II"):
            return r.eps_c_max * thick / d.eps_D
        thick *= 10.0
        if thick > 1e6:
            return math.inf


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


# ---------------------------------------------------------------------------------------------
# before the search: can a categorical choice be feasible at all?
# ---------------------------------------------------------------------------------------------

FACE_GRID = 9  # face thicknesses tried across the face's range


def _range(design: Design, key: str) -> tuple[float, float] | None:
    """(low, high) of a float variable ``key``, or (v, v) of its fixed value in the base; None
    where the base has none."""
    for v in design.variables:
        if v.name == key and v.kind != "choice":
            return float(v.low), float(v.high)
    sec, name = key.split(".", 1)
    val = design.base.model_dump().get(sec, {}).get(name)
    return (float(val), float(val)) if isinstance(val, (int, float)) else None


def choice_exclusions(design: Design) -> list[tuple[str, object, str | None]]:
    """(variable, choice, reason or None) for each choice of each categorical variable: the
    reason where no design with that choice can be feasible, by the lumped model's bound
    (:func:`thinnest_core`), before any design is sampled.

    Where the constraints ask the core not to densify (``regime`` without I and II), a design
    needs c ≥ c_min(m_f), the thinnest core of its face that does not densify; with the
    screen's tolerance (``screen_tolerance``, as the screen applies it): the choice is excluded
    where, for every face thickness of :data:`FACE_GRID` across its range, c_min/(1 + tol)
    exceeds the largest ``target.core_thickness``, or the areal mass m_f + ρ_c c needed
    exceeds ``areal_mass``'s max by more than the tolerance. A plate given by its groups, or no
    such constraint: nothing excluded."""
    if not design.search.screen:
        return []
    cats = [v for v in design.variables if v.kind == "choice"]
    reg = next((c for c in design.constraints if c.key == "regime"), None)
    if not cats or reg is None or set(reg.allowed) & {"I", "II"}:
        return []
    mass = next((c.max for c in design.constraints if c.key == "areal_mass"
                 and c.max is not None), None)
    tol = design.search.screen_tolerance
    faces, cores = _range(design, "target.face_thickness"), _range(design, "target.core_thickness")
    if faces is None or cores is None:
        return []
    out = []
    for var in cats:
        for ch in var.choices:
            out.append((var.name, ch, _choice_reason(design, var, ch, faces, cores, mass, tol)))
    return out


def _choice_reason(design, var, ch, faces, cores, mass, tol) -> str | None:
    from ..errors import SpecError

    f_lo, f_hi = faces
    grid = ([f_lo] if f_hi <= f_lo else
            [f_lo * (f_hi / f_lo) ** (k / (FACE_GRID - 1)) for k in range(FACE_GRID)])
    best = None  # (how far out, words)
    others = {v.name: v.low for v in design.variables if v.kind != "choice"}
    for f in grid:
        params = {**others, var.name: ch, "target.face_thickness": f,
                  "target.core_thickness": cores[1]}
        params = {k: v for k, v in params.items() if any(k == x.name for x in design.variables)}
        try:
            d = _problem(design.spec_for(params))
        except (SpecError, ValueError):
            return None
        if d is None:
            return None
        c_min = thinnest_core(d)
        c_need = max(c_min / (1.0 + tol), cores[0])
        m_need = d.m_f + d.rho_c * c_need
        thick_ok = c_need <= cores[1]
        mass_ok = mass is None or m_need <= mass * (1.0 + tol)
        if thick_ok and mass_ok:
            return None
        far = max(c_need / cores[1] if not thick_ok else 0.0,
                  m_need / mass if not mass_ok else 0.0)
        words = (f"the thinnest core that does not densify (lumped model) is c_min = "
                 f"{c_min * 1e3:.4g} mm with a {f * 1e3:.3g} mm face")
        if not thick_ok:
            words += f", above target.core_thickness <= {cores[1] * 1e3:.4g} mm"
        if not mass_ok:
            words += (f", so m_f + rho_c c >= {m_need:.4g} kg/m^2, above areal_mass <= "
                      f"{mass:g} kg/m^2")
        if best is None or far < best[0]:
            best = (far, words)
    return f"{best[1]} (the best of {len(grid)} face thicknesses in its range)"
