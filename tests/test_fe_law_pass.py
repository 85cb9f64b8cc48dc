"""The 2D element loops' law pass written for speed (issue 25 item 8) gives the bits of the forms
it replaced: the foam return's first Gauss–Seidel sweep written out against the plain loop, and
``constitutive.law_returns`` (one branch per law) against ``law_step`` row by row."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sandslug.fe import constitutive as C
from sandslug.fe import materials as M
from sandslug.fe.constitutive import foam_overstress as F
from sandslug.fe.constitutive.layout import H_EPS, K_LAM


@nb.njit(error_model="numpy")
def _sweeps_as_a_loop(t11, t22, t33, e1, e2, e3, lam, ik, ikH, Y0, epsD, H):
    """The foam's Gauss–Seidel sweeps as they were written before the first was peeled."""
    p1 = 0.0
    p2 = 0.0
    p3 = 0.0
    for it in range(60):
        q1 = F._flow(t11 - lam * (p2 + p3), e1, ik, ikH, Y0, epsD, H, False)
        q2 = F._flow(t22 - lam * (q1 + p3), e2, ik, ikH, Y0, epsD, H, True)
        q3 = F._flow(t33 - lam * (q1 + q2), e3, ik, ikH, Y0, epsD, H, False)
        ch = abs(q1 - p1) + abs(q2 - p2) + abs(q3 - p3)
        p1 = q1
        p2 = q2
        p3 = q3
        if ch <= 1e-15 + 1e-13 * (abs(p1) + abs(p2) + abs(p3)):
            break
        if q1 == 0.0 and q3 == 0.0 and abs(t11 - lam * q2) <= Y0:
            break
    return p1, p2, p3


@nb.njit(error_model="numpy")
def _flow_rows(T, mtab, mcon, hist, k):
    for r in range(T.shape[0]):
        F.flow(T[r, 0], T[r, 1], T[r, 2], T[r, 3], mtab, mcon, k, hist, r)


@nb.njit(error_model="numpy")
def _law_step_rows(T, A, hist, mat, law, mtab, mcon):
    dpl = 0.0
    dvi = 0.0
    for r in range(T.shape[0] // 4):
        k = mat[r]
        lk = law[k]
        o = 4 * r
        if lk != C.ELASTIC:
            T[o], T[o + 1], T[o + 2], T[o + 3], dpl, dvi = C.law_step(
                lk, T[o], T[o + 1], T[o + 2], T[o + 3], mtab, mcon, k, hist, r, A[r], dpl, dvi)
    return dpl, dvi


def _trial_stresses(rng, n, scale):
    T = rng.normal(0.0, scale, (n, 4))
    T[rng.random((n, 4)) < 0.1] = 0.0  # zeros (and below -0.0) where a component is unloaded
    T[rng.random((n, 4)) < 0.05] = -0.0
    return T


def _foam_table(H_t, dt=1e-8):
    foam = M.foam(770.0, 2e10, 0.25, 3.9e7, 0.8, H_t, 400.0, hardening="plastic")
    steel = M.elastic(8000.0, 2.1e11, 0.3)
    j2 = M.j2(7850.0, 2e11, 0.3, 3e8, 1e9)
    mtab = M.table([steel, foam, j2])
    mcon, law = C.constants(mtab, dt)
    return mtab, mcon, law


def test_the_peeled_first_sweep_gives_the_loops_bits():
    rng = np.random.default_rng(25)
    for H_t in (2.2e9, 0.0, math.inf):  # hardening, none, lock-up
        mtab, mcon, _ = _foam_table(H_t)
        k = 1
        args = (mcon[k, K_LAM], mcon[k, F.IKN], mcon[k, F.IKNH], mtab[k, F.Y], mtab[k, F.EPS_D],
                mtab[k, F.H_T])
        T = _trial_stresses(rng, 4000, 2e8)
        ep = rng.uniform(-2.0, 0.2, (4000, 3))
        ep[rng.random(4000) < 0.2, 1] = -mtab[k, F.EPS_D]  # at the densification strain
        hist = np.zeros((4000, C.N_HIST))
        hist[:, H_EPS:H_EPS + 3] = ep
        h = hist.copy()
        _flow_rows(T, mtab, mcon, h, k)
        for r in range(0, 4000, 3):
            p = _sweeps_as_a_loop(T[r, 0], T[r, 1], T[r, 2], *ep[r], *args)
            # the plastic strains the return stored (ε^p + Δε^p; ε^p ≠ −0.0 here)
            assert np.array_equal(ep[r] + np.array(p), h[r, H_EPS:H_EPS + 3]), (H_t, r)
        assert (h[:, H_EPS:H_EPS + 3] != ep).any(axis=1).mean() > 0.5  # most rows flowed


def test_law_returns_gives_the_bits_of_law_step_row_by_row():
    rng = np.random.default_rng(8)
    mtab, mcon, law = _foam_table(2.2e9)
    n = 3000
    mat = rng.integers(0, 3, n)
    T = _trial_stresses(rng, n, 3e8).reshape(-1)
    A = rng.uniform(1e-8, 2e-8, n)
    hist = np.zeros((n, C.N_HIST))
    hist[:, H_EPS:H_EPS + 4] = rng.uniform(-1.0, 0.1, (n, 4))
    hist[(rng.random(n) < 0.1) & (mat == C.FOAM), F.H_PS] = 1e6  # below full compaction
    T1, h1 = T.copy(), hist.copy()
    d1 = C.law_returns(T1, A, h1, mat, law, mtab, mcon, 1)
    T2, h2 = T.copy(), hist.copy()
    d2 = _law_step_rows(T2, A, h2, mat, law, mtab, mcon)
    assert np.array_equal(T1, T2) and np.array_equal(h1, h2)
    assert d1 == d2 and d1[0] > 0.0
    assert not np.array_equal(T1, T) and not np.array_equal(h1, hist)
