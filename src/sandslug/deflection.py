"""The deflection results of a beam run (issue 14): summary.json's ``w_max``, ``w_final``,
``core_crush_mid_max``, ``plastic_dissipation`` and what says they are not final.

* ``w_max``: the largest mid-span deflection of the back face, ``w_mid`` (m, away from the load);
  ``w_front_max`` likewise for the front face;
* ``w_final``: the permanent deflection, the mean of ``w_mid`` over the whole periods of its
  ringing in the last :data:`TAIL` of the record (all of it where it has fewer than two); ``w_final_amplitude`` is half the range of
  that ringing there. A ringing larger than :data:`RINGING` of ``w_final`` (or of ``w_max`` for
  an elastic beam) is warned about: the mean of a few periods is not the permanent value;
* ``w_ring_frequency``: the frequency of that ringing (Hz, :func:`ringing_frequency` over the same
  tail, or from the peak of ``w_mid`` on where the tail holds fewer than two periods; None where
  neither does), to set beside beam theory's f_1;
* ``core_crush_mid_max`` (sandwich): the largest w_front − w_mid;
* ``plastic_dissipation``: the plastic (and viscous) work in the structure at the end, per unit
  area of the width the run is normalised by (J/m²) and as a fraction of the energy put in.
"""

from __future__ import annotations

import numpy as np

from .errors import Coded

TAIL = 0.25  # the last quarter of the record
RINGING = 0.1  # an elastic ringing of more than 10 % of w_final: warned


def ringing_frequency(t, w) -> float | None:
    """The frequency (Hz) of ``w(t)``'s oscillation about its mean: whole periods between its
    first and last upward crossings of the mean, each crossing time interpolated linearly; None
    with fewer than two crossings."""
    t = np.asarray(t, float)
    y = np.asarray(w, float) - np.mean(w)
    s = np.signbit(y)
    up = np.nonzero(s[:-1] & ~s[1:])[0]
    if len(up) < 2:
        return None
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return float((len(tc) - 1) / (tc[-1] - tc[0]))


def whole_periods(t, w) -> tuple[int, int]:
    """(first, last) sample of the whole periods of ``w``'s oscillation about its mean (its first
    and last upward crossings); the whole record where it has fewer than two."""
    y = np.asarray(w, float) - np.mean(w)
    s = np.signbit(y)
    up = np.nonzero(s[:-1] & ~s[1:])[0]
    if len(up) < 2:
        return 0, len(y) - 1
    return int(up[0]), int(up[-1])


def deflection_summary(h: dict) -> tuple[dict, list[str]]:
    """(summary keys, warnings) from a beam run's history (the columns ``w_mid`` …; none
    where the history has no ``w_mid``)."""
    if "w_mid" not in h:
        return {}, []
    t = np.asarray(h["t"], float)
    w = np.asarray(h["w_mid"], float)
    out: dict = {"w_max": float(w.max())}
    if "w_front" in h:
        out["w_front_max"] = float(np.asarray(h["w_front"], float).max())
    tail = t >= t[0] + (1.0 - TAIL) * (t[-1] - t[0])
    if tail.sum() < 2:
        tail[-2:] = True
    wt, tt = w[tail], t[tail]
    i0, i1 = whole_periods(tt, wt)  # the mean over whole periods of the ringing where it has them
    out["w_final"] = float(np.trapezoid(wt[i0:i1 + 1], tt[i0:i1 + 1]) / (tt[i1] - tt[i0]))
    out["w_final_amplitude"] = float(0.5 * np.ptp(wt))
    f = ringing_frequency(tt, wt)
    if f is None:  # fewer than two periods in the tail: from the peak on, if they are there
        after = t >= t[int(np.argmax(w))]
        f = ringing_frequency(t[after], w[after]) if after.sum() > 4 else None
    out["w_ring_frequency"] = f
    if "core_crush_mid" in h:
        out["core_crush_mid_max"] = float(np.asarray(h["core_crush_mid"], float).max())
    warns = []
    ref = max(abs(out["w_final"]), 1e-3 * abs(out["w_max"]))
    if out["w_final_amplitude"] > RINGING * ref and abs(out["w_final"]) > 0.05 * out["w_max"]:
        warns.append(Coded("w_final_ringing", f"w_final = {out['w_final']:.4g} m is the mean of "
                           f"an elastic ringing of amplitude {out['w_final_amplitude']:.3g} m "
                           f"over the last {TAIL:.0%} of the record: the permanent deflection "
                           "is known to about that"))
    for k in ("fe_plastic", "plastic"):
        if k in h:
            pl = float(np.asarray(h[k], float)[-1])
            vis = float(np.asarray(h.get("fe_viscous", h.get("viscous", [0.0])), float)[-1])
            out["plastic_dissipation"] = pl + vis
            break
    return out, warns
