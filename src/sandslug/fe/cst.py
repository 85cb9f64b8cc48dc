"""The constant-strain triangle (CST) in plane strain: geometry, kinematics, rotation, forces.

The CST element type of the registry :mod:`sandslug.fe.elements`: its element loop
(:func:`cst_elements`), internal forces, elastic energy and critical dt, built from small inline
numba pieces (the quadrilateral's loop uses some of them too); each keeps the floating-point
operation order of the fused loop it came from. Nodes of a triangle are counter-clockwise (``mesh.py``); b_a, c_a are the usual CST
shape-function derivatives times 2A.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from . import constitutive as C
from .constitutive.elastic import p_wave_speed, predictor
from .constitutive.layout import E, K_LAM, K_MU, KIND, NU, RHO


@nb.njit(cache=True, inline="always")
def element_nodes(x, tri, e):
    """Node indices and coordinates of triangle e on configuration x."""
    n1 = tri[e, 0]
    n2 = tri[e, 1]
    n3 = tri[e, 2]
    return n1, n2, n3, x[n1, 0], x[n1, 1], x[n2, 0], x[n2, 1], x[n3, 0], x[n3, 1]


@nb.njit(cache=True, inline="always")
def area2(x1, y1, x2, y2, x3, y3):
    """Twice the signed area of a triangle (> 0: counter-clockwise)."""
    return (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1)


@nb.njit(cache=True, inline="always")
def spin_rotation(dt, L12, L21):
    """(cos², sin², cos sin) of R = (I − dt W/2)^{−1}(I + dt W/2), W_12 = (L12 − L21)/2: the
    Hughes–Winget rotation of the step (one per element: a quad's four points share it)."""
    aw = 0.25 * dt * (L12 - L21)
    den = 1.0 / (1.0 + aw * aw)
    cs = (1.0 - aw * aw) * den
    sn = 2.0 * aw * den
    return cs * cs, sn * sn, cs * sn


@nb.njit(cache=True, inline="always")
def rotate(s11, s22, s12, cc, ss, csn):
    """The in-plane stress rotated by the :func:`spin_rotation` (cc, ss, csn); σ_33 unchanged."""
    r11 = cc * s11 + 2.0 * csn * s12 + ss * s22
    r22 = ss * s11 - 2.0 * csn * s12 + cc * s22
    r12 = -csn * s11 + (cc - ss) * s12 + csn * s22
    return r11, r22, r12


@nb.njit(cache=True, inline="always", error_model="numpy")
def energy_density(s1, s2, s3, s6, E_, nu):
    """2 × the stored energy per unit volume, σ:L:σ (isotropic compliance, Eq. 3.11)."""
    w = (s1 * s1 + s2 * s2 + s3 * s3 - 2.0 * nu * (s1 * s2 + s2 * s3 + s1 * s3)) / E_
    w += 2.0 * (1.0 + nu) * s6 * s6 / E_
    return w


@nb.njit(cache=True, inline="always")
def scatter_f_int(f_int, n1, n2, n3, x1, y1, x2, y2, x3, y3, t11, t22, t12):
    """f_int += A B^T σ of a CST: f_a = ½ (σ11 b_a + σ12 c_a, σ12 b_a + σ22 c_a)."""
    b1 = y2 - y3
    b2 = y3 - y1
    b3 = y1 - y2
    c1 = x3 - x2
    c2 = x1 - x3
    c3 = x2 - x1
    f_int[n1, 0] += 0.5 * (t11 * b1 + t12 * c1)
    f_int[n1, 1] += 0.5 * (t12 * b1 + t22 * c1)
    f_int[n2, 0] += 0.5 * (t11 * b2 + t12 * c2)
    f_int[n2, 1] += 0.5 * (t12 * b2 + t22 * c2)
    f_int[n3, 0] += 0.5 * (t11 * b3 + t12 * c3)
    f_int[n3, 1] += 0.5 * (t12 * b3 + t22 * c3)


# --------------------------------------------------------------------------------------------
# the element type's loops
# --------------------------------------------------------------------------------------------


class ElementScratch(NamedTuple):
    """An element loop's work arrays, flat and per element (allocated once per kernel call:
    :func:`cst_scratch`, ``quad.quad_scratch``). Per element of ``nodes`` nodes and ``points``
    stress rows: ``X`` (4 nodes) the nodes' x_1 …, y_1 … of x^{n+1}, then v_x …, v_y … of
    v^{n+1/2}; ``T`` (4 points) each row's σ11, σ22, σ33, σ12 (row r at 4r); ``A`` (points) each
    row's mid-step area; ``ok`` (1) whether its Jacobians are all positive; ``FQ`` (2 nodes) its
    nodal forces f_x1 …, f_y1 … (the CST: f_x1, f_y1, f_x2, … in the order they are added);
    ``lam``, ``mu`` (1) its Lamé constants."""

    X: np.ndarray
    T: np.ndarray
    A: np.ndarray
    ok: np.ndarray
    FQ: np.ndarray
    lam: np.ndarray
    mu: np.ndarray


@nb.njit(cache=True)
def element_scratch(mat, mcon, nodes, points):
    """The :class:`ElementScratch` of elements with material ids ``mat`` (λ, μ from ``mcon``)."""
    n = mat.shape[0]
    lam = np.empty(n)
    mu = np.empty(n)
    for e in range(n):
        lam[e] = mcon[mat[e], K_LAM]
        mu[e] = mcon[mat[e], K_MU]
    return ElementScratch(np.empty(4 * nodes * n), np.empty(4 * points * n),
                          np.empty(points * n), np.empty(n, dtype=np.bool_),
                          np.empty(2 * nodes * n), lam, mu)


@nb.njit(cache=True)
def cst_scratch(mat, mcon):
    """The CST loop's :class:`ElementScratch` (3 nodes, 1 stress row per triangle)."""
    return element_scratch(mat, mcon, 3, 1)


@nb.njit(cache=True)
def gather_elements(x, v, conn, X):
    """X (:class:`ElementScratch`, 4 rows of the element's k nodes each: x_1, x_2, v_1, v_2)
    from the nodes' x and v; k = conn.shape[1] (3: the CST's, 4: the quad's)."""
    k = conn.shape[1]
    for e in range(conn.shape[0]):
        o = 4 * k * e
        for i in range(k):
            n = conn[e, i]
            X[o + i] = x[n, 0]
            X[o + k + i] = x[n, 1]
            X[o + 2 * k + i] = v[n, 0]
            X[o + 3 * k + i] = v[n, 1]


@nb.njit(cache=True, error_model="numpy")
def tri_trial_stresses(X, s, T, A, ok, lam, mu, dt):
    """Every triangle's trial stress into T (4 per triangle): the velocity gradient on the
    mid-step configuration x^{n+1/2} = x^{n+1} − (dt/2) v^{n+1/2}, σ^n (``s``: flat) rotated by
    the Hughes–Winget increment, plus the elastic predictor (Eq. 3.10 with ε̇^p = 0; every law's
    elasticity is isotropic; plane strain dε_33 = 0: ``elastic.predictor``'s arithmetic); its
    area at the step's mid-point ¼(2A^{n+1/2} + 2A^{n+1}) into A; whether both areas are
    positive into ok. Written without branches or calls over flat arrays, so that the loop runs
    several triangles at once in SIMD lanes (the LLVM options ``quad.py`` sets)."""
    half = 0.5 * dt
    for e in range(ok.shape[0]):
        o = 12 * e
        x1 = X[o]
        x2 = X[o + 1]
        x3 = X[o + 2]
        y1 = X[o + 3]
        y2 = X[o + 4]
        y3 = X[o + 5]
        v1x = X[o + 6]
        v2x = X[o + 7]
        v3x = X[o + 8]
        v1y = X[o + 9]
        v2y = X[o + 10]
        v3y = X[o + 11]
        # mid-step configuration x^{n+1/2}
        mx1 = x1 - half * v1x
        my1 = y1 - half * v1y
        mx2 = x2 - half * v2x
        my2 = y2 - half * v2y
        mx3 = x3 - half * v3x
        my3 = y3 - half * v3y
        b1 = my2 - my3
        b2 = my3 - my1
        b3 = my1 - my2
        c1 = mx3 - mx2
        c2 = mx1 - mx3
        c3 = mx2 - mx1
        a2m = (mx2 - mx1) * (my3 - my1) - (mx3 - mx1) * (my2 - my1)  # 2A at mid-step
        inv = 1.0 / a2m
        L11 = (v1x * b1 + v2x * b2 + v3x * b3) * inv
        L12 = (v1x * c1 + v2x * c2 + v3x * c3) * inv
        L21 = (v1y * b1 + v2y * b2 + v3y * b3) * inv
        L22 = (v1y * c1 + v2y * c2 + v3y * c3) * inv
        d11 = L11 * dt
        d22 = L22 * dt
        g12 = (L12 + L21) * dt  # engineering shear increment 2 D_12 dt
        cc, ss, csn = spin_rotation(dt, L12, L21)
        q = 4 * e
        r11, r22, r12 = rotate(s[q], s[q + 1], s[q + 3], cc, ss, csn)
        T[q], T[q + 1], T[q + 2], T[q + 3] = predictor(r11, r22, s[q + 2], r12, d11, d22, g12,
                                                       lam[e], mu[e])
        # new configuration x^{n+1}
        a2 = area2(x1, y1, x2, y2, x3, y3)
        A[e] = 0.25 * (a2 + a2m)
        ok[e] = (a2m > 0.0) & (a2 > 0.0)


@nb.njit(cache=True, error_model="numpy")
def tri_nodal_forces(X, T, s, FQ):
    """Each triangle's nodal forces A B^T σ on x^{n+1} from its stress T into FQ (6 per
    triangle: f_a = ½ (σ11 b_a + σ12 c_a, σ12 b_a + σ22 c_a), a = 1, 2, 3), and T into σ (``s``:
    flat). Branch-free over flat arrays, as :func:`tri_trial_stresses`."""
    for e in range(FQ.shape[0] // 6):
        o = 12 * e
        x1 = X[o]
        x2 = X[o + 1]
        x3 = X[o + 2]
        y1 = X[o + 3]
        y2 = X[o + 4]
        y3 = X[o + 5]
        q = 4 * e
        t11 = T[q]
        t22 = T[q + 1]
        t12 = T[q + 3]
        b1 = y2 - y3
        b2 = y3 - y1
        b3 = y1 - y2
        c1 = x3 - x2
        c2 = x1 - x3
        c3 = x2 - x1
        f = 6 * e
        FQ[f] = 0.5 * (t11 * b1 + t12 * c1)
        FQ[f + 1] = 0.5 * (t12 * b1 + t22 * c1)
        FQ[f + 2] = 0.5 * (t11 * b2 + t12 * c2)
        FQ[f + 3] = 0.5 * (t12 * b2 + t22 * c2)
        FQ[f + 4] = 0.5 * (t11 * b3 + t12 * c3)
        FQ[f + 5] = 0.5 * (t12 * b3 + t22 * c3)
        for j in range(4):
            s[q + j] = T[q + j]


@nb.njit(cache=True)
def scatter_tris(f_int, tri, FQ):
    """f_int += each triangle's nodal forces FQ (in the order of the triangles, then of their
    nodes: the order :func:`scatter_f_int` adds them in)."""
    for e in range(tri.shape[0]):
        f = 6 * e
        n1 = tri[e, 0]
        n2 = tri[e, 1]
        n3 = tri[e, 2]
        f_int[n1, 0] += FQ[f]
        f_int[n1, 1] += FQ[f + 1]
        f_int[n2, 0] += FQ[f + 2]
        f_int[n2, 1] += FQ[f + 3]
        f_int[n3, 0] += FQ[f + 4]
        f_int[n3, 1] += FQ[f + 5]


@nb.njit(cache=True, error_model="numpy")
def cst_energy_n(x, v, dt, tri, mat, law, mtab, sig, hist, area0):
    """The elastic energy of σ^n on x^n = x^{n+1} − dt v^{n+1/2} (for the balance at t_n),
    before σ is updated: of each element ½ σ:L:σ A, of a fully compacted foam element its
    skeleton's σ + p_s I and the compaction pressure's own U_s A_0 (``constitutive.compaction``)."""
    eel = 0.0
    for e in range(tri.shape[0]):
        n1 = tri[e, 0]
        n2 = tri[e, 1]
        n3 = tri[e, 2]
        v1x = v[n1, 0]
        v1y = v[n1, 1]
        v2x = v[n2, 0]
        v2y = v[n2, 1]
        v3x = v[n3, 0]
        v3y = v[n3, 1]
        x1 = x[n1, 0]
        y1 = x[n1, 1]
        x2 = x[n2, 0]
        y2 = x[n2, 1]
        x3 = x[n3, 0]
        y3 = x[n3, 1]
        s11 = sig[e, 0]
        s22 = sig[e, 1]
        s33 = sig[e, 2]
        s12 = sig[e, 3]
        k = mat[e]
        an = 0.5 * ((x2 - dt * v2x - x1 + dt * v1x) * (y3 - dt * v3y - y1 + dt * v1y)
                    - (x3 - dt * v3x - x1 + dt * v1x) * (y2 - dt * v2y - y1 + dt * v1y))
        ps, us = C.compaction(law[k], mtab, k, hist, e)
        if ps != 0.0:
            eel += (0.5 * energy_density(s11 + ps, s22 + ps, s33 + ps, s12, mtab[k, E],
                                         mtab[k, NU]) * an + us * area0[e])
        else:
            eel += 0.5 * energy_density(s11, s22, s33, s12, mtab[k, E], mtab[k, NU]) * an
    return eel


@nb.njit(cache=True, error_model="numpy")
def cst_elements(fs, fm, mcon, law, scr, dt, last):
    """The CST element loop of one step (``solver.py``'s step 3), after the node update
    (x = x^{n+1}, v = v^{n+1/2}, f_int zeroed): per element the velocity gradient on the
    mid-step configuration, the Hughes–Winget rotation, the elastic predictor, the law's return
    (``constitutive.law_returns``: elastic elements skipped) and f_int^{n+1}. Returns (bad, eel,
    dpl, dvi) as ``quad.quad_elements`` does: the first inverted element (−1: none; then σ and
    the histories are left at t_n), the elastic energy of σ^n on x^n (``last`` only), the
    plastic and the viscous dissipation of the step (added in element order). ``scr``:
    :func:`cst_scratch`'s work arrays.

    In passes over all triangles, as the quad loop (issue 25: the G-III plate 1.1–1.15 × the
    speed of 96b1e78's fused loop, measured side by side; docs/validation_fe.md): the nodes
    gathered; the trial stresses and area checks (in SIMD lanes); the laws' returns; the nodal
    forces on x^{n+1} and σ^{n+1}; their sum into f_int. Each element's arithmetic is that of
    the fused loop it replaces, so the results are bitwise the same."""
    x, v, sig, hist, f_int = fs.x, fs.v, fs.sig, fs.hist, fs.f_int
    tri, mat, mtab = fm.tri, fm.mat, fm.mtab
    ne = tri.shape[0]
    eel = cst_energy_n(x, v, dt, tri, mat, law, mtab, sig, hist, fs.area0) if last else 0.0
    s = sig.reshape(sig.size)
    gather_elements(x, v, tri, scr.X)
    tri_trial_stresses(scr.X, s, scr.T, scr.A, scr.ok, scr.lam, scr.mu, dt)
    for e in range(ne):
        if not scr.ok[e]:
            return e, eel, 0.0, 0.0
    dpl, dvi = C.law_returns(scr.T, scr.A, hist, mat, law, mtab, mcon, 1)
    tri_nodal_forces(scr.X, scr.T, s, scr.FQ)
    scatter_tris(f_int, tri, scr.FQ)
    return -1, eel, dpl, dvi


@nb.njit(cache=True)
def cst_internal_forces(x, tri, sig, f_int):
    """f_int = Σ_e A_e B_e^T σ_e on configuration x (zeroed first)."""
    f_int[:, :] = 0.0
    for e in range(tri.shape[0]):
        n1, n2, n3, x1, y1, x2, y2, x3, y3 = element_nodes(x, tri, e)
        t11 = sig[e, 0]
        t22 = sig[e, 1]
        t12 = sig[e, 3]
        scatter_f_int(f_int, n1, n2, n3, x1, y1, x2, y2, x3, y3, t11, t22, t12)


@nb.njit(cache=True, error_model="numpy")
def cst_elastic_energy(x, tri, mat, mtab, sig, hist, area0):
    """Σ_e A_e ½ σ:L:σ (isotropic compliance, Eq. 3.11), on the current configuration; of a
    fully compacted foam element, ½ σ_s:L:σ_s A + U_s A_0 (``constitutive.compaction``)."""
    tot = 0.0
    for e in range(tri.shape[0]):
        n1 = tri[e, 0]
        n2 = tri[e, 1]
        n3 = tri[e, 2]
        a = 0.5 * ((x[n2, 0] - x[n1, 0]) * (x[n3, 1] - x[n1, 1])
                   - (x[n3, 0] - x[n1, 0]) * (x[n2, 1] - x[n1, 1]))
        k = mat[e]
        ps, us = C.compaction(int(mtab[k, KIND]), mtab, k, hist, e)
        w = energy_density(sig[e, 0] + ps, sig[e, 1] + ps, sig[e, 2] + ps, sig[e, 3], mtab[k, E],
                           mtab[k, NU])
        tot += 0.5 * w * a + us * area0[e]
    return tot


@nb.njit(cache=True)
def cst_critical_dt(x, tri, mat, mtab, area0, foam_strain):
    """min over elements of h_e / c_p,e with h_e = 2A/longest edge on ``x``, the density ρ_0 A_0/A;
    elements of a law that crushes (the foam) are taken compressed uniaxially by ``foam_strain``
    if that is smaller, and a foam element beyond its full compaction (J = A/A_0 < J_f) adds
    its compaction pressure's tangent E_c/J to the constrained modulus."""
    best = 1e300
    for e in range(tri.shape[0]):
        n1, n2, n3, x1, y1, x2, y2, x3, y3 = element_nodes(x, tri, e)
        a2 = area2(x1, y1, x2, y2, x3, y3)
        l1 = (x2 - x1) ** 2 + (y2 - y1) ** 2
        l2 = (x3 - x2) ** 2 + (y3 - y2) ** 2
        l3 = (x1 - x3) ** 2 + (y1 - y3) ** 2
        lmax = math.sqrt(max(l1, max(l2, l3)))
        if a2 <= 0.0:
            return 0.0
        h = a2 / lmax
        k = mat[e]
        E_ = mtab[k, E]
        nu = mtab[k, NU]
        rho = mtab[k, RHO] * area0[e] / (0.5 * a2)
        cp = p_wave_speed(E_, nu, rho)
        lk = int(mtab[k, KIND])
        if C.crushes(lk):
            # a fully compacted foam: its compaction pressure stiffens it (E_c/J more)
            extra = C.compaction_tangent(lk, mtab, k, 0.5 * a2 / area0[e])
            if extra > 0.0:
                cp = math.sqrt(cp * cp + extra / rho)
        dte = h / cp
        if C.crushes(lk) and foam_strain > 0.0:
            # thickness × (1 − ε), density / (1 − ε): dt × √(1 − ε)
            dte *= math.sqrt(1.0 - foam_strain)
        if dte < best:
            best = dte
    return best
