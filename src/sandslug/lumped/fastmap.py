"""Regime maps of the lumped model, vectorised over a grid (Figs 5a, 5b, 6b).

No ODE solver per point. Each point is one compiled loop:

* phase A (Eqs 2.9–2.11, s̄_f ≡ s_f/H, C1) is integrated with classical RK4 using the slug's
  shock position s̄_s ∈ [0, 1] as the independent variable (ds̄_s/dt̄ = (1 − v̄)/ε_s > 0), so that
  event (ii) falls exactly on the last step; event (i) (s̄_f = 1/H̄) is located inside its step by
  the cubic Hermite interpolant of s̄_f, t̄ and v̄;
* after event (ii) everything is closed form (paper-notes §2): with M̄ = m̄ + ψm̄ + H̄ s̄_f and
  u = v̄², u M̄² − u_1 M̄_1² = −k̄ (M̄² − M̄_1²), k̄ = σ̄_c ψ m̄ ε_D/(ε_s H̄), so the arrest mass is
  M̄_stop = M̄_1 √(1 + u_1/k̄) and s̄_f,max = s̄_f1 + (M̄_stop − M̄_1)/H̄; the time to reach M̄ is
  t̄ − t̄_1 = ε_D (M̄² − M̄_1²) / (H̄ (M̄_1 v̄_1 + M̄ v̄)) (from d(Mv)/dt = −σ_c, written in a form
  that stays exact as σ̄_c → 0).

``regime_map`` returns an ``xarray.Dataset`` on the outer grid (dims ``H_bar``, ``sigma_bar``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .. import params as P

N_STEPS = 256  # RK4 steps in s̄_s for phase A; error ≪ 1e-3 in ε_c^max/ε_D (tests)


@numba.njit(cache=True)
def _rhs(v, sf, ss, psi, mb, Hb, eD, es, sb):
    num = psi * mb * eD * (1.0 - v) ** 2 - Hb * es * v * v - sb * psi * mb * eD  # (2.9)
    den = Hb * eD * es * sf + psi * mb * eD * es * ss + mb * eD * es
    dtds = es / (1.0 - v)  # 1/(ds̄_s/dt̄), Eq. (2.11)
    return num / den * dtds, v / eD * dtds, dtds  # dv̄/ds̄_s, ds̄_f/ds̄_s, dt̄/ds̄_s


@numba.njit(cache=True)
def _hermite_root(y0, d0, y1, d1, h, target):
    """s in [0, h] where the cubic Hermite interpolant of y crosses target (bisection)."""
    lo, hi = 0.0, h
    for _ in range(60):
        m = 0.5 * (lo + hi)
        s = m / h
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        y = h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1
        if y < target:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def _hermite(y0, d0, y1, d1, h, x):
    s = x / h
    return ((2 * s**3 - 3 * s**2 + 1) * y0 + (s**3 - 2 * s**2 + s) * h * d0
            + (-2 * s**3 + 3 * s**2) * y1 + (s**3 - s**2) * h * d1)


@numba.njit(cache=True)
def solve_point(sb, Hb, psi, mb, eD, es, n_steps):
    """Regime (1-4), ε_c^max/ε_D, t̄_end, t̄_core (NaN: never), t̄_sand, v̄_1 (NaN), I_t/I_0."""
    nan = np.nan
    if sb >= P.SIGMA_BAR_IV:  # Case II (C2): regime IV, slug densifies at t̄ = ε_s (C4)
        return 4, 0.0, 0.0, nan, es, nan, 1.0
    sf_dense = 1.0 / Hb
    h = 1.0 / n_steps
    v = 0.0
    sf = 0.0
    t = 0.0
    ss = 0.0
    for i in range(n_steps):
        k1v, k1f, k1t = _rhs(v, sf, ss, psi, mb, Hb, eD, es, sb)
        k2v, k2f, k2t = _rhs(v + 0.5 * h * k1v, sf + 0.5 * h * k1f, ss + 0.5 * h, psi, mb, Hb, eD, es, sb)
        k3v, k3f, k3t = _rhs(v + 0.5 * h * k2v, sf + 0.5 * h * k2f, ss + 0.5 * h, psi, mb, Hb, eD, es, sb)
        k4v, k4f, k4t = _rhs(v + h * k3v, sf + h * k3f, ss + h, psi, mb, Hb, eD, es, sb)
        vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        sfn = sf + h / 6.0 * (k1f + 2 * k2f + 2 * k3f + k4f)
        tn = t + h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t)
        ssn = (i + 1) * h
        if sfn >= sf_dense:
            # event (i) inside this step: locate it on the Hermite interpolant of s̄_f
            dvn, dfn, dtn = _rhs(vn, sfn, ssn, psi, mb, Hb, eD, es, sb)
            x = _hermite_root(sf, k1f, sfn, dfn, h, sf_dense)
            t0 = _hermite(t, k1t, tn, dtn, h, x)
            v0 = _hermite(v, k1v, vn, dvn, h, x)
            ss0 = ss + x
            t_sand = t0 + es * (1.0 - ss0)  # C3
            I_t = sb * t0 / es + (1.0 / psi + Hb * sf_dense / (psi * mb) + ss0) * v0 + (1.0 - ss0)
            return 1, 1.0, t0, t0, t_sand, nan, I_t
        v, sf, t, ss = vn, sfn, tn, ssn
    # event (ii) at s̄_s = 1: closed-form phase B (paper-notes §2)
    t1, v1, sf1 = t, v, sf
    M1 = mb + psi * mb + Hb * sf1
    Mc = mb + psi * mb + Hb * sf_dense  # M̄ at full densification, s̄_f = 1/H̄
    kb = sb * psi * mb * eD / (es * Hb)
    if kb > 0.0:
        Mstop = M1 * math.sqrt(1.0 + v1 * v1 / kb)
    else:
        Mstop = np.inf
    if Mstop >= Mc:  # event (ii-b): regime II
        vc2 = (v1 * v1 + kb) * M1 * M1 / (Mc * Mc) - kb
        vc = math.sqrt(max(vc2, 0.0))
        tc = t1 + eD * (Mc * Mc - M1 * M1) / (Hb * (M1 * v1 + Mc * vc))
        I_t = sb * tc / es + Mc / (psi * mb) * vc
        return 2, 1.0, tc, tc, t1, v1, I_t
    sf_max = sf1 + (Mstop - M1) / Hb
    t_end = t1 + eD * (Mstop * Mstop - M1 * M1) / (Hb * M1 * v1)
    return 3, sf_max * Hb, t_end, nan, t1, v1, sb * t_end / es


@numba.njit(cache=True, parallel=True)
def _map_kernel(sigma_bar, H_bar, psi, mb, eD, es, n_steps):
    nh = H_bar.shape[0]
    ns = sigma_bar.shape[0]
    regime = np.empty((nh, ns), np.int8)
    eps = np.empty((nh, ns))
    t_end = np.empty((nh, ns))
    t_core = np.empty((nh, ns))
    t_sand = np.empty((nh, ns))
    v1 = np.empty((nh, ns))
    It = np.empty((nh, ns))
    for k in numba.prange(nh * ns):
        i = k // ns
        j = k % ns
        r, e, te, tc, tsd, vv, ii = solve_point(sigma_bar[j], H_bar[i], psi, mb, eD, es, n_steps)
        regime[i, j] = r
        eps[i, j] = e
        t_end[i, j] = te
        t_core[i, j] = tc
        t_sand[i, j] = tsd
        v1[i, j] = vv
        It[i, j] = ii
    return regime, eps, t_end, t_core, t_sand, v1, It


def default_axes(n: int = 400):
    """Log-spaced axes of Fig. 5: σ̄_c from 0.01 to 10, H̄ from 0.1 to 100."""
    return np.logspace(-2, 1, n), np.logspace(-1, 2, n)


def regime_map(sigma_bar=None, H_bar=None, psi: float = P.PSI, m_bar: float = P.M_BAR,
               rho_bar: float = P.RHO_BAR, eps_D: float = P.EPS_D, rho_max: float = P.RHO_MAX,
               n: int = 400, n_steps: int = N_STEPS):
    """The regime map on the outer grid ``H_bar × sigma_bar`` as an ``xarray.Dataset``.

    Variables: ``regime`` (1–4), ``eps_c_max_over_eps_D``, ``t_bar_end``,
    ``t_bar_core_densified`` (NaN: never), ``t_bar_sand_densified``, ``v_bar_sand_densified``
    (NaN if the core densified first) and ``I_t_over_I0`` (1 by momentum conservation: a check).
    """
    import xarray as xr

    s_def, h_def = default_axes(n)
    sigma_bar = np.atleast_1d(np.asarray(s_def if sigma_bar is None else sigma_bar, dtype=float))
    H_bar = np.atleast_1d(np.asarray(h_def if H_bar is None else H_bar, dtype=float))
    # validate the scalars (and every axis value) through the one place that knows the rules
    P.Groups(sigma_bar=float(sigma_bar.min()), H_bar=float(H_bar.min()), psi=psi, m_bar=m_bar,
             rho_bar=rho_bar, eps_D=eps_D, rho_max=rho_max)
    P.Groups(sigma_bar=float(sigma_bar.max()), H_bar=float(H_bar.max()), psi=psi, m_bar=m_bar,
             rho_bar=rho_bar, eps_D=eps_D, rho_max=rho_max)
    es = 1.0 - rho_bar / rho_max
    out = _map_kernel(sigma_bar, H_bar, float(psi), float(m_bar), float(eps_D), es, int(n_steps))
    names = ("regime", "eps_c_max_over_eps_D", "t_bar_end", "t_bar_core_densified",
             "t_bar_sand_densified", "v_bar_sand_densified", "I_t_over_I0")
    dims = ("H_bar", "sigma_bar")
    ds = xr.Dataset({k: (dims, a) for k, a in zip(names, out)},
                    coords={"H_bar": H_bar, "sigma_bar": sigma_bar})
    ds["regime"].attrs.update(long_name="regime of behaviour", flag_values=[1, 2, 3, 4],
                              flag_meanings="I II III IV")
    ds["eps_c_max_over_eps_D"].attrs["long_name"] = "maximum core compression / eps_D"
    ds.attrs.update(psi=psi, m_bar=m_bar, rho_bar=rho_bar, eps_D=eps_D, rho_max=rho_max,
                    eps_s=es, model="sandslug lumped model (Liu, Wadley & Deshpande 2014, §2)")
    return ds
