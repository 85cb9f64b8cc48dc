"""Derived quantities of a run: normalised histories, I_t^max, I_t^avg, ε_c^max, and the
analysis of a history (moving average, event times, the slap, the regime a coupled run showed).

Normalisations (docs/contracts.md): t̄ = t v_0/H, p̄ = p ε_s/(ρ̄ρ_s v_0²), I_0 = ρ̄ρ_s H v_0.

I_t^avg (paper §3.3: "the time-averaged transmitted momentum, averaged over 10 oscillations of the
I_t versus time curve") is computed by :func:`I_t_avg` on the part of the record after the sand
has stopped loading the target (after the last sample where |p_f| exceeds 1 % of p_0):

* a *plateau* — I_t constant (within 0.5 % of its range) over at least the last 10 % of that part,
  as for an unattached structure that has lifted off — gives I_t^avg = the plateau's value;
* otherwise I_t oscillates: its period is the mean spacing of the upward crossings of I_t − mean
  over the second half of that part, and I_t^avg is the mean of I_t over the last min(10,
  available) whole periods. ``I_t_avg_periods`` reports how many (0 for a plateau or a record too
  short for a whole period, where the mean of the last half is used).

Regime of a coupled run (Figs 5a, 5b; :func:`classify_regime`), from the events of the lumped
model (§2.1) in the order of §2.2 ("(i) Regime I: Densification of the core *followed by*
densification of the sand slug. (ii) Regime II: Densification of the sand slug *followed by*
densification of the core. (iii) Regime III: Densification of the sand slug *followed by* end of
core compression without complete densification of the core, (i.e. the plastic shock wave
arrests within the core and does not reach the rear face). (iv) Regime IV: Densification of the
sand slug with no shock wave initiated in the core."), each measured on what a coupled plate run
records (docs/regimes.md):

* **a plastic shock initiated in the core** (Case (I) of §2.1: it starts at the impacted face):
  the core's row under the face sheet has yielded permanently, ``eps_c_face`` ≥ 1 %, and so has
  the core, ``eps_c_plastic`` ≥ 1 % (the paper's coupled G-IV, §3.4: "no plastic deformation
  initiates within the core … There is no permanent core compression … only elastic core
  compression strains less than about 1%"; an elastic core under the discs' fluctuating load
  yields a little even above σ̄_c = 1, docs/regimes.md);
* **full densification of the core**, the shock at the rear face (event (i) before the slug's
  densification, (ii-b) after; s̄_f = 1): the core's row on the foundation has densified,
  ``eps_c_rear`` ≥ 0.95 ε_D — the whole depth of the core, not its mean, which a crush that stops
  at 0.8–0.95 ε_D everywhere also reaches; the slap (p̄_t > 1, §3.4) that follows is reported;
* **end of core compression** without it (event (ii-a), the shock arrested within the core):
  ε_c^pl within 0.1 % of its final maximum;
* **densification of the slug** (event (ii), s̄_s = 1): when the front face has closed the slug's
  compaction ε_s H relative to the slug's unstopped top, ∫ (v_0 − v_f) dt = ε_s H from first
  contact (Eq. 2.11 integrated; it is the moment of the p_f drop in Figs 14a/15a, measured
  kinematically so that a light face (ψ = 10), whose p_f decays smoothly, is not misread).

Then **IV** without a shock; **I** if the core densified before the slug (or the slug never
did), **II** after; **III** if the shock started but the core never densified to its rear face.

Whether the answer is final (:func:`judge`: summary.json's ``complete`` and ``warnings``,
docs/outputs.md): not while the load is on, the core still crushes, the structure still moves
towards its support, I_t^avg has fewer than 10 periods, the run was cut short of its default end
or its history is partial; a densified core is warned about (its answer depends on the hardening
beyond ε_D) but final.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from . import params as P
from .errors import Coded


def normalise(history: dict, p0: float, I0: float, time_unit: float, eps_D: float | None) -> dict:
    """Add the normalised columns of the output contract (docs/contracts.md) to a dimensional
    history."""
    h = dict(history)
    h["t_bar"] = np.asarray(h["t"]) / time_unit
    h["p_f_bar"] = np.asarray(h["p_f"]) / p0
    h["p_t_bar"] = np.asarray(h["p_t"]) / p0
    h["I_t_over_I0"] = np.asarray(h["I_t"]) / I0
    if eps_D:
        h["eps_c_over_eps_D"] = np.asarray(h["eps_c"]) / eps_D
    return h


def _upward_crossings(y: np.ndarray) -> np.ndarray:
    s = np.signbit(y)
    return np.nonzero(s[:-1] & ~s[1:])[0]


def I_t_avg(t: np.ndarray, I_t: np.ndarray, p_f: np.ndarray, p0: float,
            n_periods: int = 10) -> tuple[float, int, float]:
    """(I_t^avg, periods used, start time of the averaging window); see the module docstring."""
    return I_t_avg_basis(t, I_t, p_f, p0, n_periods)[:3]


def I_t_avg_basis(t: np.ndarray, I_t: np.ndarray, p_f: np.ndarray, p0: float,
                  n_periods: int = 10) -> tuple[float, int, float, str, float | None]:
    """:func:`I_t_avg`, what the average was taken over and the period of I_t's oscillation
    (None where none was measured). The basis is ``"plateau"`` (I_t constant at the end),
    ``"periods"`` (whole periods of its oscillation, as many as the second element says) or
    ``"record"`` (no whole period: the mean of the last half, or a record of < 4 samples)."""
    t = np.asarray(t, float)
    I_t = np.asarray(I_t, float)
    p_f = np.asarray(p_f, float)
    if len(t) < 4:
        return float(I_t[-1]), 0, float(t[0]), "record", None
    loaded = np.nonzero(np.abs(p_f) > 0.01 * p0)[0]
    i0 = loaded[-1] + 1 if len(loaded) else 0
    if i0 >= len(t) - 3:
        i0 = len(t) // 2
    ts, Is = t[i0:], I_t[i0:]
    span = ts[-1] - ts[0]
    rng = float(np.ptp(Is))
    tol = max(0.005 * rng, 1e-9 * max(abs(Is).max(), 1e-300))
    moved = np.nonzero(np.abs(Is - Is[-1]) > tol)[0]
    j = moved[-1] + 1 if len(moved) else 0
    if j < len(ts) and (ts[-1] - ts[j] >= 0.1 * span or rng <= tol):
        return float(Is[j:].mean()), 0, float(ts[j]), "plateau", None
    half = ts >= ts[0] + 0.5 * span
    y = Is - Is[half].mean()
    up = _upward_crossings(np.where(half, y, np.nan))
    up = up[half[up] & half[np.minimum(up + 1, len(half) - 1)]]
    period = None
    if len(up) >= 2:
        tc = ts[up] - y[up] * (ts[up + 1] - ts[up]) / (y[up + 1] - y[up])
        period = (tc[-1] - tc[0]) / (len(tc) - 1)
        k = int(min(n_periods, np.floor((tc[-1] - ts[0]) / period + 1e-9)))
        a, b = tc[-1] - k * period, tc[-1]
        m = (ts >= a) & (ts <= b)
        if k >= 1 and m.sum() >= 3:
            return (float(np.trapezoid(Is[m], ts[m]) / (ts[m][-1] - ts[m][0])), k, float(a),
                    "periods", float(period))
    return (float(np.trapezoid(Is[half], ts[half]) / (ts[half][-1] - ts[half][0])), 0,
            float(ts[half][0]), "record", None if period is None else float(period))


def summarise(result, p0: float, I0: float, time_unit: float, eps_D: float | None) -> dict:
    """The scalars of summary.json (docs/contracts.md) from a
    :class:`~sandslug.result.SimResult`."""
    h = result.history
    I_t = np.asarray(h["I_t"], float)
    eps_c = np.asarray(h.get("eps_c", np.zeros_like(I_t)), float)
    avg, periods, t_from, basis, period = I_t_avg_basis(h["t"], I_t, h["p_f"], p0)
    s = {
        "I_t_max_over_I0": float(I_t.max() / I0),
        "I_t_avg_over_I0": float(avg / I0),
        "I_t_avg_periods": periods,
        "I_t_avg_from_t_bar": t_from / time_unit,
        "I_t_avg_basis": basis,
        "I_t_period": period,
        "I_t_final_over_I0": float(I_t[-1] / I0),
        "eps_c_max": float(eps_c.max()) if len(eps_c) else 0.0,
        "eps_c_max_over_eps_D": float(eps_c.max() / eps_D) if eps_D else 0.0,
        "p_f_bar_max": float(np.max(h["p_f"]) / p0),
        "p_t_bar_max": float(np.max(h["p_t"]) / p0),
        "t_bar_end": float(h["t"][-1] / time_unit),
        "stopped_early": bool(result.stopped_early),
    }
    E = [k for k in ("disc_kinetic", "disc_elastic", "fe_kinetic", "fe_elastic", "fe_plastic",
                     "fe_viscous", "fe_landing_loss", "contact_dissipation") if k in h]
    if E:
        tot = sum(float(np.asarray(h[k])[0]) for k in E)
        if tot > 0:
            s["energy_final_fractions"] = {k: float(np.asarray(h[k])[-1]) / tot for k in E}
    for k in ("n_particles", "n_elements", "n_steps", "dt", "momentum_balance_error"):
        s[k] = result.info.get(k)
    s.update({k: v for k, v in result.info.items() if k not in s})
    return s


# ---------------------------------------------------------------------------------------------
# analysis of a history: smoothing, event times, the slap, the regime
# ---------------------------------------------------------------------------------------------


def smooth(t, y, width: float = 0.03):
    """Moving average of ``y`` over ``width`` (in the units of ``t``; samples ~uniform): the
    discs' contact force is sampled instantaneously and fluctuates from sample to sample."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if len(t) < 3:
        return y
    dt = float(np.median(np.diff(t)))
    n = int(max(1, round(width / dt))) if dt > 0 else 1
    if n <= 1:
        return y
    k = np.ones(n) / n
    num = np.convolve(y, k, mode="same")
    den = np.convolve(np.ones_like(y), k, mode="same")
    return num / den


def first_time(t, mask) -> float | None:
    """The first ``t`` where ``mask`` holds (None if it never does)."""
    i = np.nonzero(mask)[0]
    return float(t[i[0]]) if len(i) else None


def last_time(t, mask) -> float | None:
    """The last ``t`` where ``mask`` holds (None if it never does)."""
    i = np.nonzero(mask)[0]
    return float(t[i[-1]]) if len(i) else None


def slap_time(t_bar, p_t_bar) -> float | None:
    """The slap of §3.4: the first time the transmitted pressure exceeds the rigid-face sand
    pressure p_0 (p̄_t > 1) — "a sudden increase in p_t to levels significantly above
    ρ̄ρ_s v_0²/ε_s". None if it never does."""
    return first_time(t_bar, np.asarray(p_t_bar) > 1.0)


def early_peak(t_bar, p_f_bar, t_bar_until: float = 0.05) -> float:
    """The peak p̄_f of the first-contact transient (t̄ < ``t_bar_until``; NaN if no sample)."""
    m = np.asarray(t_bar) < t_bar_until
    return float(np.max(np.asarray(p_f_bar)[m])) if m.any() else np.nan


def slug_densified_time(t_bar, p_f_bar, face_velocity, v0: float, eps_s: float) -> float | None:
    """Event (ii) of §2.1.1: the t̄ at which the slug's compaction front reaches its top
    (s̄_s = 1), measured kinematically: ṡ_s = (1 − v̄)/ε_s (Eq. 2.11), so s̄_s = 1 when the face
    has closed ∫ (1 − v̄_f) dt̄ = ε_s from first contact (p̄_f > 0.05). It is the moment of the p_f
    drop in Figs 14a/15a, measured so that a light face (ψ = 10), whose p_f decays smoothly, is not
    misread. None if it does not happen within the record."""
    t = np.asarray(t_bar, float)
    pf = np.asarray(p_f_bar, float)
    vf = -np.asarray(face_velocity, float) / v0  # towards the foundation, / v_0
    contact = np.nonzero(pf > 0.05)[0]
    if not len(contact):
        return None
    i0 = contact[0]
    closing = np.concatenate([[0.0], np.cumsum(0.5 * ((1 - vf[i0 + 1:]) + (1 - vf[i0:-1]))
                                                * np.diff(t[i0:]))])
    js = np.nonzero(closing >= eps_s)[0]
    return float(t[i0 + js[0]]) if len(js) else None


YIELDED = 0.01  # yielded: permanent compression ≥ 1 %, of the core and of its row under the face
# (§3.4, G-IV: "no permanent core compression … only elastic core compression strains less than
# about 1%")
DENSE_ROW = 0.95  # a row has densified: its permanent compression ≥ 0.95 ε_D


def classify_regime(t_bar, eps_c_face, eps_c_rear, eps_c_plastic, p_f_bar, p_t_bar,
                    face_velocity, v0: float, eps_D: float = P.EPS_D,
                    eps_s: float = P.eps_s(P.RHO_BAR)) -> tuple[str, dict]:
    """The regime (I–IV) a coupled run showed, from the events of §2.1 in the order §2.2 names
    them (see the module docstring).

    ``eps_c_face``, ``eps_c_rear``: the permanent compression of the core's row under the face
    sheet and of its row on the foundation (history columns of a coupled plate run);
    ``eps_c_plastic``: the core's mean permanent compression; ``face_velocity``: the front face's
    velocity in the model's axes (negative towards the foundation); ``v0``: the slug's speed.
    Returns (regime, events): the t̄ of each event (None where it did not occur) and the
    maxima of the three compressions / ε_D.
    """
    t = np.asarray(t_bar, float)
    face = np.asarray(eps_c_face, float)
    rear = np.asarray(eps_c_rear, float)
    epl = np.asarray(eps_c_plastic, float)
    top = float(epl.max()) if len(epl) else 0.0
    ev = {"t_bar_shock_initiated": first_time(t, (face >= YIELDED) & (epl >= YIELDED)),
          "t_bar_core_densified": first_time(t, rear >= DENSE_ROW * eps_D),
          "t_bar_slug_densified": slug_densified_time(t, p_f_bar, face_velocity, v0, eps_s),
          "t_bar_core_stopped": None,
          "t_bar_slap": None,
          "eps_c_face_max_over_eps_D": float(face.max() / eps_D) if len(face) else 0.0,
          "eps_c_rear_max_over_eps_D": float(rear.max() / eps_D) if len(rear) else 0.0,
          "eps_c_plastic_max_over_eps_D": top / eps_D}
    if ev["t_bar_shock_initiated"] is None:  # Case (II), §2.1.4: no plastic shock (regime IV)
        return "IV", ev
    # the end of core compression: ε_c^pl first within 0.1 % of its maximum (event ii-a when
    # the rear has not densified)
    ev["t_bar_core_stopped"] = first_time(t, epl >= (1.0 - 1e-3) * top)
    td, ts = ev["t_bar_core_densified"], ev["t_bar_slug_densified"]
    if td is None:  # the crush ended short of the rear face: arrested (event ii-a)
        return "III", ev
    # event (i) or (ii-b): the core densified through to the rear face; the slap (§3.4) follows
    after = t >= td
    ev["t_bar_slap"] = first_time(t[after], np.asarray(p_t_bar, float)[after] > 1.0)
    return ("I" if ts is None or td < ts else "II"), ev


def regime_of_history(h: dict) -> tuple[str | None, dict]:
    """:func:`classify_regime` of a coupled run's history as read from its history.nc (the
    columns of docs/contracts.md, and its spec as JSON in ``h["attrs"]["spec"]``); (None, {}) for
    a history without the ``eps_c_face``/``eps_c_rear`` columns (a run made before they were
    recorded: re-run it)."""
    if "eps_c_rear" not in h:
        return None, {}
    spec = json.loads(h["attrs"]["spec"])
    s = spec["sand"]
    eps_s = P.eps_s(s["rho_bar"], s["rho_max"])
    eps_D = spec["target"]["eps_D"]
    return classify_regime(h["t_bar"], h["eps_c_face"], h["eps_c_rear"], h["eps_c_plastic"],
                           h["p_f_bar"], h["p_t_bar"], h["face_velocity"], s["velocity"], eps_D,
                           eps_s)


# ---------------------------------------------------------------------------------------------
# is the answer final? (summary.json ``complete`` and ``warnings``, docs/outputs.md)
# ---------------------------------------------------------------------------------------------

W = Coded  # each warning of judge: a code and its message (docs/contracts.md)
N_PERIODS = 10  # I_t^avg over 10 oscillations of I_t (§3.3)
TAIL = 0.05  # the last 5 % of the record: is the core still crushing there?
MOVING = 0.01  # structure's momentum towards its support, mean after the load, / I_0
DENSIFIED = 0.95  # ε_c ≥ 0.95 ε_D: the core has densified (on average; cf. DENSE_ROW)


@dataclass(frozen=True)
class Expected:
    """What a run must cover for its answer to be final (:mod:`sandslug.outputs` fills it from
    the spec). Times in t̄."""

    time_unit: float  # H/v_0, s
    I0: float  # N s/m²
    t_load_bar: float  # the load is over (the slug has arrived, the lumped core has stopped)
    load_why: str  # what sets t_load_bar, for the message
    t_end_asked_bar: float | None = None  # run.t_end_bar (or run.t_end over the time unit)
    t_end_given: str = "run.t_end_bar"  # the key the end was given by, for the message
    t_end_default_bar: float | None = None  # the scenario's default end (None: not computed)
    eps_D: float | None = None  # None: no core
    hardening: str | None = None  # names the key the densified answer depends on
    structure: bool = True  # an FE structure, which oscillates (False: the rigid face)


def judge(h: dict, summary: dict, exp: Expected) -> tuple[bool, list[str]]:
    """(complete, warnings) of a run from its normalised history ``h`` and its summary (the
    keys of :func:`summarise`).

    Not final (``complete = False``), one warning each: a partial history (``status``); an end
    before the scenario's default (``run.t_end_bar``); the load not over at the end
    (t̄_end < ``exp.t_load_bar``); the core still crushing (max ε_c, of the permanent part
    where recorded, over the last :data:`TAIL` of the record above the max before it by > 0.5 %);
    the structure still moving towards its support (its momentum, mean over I_t^avg's window,
    > :data:`MOVING` I_0); I_t^avg over fewer than :data:`N_PERIODS` periods of a structure's
    oscillation (a plateau needs none; the rigid face has no oscillation). Final but warned:
    a core that densified (ε_c^max ≥ 0.95 ε_D), whose answer depends on the hardening beyond ε_D.
    """
    t = np.asarray(h["t_bar"], float)
    te = float(t[-1]) if len(t) else 0.0
    final: list[str] = []
    notes: list[str] = []
    status = summary.get("status")
    if status:
        final.append(W("partial", f"the run {status} at t_bar = {te:.4g}: the history and these results are "
                     "partial"))
    asked, default = exp.t_end_asked_bar, exp.t_end_default_bar
    if asked is not None and default is not None and asked < default * (1.0 - 1e-9):
        final.append(W("t_end_before_default",
                       f"{exp.t_end_given} = {asked:g} ends the run before the scenario's "
                       f"default end t_bar = {default:.4g}"))
    loading = te < exp.t_load_bar * (1.0 - 1e-9) and not summary.get("stopped_early")
    if loading:
        fix = (f"leave run.t_end_bar out (the default end is t_bar = {default:.4g})"
               if default is not None else f"run to run.t_end_bar >= {2.0 * exp.t_load_bar:.3g}")
        final.append(W("load_not_over", f"the load is not over at the end, t_bar = {te:.4g} < "
                       f"{exp.t_load_bar:.4g} ({exp.load_why}): {fix}"))
    crushing = False
    if exp.eps_D and len(t) > 4:
        x = np.asarray(h["eps_c_plastic"] if "eps_c_plastic" in h else h["eps_c"], float)
        w = max(3, math.ceil(TAIL * len(x)))
        if len(x) > w + 1:
            before, tail = float(np.max(x[:-w])), float(np.max(x[-w:]))
            crushing = tail - before > max(0.005 * float(np.max(np.abs(x))), 1e-6)
            if crushing:
                final.append(W("core_still_crushing", f"the core is still crushing at the end: "
                               f"eps_c rose from {before:.4g} to {tail:.4g} over the last "
                               f"{TAIL:.0%} of the record"))
    mom = h.get("momentum_structure", h.get("P_s"))
    if mom is not None and len(t) > 1 and not (loading or crushing):
        m = t >= summary.get("I_t_avg_from_t_bar", t[0])
        if m.sum() < 2:
            m[-2:] = True
        mean = float(np.trapezoid(np.asarray(mom, float)[m], t[m]) / (t[m][-1] - t[m][0]))
        if mean > MOVING * exp.I0:
            final.append(W("structure_moving", f"the structure is still moving towards its "
                           f"support at the end: its momentum, mean over t_bar >= "
                           f"{t[m][0]:.4g}, is {mean / exp.I0:.3g} I_0"))
    basis, k = summary.get("I_t_avg_basis"), int(summary.get("I_t_avg_periods") or 0)
    short = basis == "record" or (basis == "periods" and k < N_PERIODS)
    if exp.structure and short and not (loading or status):
        period = summary.get("I_t_period")
        more = (f": run to run.t_end_bar >= "
                f"{te + (N_PERIODS - k + 2) * period / exp.time_unit:.3g}" if period else "")
        if basis == "periods":
            final.append(W("I_t_avg_few_periods", f"I_t_avg is the mean over {k} period(s) of "
                           f"the oscillation of I_t, fewer than the {N_PERIODS} of §3.3{more}"))
        else:
            final.append(W("I_t_avg_no_period", "I_t_avg is the mean of the last half of the "
                           f"record after the load: no whole period of the oscillation of I_t "
                           f"was found ({N_PERIODS} wanted, §3.3){more}"))
    eps_max = summary.get("eps_c_max")
    if exp.eps_D and eps_max is not None and eps_max >= DENSIFIED * exp.eps_D:
        notes.append(W("core_densified", f"the core densified (eps_c_max = {eps_max:.4g} >= "
                       f"{DENSIFIED:g} eps_D = {DENSIFIED * exp.eps_D:.4g}): the answer depends "
                       f"on {exp.hardening or 'target.hardening_modulus'}"))
    return not final, final + notes
