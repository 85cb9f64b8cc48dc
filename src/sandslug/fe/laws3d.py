"""The constitutive laws of the 3D element (hex.py): the 2D laws' math with six stress components.

The material table, the per-call constants (:func:`sandslug.fe.constitutive.constants`: λ, μ
and each law's own) and the laws' ids are the 2D ones (:mod:`sandslug.fe.constitutive`): a
material row works in either dimension. What differs is the number of components: the stress
(σ11, σ22, σ33, σ23, σ13, σ12) and, in the history ``hist`` (Np, N_HIST3), the plastic strain
(ε^p_11, ε^p_22, ε^p_33, γ^p_23, γ^p_13, γ^p_12) (engineering shears) in columns 0–5, J2's
equivalent plastic strain ε̄^p in column 6 and the foam's compaction pressure p_s of σ^n in
column 7.

* **elastic**: the trial stress is the answer.
* **J2** (:mod:`.constitutive.j2`): q = √(3/2 s:s) with all six components, the same radial return
  Δε̄^p = f^tr/(3μ + H) (Simo & Hughes, Box 3.2) and the same Cowper–Symonds root
  (:func:`.constitutive.j2._rate_root`, dimension-free).
* **foam** (:mod:`.constitutive.foam_overstress`, Eqs 3.7–3.12): every component flows on its own
  at Y = σ_c by the implicit over-stress update of one component
  (:func:`.constitutive.foam_overstress._flow`, dimension-free); the crush direction, which
  densifies beyond ε_D (hardening H_t, or lock-up), is x_3, through the plate's thickness (the 2D
  law's component 2); the three normal components are coupled through the elasticity and solved
  by Gauss–Seidel sweeps as in 2D, the three shears each on its own. **Full compaction** as in
  2D (issue 24, :mod:`.constitutive.foam_overstress`): below the relative volume J_f the
  compacted cell walls carry p_s = E_c (1/J − 1/J_f) beside the skeleton, σ = σ_skeleton − p_s I,
  with ln J read from the law's own state, tr σ_skeleton/(3K) + tr ε^p (the trace of the
  point's strain increments; rotations keep it). A foam hex gives each point its own dilatation
  and no enhanced strain (hex.py), so this is the point's ln J_g.

The 2D laws are not changed: these functions sit beside them.
"""

from __future__ import annotations

import math

import numba as nb

from .constitutive import FOAM, J2
from .constitutive.foam_overstress import (EPS_D, H_T, I3K, IJF, IKN, IKNH, IKS, KD, LNJ_F, Y,
                                           _flow, compaction_energy, compaction_pressure)
from .constitutive.j2 import CS_Q, H_ISO, KDDT, KI3MH, SIG_Y, _rate_root
from .constitutive.layout import E, K_LAM, K_MU

N_HIST3 = 8
H3_EQ = 6  # ε̄^p of J2
H3_PS = 7  # the foam's compaction pressure p_s of σ^n (Pa)
FOAM_ID = FOAM
CRUSH = 2  # the foam's crush component: σ_33


@nb.njit(cache=True, inline="always")
def q2_3(t):
    """q² = 3/2 s:s of a 6-component stress tuple."""
    p = (t[0] + t[1] + t[2]) / 3.0
    a = t[0] - p
    b = t[1] - p
    c = t[2] - p
    return 1.5 * (a * a + b * b + c * c + 2.0 * (t[3] * t[3] + t[4] * t[4] + t[5] * t[5]))


@nb.njit(cache=True, error_model="numpy")
def j2_return3(t, hist, o, mtab, mcon, k):
    """J2's radial return of the trial stress t (6-tuple) of point row o (Simo & Hughes,
    Box 3.2), its history updated in place: (σ (6-tuple), w_p, w_v) per unit volume (t, 0, 0
    where it stays elastic)."""
    H = mtab[k, H_ISO]
    ep = hist[o, H3_EQ]
    sy = mtab[k, SIG_Y] + H * ep
    q2 = q2_3(t)
    if not (q2 > sy * sy):
        return t, 0.0, 0.0
    mu = mcon[k, K_MU]
    m3 = 3.0 * mu
    qtr = math.sqrt(q2)
    dep = (qtr - sy) * mcon[k, KI3MH]
    kdt = mcon[k, KDDT]
    if kdt > 0.0:
        dep = _rate_root(qtr, m3, sy, H, kdt, mtab[k, CS_Q], dep)
    p = (t[0] + t[1] + t[2]) / 3.0
    c = 1.5 * dep / qtr  # Δε^p = c s^tr
    d0 = c * (t[0] - p)
    d1 = c * (t[1] - p)
    d2 = c * (t[2] - p)
    g3 = 2.0 * c * t[3]  # engineering shears
    g4 = 2.0 * c * t[4]
    g5 = 2.0 * c * t[5]
    hist[o, 0] += d0
    hist[o, 1] += d1
    hist[o, 2] += d2
    hist[o, 3] += g3
    hist[o, 4] += g4
    hist[o, 5] += g5
    hist[o, H3_EQ] = ep + dep
    qn = qtr - m3 * dep
    wv = 0.0
    if kdt > 0.0:
        wv = max(0.0, (qn - (sy + H * dep)) * dep)
    s = (t[0] - 2.0 * mu * d0, t[1] - 2.0 * mu * d1, t[2] - 2.0 * mu * d2, t[3] - mu * g3,
         t[4] - mu * g4, t[5] - mu * g5)
    return s, qn * dep, wv


@nb.njit(cache=True, inline="always", error_model="numpy")
def foam_yields(t, hist, o, mtab, k):
    """Whether a component of the trial stress t (6-tuple) of point row o is beyond its
    flow stress (σ_c, and through the thickness the densified one), or the point is (or comes)
    below full compaction (its compaction pressure to update)."""
    if hist[o, H3_PS] != 0.0:
        return True
    Y0 = mtab[k, Y]
    Y2 = Y0
    if t[2] < 0.0 and -hist[o, CRUSH] > mtab[k, EPS_D]:
        Y2 = Y0 + mtab[k, H_T] * (-hist[o, CRUSH] - mtab[k, EPS_D])
    if (abs(t[0]) > Y0 or abs(t[1]) > Y0 or abs(t[2]) > Y2 or abs(t[3]) > Y0
            or abs(t[4]) > Y0 or abs(t[5]) > Y0):
        return True
    return log_volume3(t[0], t[1], t[2], hist, o, mtab, k) < mtab[k, LNJ_F]


@nb.njit(cache=True, inline="always", error_model="numpy")
def log_volume3(s11, s22, s33, hist, o, mtab, k):
    """ln J of point row o from its skeleton stress and plastic strains (module docstring)."""
    return (s11 + s22 + s33) * mtab[k, I3K] + hist[o, 0] + hist[o, 1] + hist[o, 2]


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction3(hist, o, mtab, k):
    """(p_s, U_s) of a foam point row o: its compaction pressure and the energy that stores per
    unit initial volume (:func:`.constitutive.foam_overstress.compaction_energy`)."""
    p = hist[o, H3_PS]
    return p, compaction_energy(mtab[k, E], mtab[k, LNJ_F], p)


@nb.njit(cache=True, error_model="numpy")
def foam_return3(t, hist, o, mtab, mcon, k):
    """The foam's implicit over-stress return of the trial stress t (6-tuple, the total stress
    σ = σ_skeleton − p_s I) of point row o (module docstring), its history updated in place:
    (σ (6-tuple), w_p, w_v) per unit volume. The skeleton's trial stress is t + p_s^n; it flows,
    and p_s^{n+1} of the state's ln J (which the return leaves unchanged) is subtracted and
    stored; the plastic work is the skeleton's."""
    if not foam_yields(t, hist, o, mtab, k):
        return t, 0.0, 0.0
    Y0 = mtab[k, Y]
    epsD = mtab[k, EPS_D]
    H = mtab[k, H_T]
    ps0 = hist[o, H3_PS]
    t0, t1, t2 = t[0] + ps0, t[1] + ps0, t[2] + ps0
    lnj = log_volume3(t0, t1, t2, hist, o, mtab, k)
    lam = mcon[k, K_LAM]
    mu = mcon[k, K_MU]
    kd = mcon[k, KD]
    ik = mcon[k, IKN]
    ikH = mcon[k, IKNH]
    e0 = hist[o, 0]
    e1 = hist[o, 1]
    e2 = hist[o, 2]
    p0 = 0.0
    p1 = 0.0
    p2 = 0.0
    for it in range(60):
        q0 = _flow(t0 - lam * (p1 + p2), e0, ik, ikH, Y0, epsD, H, False)
        q1 = _flow(t1 - lam * (q0 + p2), e1, ik, ikH, Y0, epsD, H, False)
        q2 = _flow(t2 - lam * (q0 + q1), e2, ik, ikH, Y0, epsD, H, True)
        ch = abs(q0 - p0) + abs(q1 - p1) + abs(q2 - p2)
        p0 = q0
        p1 = q1
        p2 = q2
        if ch <= 1e-15 + 1e-13 * (abs(p0) + abs(p1) + abs(p2)):
            break
    iks = mcon[k, IKS]
    g3 = _flow(t[3], hist[o, 3], iks, iks, Y0, epsD, H, False)
    g4 = _flow(t[4], hist[o, 4], iks, iks, Y0, epsD, H, False)
    g5 = _flow(t[5], hist[o, 5], iks, iks, Y0, epsD, H, False)
    ptr = p0 + p1 + p2
    s = (t0 - lam * ptr - 2.0 * mu * p0, t1 - lam * ptr - 2.0 * mu * p1,
         t2 - lam * ptr - 2.0 * mu * p2, t[3] - mu * g3, t[4] - mu * g4, t[5] - mu * g5)
    hist[o, 0] = e0 + p0
    hist[o, 1] = e1 + p1
    hist[o, 2] = e2 + p2
    hist[o, 3] += g3
    hist[o, 4] += g4
    hist[o, 5] += g5
    wp = s[0] * p0 + s[1] * p1 + s[2] * p2 + s[3] * g3 + s[4] * g4 + s[5] * g5
    wv = kd * (p0 * p0 + p1 * p1 + p2 * p2 + g3 * g3 + g4 * g4 + g5 * g5)
    if lnj < mtab[k, LNJ_F] or ps0 != 0.0:
        ps = compaction_pressure(mtab[k, E], mcon[k, IJF], lnj)
        hist[o, H3_PS] = ps
        s = (s[0] - ps, s[1] - ps, s[2] - ps, s[3], s[4], s[5])
    return s, wp, wv


@nb.njit(cache=True, error_model="numpy")
def law_return3(T, o, hist, law, mtab, mcon, k):
    """Row o's trial stress through its law, in place: (w_p, w_v) per unit volume."""
    t = (T[o, 0], T[o, 1], T[o, 2], T[o, 3], T[o, 4], T[o, 5])
    if law == J2:
        s, wp, wv = j2_return3(t, hist, o, mtab, mcon, k)
    elif law == FOAM:
        s, wp, wv = foam_return3(t, hist, o, mtab, mcon, k)
    else:
        return 0.0, 0.0
    for c in range(6):
        T[o, c] = s[c]
    return wp, wv


@nb.njit(cache=True, error_model="numpy")
def hex_returns(T, j, stride, vrow, hist, sig, h, law, mtab, mcon, k):
    """The eight points of hex h through the law, T the element loop's block table of trial
    stresses and mid-step volumes (hex j of the block, row r at r stride + j; point g's stress in
    rows 6g …, its volume in row vrow + g): the returned stresses into sig rows 8h … and back
    into T; the plastic (w_p − w_v) and viscous (w_v) dissipation over their mid-step volumes,
    in point order. Only the points outside the yield surface go through the return (an
    elastic point costs its check and adds nothing)."""
    dp = 0.0
    dv = 0.0
    sy0 = mtab[k, SIG_Y]
    Hk = mtab[k, H_ISO]
    for g in range(8):
        o = 8 * h + g
        r = 6 * g * stride + j
        t = (T[r], T[r + stride], T[r + 2 * stride], T[r + 3 * stride], T[r + 4 * stride],
             T[r + 5 * stride])
        if law == J2:
            sy = sy0 + Hk * hist[o, H3_EQ]
            plastic = q2_3(t) > sy * sy
        else:
            plastic = law == FOAM and foam_yields(t, hist, o, mtab, k)
        if plastic:
            if law == J2:
                t, wp, wv = j2_return3(t, hist, o, mtab, mcon, k)
            else:
                t, wp, wv = foam_return3(t, hist, o, mtab, mcon, k)
            vol = T[(vrow + g) * stride + j]
            dp += (wp - wv) * vol
            dv += wv * vol
            for c in range(6):
                T[r + c * stride] = t[c]
        for c in range(6):
            sig[o, c] = t[c]
    return dp, dv


@nb.njit(cache=True, error_model="numpy")
def law_block(T, OK, sig, hist, mat, law, mtab, mcon, DP, DV, h0, n, stride, vrow):
    """The laws of hexes h0 … h0 + n − 1 (a block of the element loop, T its table: hex.py)
    whose Jacobians are positive: σ^{n+1} into sig (and T), their dissipations into DP, DV (a
    hex with a bad Jacobian keeps σ^n, DP = DV = 0)."""
    for j in range(n):
        h = h0 + j
        dp = 0.0
        dv = 0.0
        if OK[j]:
            k = mat[h]
            dp, dv = hex_returns(T, j, stride, vrow, hist, sig, h, law[k], mtab, mcon, k)
        DP[h] = dp
        DV[h] = dv
