"""Derived quantities of a run: normalised histories, I_t^max, I_t^avg, ε_c^max.

Normalisations (design.md): t̄ = t v_0/H, p̄ = p ε_s/(ρ̄ρ_s v_0²), I_0 = ρ̄ρ_s H v_0.

I_t^avg (paper §3.3: "the time-averaged transmitted momentum, averaged over 10 oscillations of the
I_t versus time curve") is computed by :func:`I_t_avg` on the part of the record after the sand
has stopped loading the target (after the last sample where |p_f| exceeds 1 % of p_0):

* a *plateau* — I_t constant (within 0.5 % of its range) over at least the last 10 % of that part,
  as for an unattached structure that has lifted off — gives I_t^avg = the plateau's value;
* otherwise I_t oscillates: its period is the mean spacing of the upward crossings of I_t − mean
  over the second half of that part, and I_t^avg is the mean of I_t over the last min(10,
  available) whole periods. ``I_t_avg_periods`` reports how many (0 for a plateau or a record too
  short for a whole period, where the mean of the last half is used).
"""

from __future__ import annotations

import numpy as np


def normalise(history: dict, p0: float, I0: float, time_unit: float, eps_D: float | None) -> dict:
    """Add the normalised columns of design.md's contract to a dimensional history."""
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
    t = np.asarray(t, float)
    I_t = np.asarray(I_t, float)
    p_f = np.asarray(p_f, float)
    if len(t) < 4:
        return float(I_t[-1]), 0, float(t[0])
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
        return float(Is[j:].mean()), 0, float(ts[j])
    half = ts >= ts[0] + 0.5 * span
    y = Is - Is[half].mean()
    up = _upward_crossings(np.where(half, y, np.nan))
    up = up[half[up] & half[np.minimum(up + 1, len(half) - 1)]]
    if len(up) >= 2:
        tc = ts[up] - y[up] * (ts[up + 1] - ts[up]) / (y[up + 1] - y[up])
        period = (tc[-1] - tc[0]) / (len(tc) - 1)
        k = int(min(n_periods, np.floor((tc[-1] - ts[0]) / period + 1e-9)))
        a, b = tc[-1] - k * period, tc[-1]
        m = (ts >= a) & (ts <= b)
        if k >= 1 and m.sum() >= 3:
            return float(np.trapezoid(Is[m], ts[m]) / (ts[m][-1] - ts[m][0])), k, float(a)
    return float(np.trapezoid(Is[half], ts[half]) / (ts[half][-1] - ts[half][0])), 0, \
        float(ts[half][0])


def summarise(result, p0: float, I0: float, time_unit: float, eps_D: float | None) -> dict:
    """The scalars of summary.json (design.md) from a :class:`~sandslug.result.SimResult`."""
    h = result.history
    I_t = np.asarray(h["I_t"], float)
    eps_c = np.asarray(h.get("eps_c", np.zeros_like(I_t)), float)
    avg, periods, t_from = I_t_avg(h["t"], I_t, h["p_f"], p0)
    s = {
        "I_t_max_over_I0": float(I_t.max() / I0),
        "I_t_avg_over_I0": float(avg / I0),
        "I_t_avg_periods": periods,
        "I_t_avg_from_t_bar": t_from / time_unit,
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
