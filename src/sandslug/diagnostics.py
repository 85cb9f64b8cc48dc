"""Derived quantities of a run: normalised histories, I_t^max, I_t^avg, ε_c^max.

Normalisations (design.md): t̄ = t v_0/H, p̄ = p ε_s/(ρ̄ρ_s v_0²), I_0 = ρ̄ρ_s H v_0.

I_t^avg (paper §3.3: "the time-averaged transmitted momentum, averaged over 10 oscillations of the
I_t versus time curve") is computed by :func:`I_t_avg`:

1. the *steady* part of the record starts when the sand has stopped loading the target, i.e. after
   the last sample where |p_f| exceeds 1 % of the rigid-face pressure p_0 (or half-way through the
   record if the load never ends inside it);
2. on that part, the oscillation's period is the mean spacing of the upward crossings of
   I_t − mean(I_t) (at least two crossings are needed);
3. I_t^avg is the mean of I_t over the last min(10, available) whole periods; with fewer than
   one period (or no oscillation, e.g. an unattached plate that has lifted off), the mean of the
   steady part. The number of periods used is reported as ``I_t_avg_periods``.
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
    y = Is - Is.mean()
    if np.ptp(Is) <= 1e-6 * max(abs(Is).max(), 1e-300):
        return float(Is.mean()), 0, float(ts[0])
    up = _upward_crossings(y)
    if len(up) >= 2:
        # interpolate the crossing times
        tc = ts[up] - y[up] * (ts[up + 1] - ts[up]) / (y[up + 1] - y[up])
        k = min(n_periods, len(tc) - 1)
        a, b = tc[-1 - k], tc[-1]
        m = (ts >= a) & (ts <= b)
        if m.sum() >= 3:
            return float(np.trapezoid(Is[m], ts[m]) / (ts[m][-1] - ts[m][0])), int(k), float(a)
    return float(np.trapezoid(Is, ts) / (ts[-1] - ts[0])), 0, float(ts[0])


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
    for k in ("n_particles", "n_elements", "n_steps", "dt", "momentum_balance_error"):
        s[k] = result.info.get(k)
    s.update({k: v for k, v in result.info.items() if k not in s})
    return s
