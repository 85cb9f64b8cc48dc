"""The constant-strain triangle (CST) in plane strain: geometry, kinematics, rotation, forces.

The CST element type of the registry :mod:`sandslug.fe.elements`: its element loop
(:func:`cst_elements`), internal forces, elastic energy and critical dt, built from small inline
numba pieces (the quadrilateral's loop uses some of them too); each keeps the floating-point
operation order of the fused loop it came from. Nodes of a triangle are counter-clockwise (``mesh.py``); b_a, c_a are the usual CST
shape-function derivatives times 2A.
"""

from __future__ import annotations

import math

import numba as nb

from . import constitutive as C
from .constitutive.elastic import p_wave_speed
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


@nb.njit(cache=True, error_model="numpy")
def cst_elements(fs, fm, mcon, law, scr, dt, last):
    """The CST element loop of one step (``solver.py``'s step 3), after the node update
    (x = x^{n+1}, v = v^{n+1/2}, f_int zeroed): per element the velocity gradient on the
    mid-step configuration, the Hughes–Winget rotation, the elastic predictor, the law's return
    (the registry's ``yields``/``flow``, elastic elements skipped) and f_int^{n+1}. Returns (bad,
    eel, dpl, dvi) as ``quad.quad_elements`` does: the first inverted element (−1: none), the
    elastic energy of σ^n on x^n (``last`` only), the plastic and the viscous dissipation of the
    step (``scr``: unused).

    Written out as one fused loop, as it was before the redesign (96b1e78): the same arithmetic
    through small inline helpers (the element gather, velocity gradient, rotation, predictor)
    and a law return with several exits ran the G-III plate 1.3 × slower (issue 25; measured
    with ``benchmarks/compare_commits.py``)."""
    x, v, sig, hist, f_int = fs.x, fs.v, fs.sig, fs.hist, fs.f_int
    tri, mat, mtab = fm.tri, fm.mat, fm.mtab
    half = 0.5 * dt
    eel = 0.0
    dpl = 0.0
    dvi = 0.0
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
        if not (a2m > 0.0):
            return e, eel, dpl, dvi
        inv = 1.0 / a2m
        L11 = (v1x * b1 + v2x * b2 + v3x * b3) * inv
        L12 = (v1x * c1 + v2x * c2 + v3x * c3) * inv
        L21 = (v1y * b1 + v2y * b2 + v3y * b3) * inv
        L22 = (v1y * c1 + v2y * c2 + v3y * c3) * inv
        d11 = L11 * dt
        d22 = L22 * dt
        g12 = (L12 + L21) * dt  # engineering shear increment 2 D_12 dt
        # Hughes–Winget rotation: W_12 = (L12 − L21)/2, a = dt W_12/2
        aw = 0.25 * dt * (L12 - L21)
        den = 1.0 / (1.0 + aw * aw)
        cs = (1.0 - aw * aw) * den
        sn = 2.0 * aw * den
        s11 = sig[e, 0]
        s22 = sig[e, 1]
        s33 = sig[e, 2]
        s12 = sig[e, 3]
        cc = cs * cs
        ss = sn * sn
        csn = cs * sn
        r11 = cc * s11 + 2.0 * csn * s12 + ss * s22
        r22 = ss * s11 - 2.0 * csn * s12 + cc * s22
        r12 = -csn * s11 + (cc - ss) * s12 + csn * s22
        k = mat[e]
        lam = mcon[k, K_LAM]
        mu = mcon[k, K_MU]
        if last:
            # elastic energy of σ^n on x^n (for the balance at t_n)
            an = 0.5 * ((x2 - dt * v2x - x1 + dt * v1x) * (y3 - dt * v3y - y1 + dt * v1y)
                        - (x3 - dt * v3x - x1 + dt * v1x) * (y2 - dt * v2y - y1 + dt * v1y))
            eel += 0.5 * energy_density(s11, s22, s33, s12, mtab[k, E], mtab[k, NU]) * an
        tr = d11 + d22
        # the elastic predictor (Eq. 3.10 with ε̇^p = 0; every law's elasticity is isotropic),
        # plane strain dε_33 = 0 (elastic.predictor's arithmetic)
        t11 = r11 + lam * tr + 2.0 * mu * d11
        t22 = r22 + lam * tr + 2.0 * mu * d22
        t33 = s33 + lam * tr
        t12 = r12 + mu * g12
        # new configuration x^{n+1}
        a2 = (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1)
        if not (a2 > 0.0):
            return e, eel, dpl, dvi
        lk = law[k]
        if lk != C.ELASTIC and C.yields(lk, t11, t22, t33, t12, mtab, k, hist, e):
            # the law's return; A at the step's mid-point
            t11, t22, t33, t12, wp, wv, flowed = C.flow(lk, t11, t22, t33, t12, mtab, mcon, k,
                                                        hist, e)
            if flowed:
                vol = 0.25 * (a2 + a2m)
                wp = wp * vol
                wv = wv * vol
                dvi += wv
                dpl += wp - wv
        sig[e, 0] = t11
        sig[e, 1] = t22
        sig[e, 2] = t33
        sig[e, 3] = t12
        # internal forces f_int = A B^T σ on x^{n+1}: f_a = ½ (σ11 b_a + σ12 c_a, σ12 b_a + σ22 c_a)
        scatter_f_int(f_int, n1, n2, n3, x1, y1, x2, y2, x3, y3, t11, t22, t12)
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


@nb.njit(cache=True)
def cst_elastic_energy(x, tri, mat, mtab, sig):
    """Σ_e A_e ½ σ:L:σ (isotropic compliance, Eq. 3.11), on the current configuration."""
    tot = 0.0
    for e in range(tri.shape[0]):
        n1 = tri[e, 0]
        n2 = tri[e, 1]
        n3 = tri[e, 2]
        a = 0.5 * ((x[n2, 0] - x[n1, 0]) * (x[n3, 1] - x[n1, 1])
                   - (x[n3, 0] - x[n1, 0]) * (x[n2, 1] - x[n1, 1]))
        k = mat[e]
        w = energy_density(sig[e, 0], sig[e, 1], sig[e, 2], sig[e, 3], mtab[k, E], mtab[k, NU])
        tot += 0.5 * w * a
    return tot


@nb.njit(cache=True)
def cst_critical_dt(x, tri, mat, mtab, area0, foam_strain):
    """min over elements of h_e / c_p,e with h_e = 2A/longest edge on ``x``, the density ρ_0 A_0/A;
    elements of a law that crushes (the foam) are taken compressed uniaxially by ``foam_strain``
    if that is smaller."""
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
        dte = h / cp
        if C.crushes(int(mtab[k, KIND])) and foam_strain > 0.0:
            # thickness × (1 − ε), density / (1 − ε): dt × √(1 − ε)
            dte *= math.sqrt(1.0 - foam_strain)
        if dte < best:
            best = dte
    return best
