"""The 4-node quadrilateral with selective (B-bar) integration, plane strain: the element loop.

Bilinear shape functions N_I = ¼(1 + ξ_I ξ)(1 + η_I η), nodes counter-clockwise,
(ξ_I, η_I) = (−1, −1), (1, −1), (1, 1), (−1, 1); four Gauss points (±1/√3, ±1/√3), weight 1,
point g next to node g, stored as row 4q + g of the per-point arrays (sig, hist, area0).

**The B-bar split** (Hughes 1980, Int. J. Numer. Meth. Eng. 15, 1413; docs/theory/fe.md, "The
quadrilateral (SRI) element"): at Gauss point g the rate of deformation is

    D̄11 = ½(D11 − D22)^g + ½(D11 + D22)^c,   D̄22 = ½(D22 − D11)^g + ½(D11 + D22)^c,
    2D̄12 = 2D12^c,

the in-plane deviatoric normal part from the point, the dilatation and the shear from the centre
c (ξ = η = 0). The centre's dilatation keeps the element free of volumetric locking (plastic
incompressibility), its shear free of shear locking in bending; the deviatoric normal part at the
four points gives the element its rank (no hourglass modes: three zero-energy modes, the rigid
ones). The power Σ_g A_g σ^g : D̄^g gives the internal forces

    f_I = Σ_g A_g [ ½(σ11 − σ22) b^g_xI + ½(σ11 + σ22) b^c_xI + σ12 b^c_yI,
                    ½(σ22 − σ11) b^g_yI + ½(σ11 + σ22) b^c_yI + σ12 b^c_xI ],

b = ∂N/∂x, A_g = det J_g (× weight 1). The rate form is the CST loop's (solver.py): L at every point
and the centre on the mid-step configuration x − (dt/2) v, each point's stress rotated by the
Hughes–Winget increment of the centre's spin, the isotropic elastic predictor with D̄^g dt, the
element's law at each point (its own history row), the forces on x^{n+1}.

The bilinear map is x(ξ, η) = a0 + a1 ξ + a2 η + a3 ξη (y likewise with b_i, the velocities with
p_i, q_i), so ∂x/∂ξ = a1 + a3 η, ∂x/∂η = a2 + a3 ξ: the pieces below work on these coefficients.
"""

from __future__ import annotations

import math

import llvmlite.binding as llvm
import numba as nb

from . import constitutive as C
from .constitutive.elastic import p_wave_speed, predictor
from .constitutive.layout import E, KIND, NU, RHO
from .cst import (ElementScratch, element_scratch, energy_density, gather_elements, rotate,
                  spin_rotation)

# The quad loop's passes (:func:`trial_stresses`, :func:`nodal_forces`) run four quads at once in
# SIMD lanes only if LLVM's loop vectorizer may check at run time that their flat arrays do not
# overlap: they touch more array segments than its default limits allow (8 memory checks, 16
# SCEV assumptions). Raised here, before any kernel is compiled; vectorizing never reorders a
# floating-point sum without fast-math, so the results are bitwise those of the scalar loop.
for _opt in ("-runtime-memory-check-threshold=256", "-vectorize-memory-check-threshold=256",
             "-vectorize-scev-check-threshold=256"):
    llvm.set_option("sandslug", _opt)

G = 1.0 / math.sqrt(3.0)  # Gauss abscissa
# the Gauss points (ξ_g, η_g), point g next to node g
XI_G = (-G, G, G, -G)
ETA_G = (-G, -G, G, G)


@nb.njit(cache=True, inline="always")
def coefficients(u0, u1, u2, u3):
    """(c1, c2, c3) of u(ξ, η) = c0 + c1 ξ + c2 η + c3 ξη from the nodal values."""
    return (0.25 * (-u0 + u1 + u2 - u3), 0.25 * (-u0 - u1 + u2 + u3),
            0.25 * (u0 - u1 + u2 - u3))


@nb.njit(cache=True, inline="always")
def jacobian(a1, a2, a3, b1, b2, b3, xi, eta):
    """∂x/∂ξ, ∂x/∂η, ∂y/∂ξ, ∂y/∂η and det J at (ξ, η)."""
    xx = a1 + a3 * eta
    xe = a2 + a3 * xi
    yx = b1 + b3 * eta
    ye = b2 + b3 * xi
    return xx, xe, yx, ye, xx * ye - yx * xe


@nb.njit(cache=True, inline="always", error_model="numpy")
def gradient(xx, xe, yx, ye, det, p1, p2, p3, xi, eta):
    """(∂u/∂x, ∂u/∂y) at (ξ, η) of the field with coefficients p (J and det J given)."""
    ux = p1 + p3 * eta
    ue = p2 + p3 * xi
    inv = 1.0 / det
    return (ux * ye - ue * yx) * inv, (ue * xx - ux * xe) * inv


@nb.njit(cache=True, inline="always")
def shape_derivatives(xi, eta):
    """∂N_I/∂ξ and ∂N_I/∂η (I = 0 … 3) at (ξ, η)."""
    return (-0.25 * (1.0 - eta), 0.25 * (1.0 - eta), 0.25 * (1.0 + eta), -0.25 * (1.0 + eta),
            -0.25 * (1.0 - xi), -0.25 * (1.0 + xi), 0.25 * (1.0 + xi), 0.25 * (1.0 - xi))


@nb.njit(cache=True, inline="always")
def point_forces(F, t11, t22, t12, det, xx, xe, yx, ye, xi, eta):
    """F = (fx_0 … fx_3, fy_0 … fy_3, P, Q) plus Gauss point (ξ, η)'s share of the quad's forces
    (module docstring): its deviatoric normal stress ½(σ11 − σ22) on A_g b^g, its dilatation and
    shear into the centre's sums P, Q (J at the point given, det = A_g)."""
    s = 0.5 * (t11 - t22)
    dx0, dx1, dx2, dx3, de0, de1, de2, de3 = shape_derivatives(xi, eta)
    # A_g b_xI = ∂y/∂η ∂N/∂ξ − ∂y/∂ξ ∂N/∂η, A_g b_yI = ∂x/∂ξ ∂N/∂η − ∂x/∂η ∂N/∂ξ
    return (F[0] + s * (ye * dx0 - yx * de0), F[1] + s * (ye * dx1 - yx * de1),
            F[2] + s * (ye * dx2 - yx * de2), F[3] + s * (ye * dx3 - yx * de3),
            F[4] - s * (xx * de0 - xe * dx0), F[5] - s * (xx * de1 - xe * dx1),
            F[6] - s * (xx * de2 - xe * dx2), F[7] - s * (xx * de3 - xe * dx3),
            F[8] + det * 0.5 * (t11 + t22), F[9] + det * t12)


@nb.njit(cache=True, inline="always", error_model="numpy")
def centre_terms(a1, a2, b1, b2, F):
    """The quad's nodal forces (f_x0 … f_x3, f_y0 … f_y3) from the points' sums F of
    :func:`point_forces` (deviatoric fx, fy per node, the dilatation P and shear Q times b^c
    with the coefficients a, b of x^{n+1})."""
    fx0, fx1, fx2, fx3, fy0, fy1, fy2, fy3, P, Q = F
    inv = 1.0 / (a1 * b2 - b1 * a2)
    # b^c at the centre: ∂N/∂ξ = ¼ξ_I, ∂N/∂η = ¼η_I
    bx0 = 0.25 * (-b2 + b1) * inv
    bx1 = 0.25 * (b2 + b1) * inv
    bx2 = 0.25 * (b2 - b1) * inv
    bx3 = 0.25 * (-b2 - b1) * inv
    by0 = 0.25 * (a2 - a1) * inv
    by1 = 0.25 * (-a2 - a1) * inv
    by2 = 0.25 * (-a2 + a1) * inv
    by3 = 0.25 * (a2 + a1) * inv
    return (fx0 + P * bx0 + Q * by0, fx1 + P * bx1 + Q * by1, fx2 + P * bx2 + Q * by2,
            fx3 + P * bx3 + Q * by3, fy0 + P * by0 + Q * bx0, fy1 + P * by1 + Q * bx1,
            fy2 + P * by2 + Q * bx2, fy3 + P * by3 + Q * bx3)


@nb.njit(cache=True, inline="always", error_model="numpy")
def centre_forces(f_int, nodes, a1, a2, b1, b2, F):
    """f_int += :func:`centre_terms` at ``nodes``; returns det J at the centre."""
    n0, n1, n2, n3 = nodes
    f = centre_terms(a1, a2, b1, b2, F)
    f_int[n0, 0] += f[0]
    f_int[n0, 1] += f[4]
    f_int[n1, 0] += f[1]
    f_int[n1, 1] += f[5]
    f_int[n2, 0] += f[2]
    f_int[n2, 1] += f[6]
    f_int[n3, 0] += f[3]
    f_int[n3, 1] += f[7]
    return a1 * b2 - b1 * a2


@nb.njit(cache=True, error_model="numpy")
def quad_forces(f_int, n0, n1, n2, n3, x0, y0, x1, y1, x2, y2, x3, y3, sig, r0):
    """f_int += the SRI forces (module docstring) of the quad with nodes n0 … n3 on (x_I, y_I),
    stresses in rows r0 … r0 + 3 of ``sig``; returns det J at the centre (≤ 0: inverted)."""
    a1, a2, a3 = coefficients(x0, x1, x2, x3)
    b1, b2, b3 = coefficients(y0, y1, y2, y3)
    F = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for g in range(4):
        xi = XI_G[g]
        eta = ETA_G[g]
        xx, xe, yx, ye, det = jacobian(a1, a2, a3, b1, b2, b3, xi, eta)
        F = point_forces(F, sig[r0 + g, 0], sig[r0 + g, 1], sig[r0 + g, 3], det,
                         xx, xe, yx, ye, xi, eta)
    return centre_forces(f_int, (n0, n1, n2, n3), a1, a2, b1, b2, F)


@nb.njit(cache=True, error_model="numpy")
def quad_elastic_energy(x, v, back, quad, mat, mtab, sig, hist, area0):
    """Σ_g A_g ½ σ:L:σ (isotropic compliance, Eq. 3.11) on the configuration x − back · v (back =
    0: on x; back = dt after a node update: on x^n, with no array allocated); of a fully
    compacted foam point, ½ σ_s:L:σ_s A_g + U_s A_0,g (``constitutive.compaction``)."""
    tot = 0.0
    for q in range(quad.shape[0]):
        n0, n1, n2, n3 = quad[q, 0], quad[q, 1], quad[q, 2], quad[q, 3]
        a1, a2, a3 = coefficients(x[n0, 0] - back * v[n0, 0], x[n1, 0] - back * v[n1, 0],
                                  x[n2, 0] - back * v[n2, 0], x[n3, 0] - back * v[n3, 0])
        b1, b2, b3 = coefficients(x[n0, 1] - back * v[n0, 1], x[n1, 1] - back * v[n1, 1],
                                  x[n2, 1] - back * v[n2, 1], x[n3, 1] - back * v[n3, 1])
        k = mat[q]
        for g in range(4):
            r = 4 * q + g
            det = jacobian(a1, a2, a3, b1, b2, b3, XI_G[g], ETA_G[g])[4]
            ps, us = C.compaction(int(mtab[k, KIND]), mtab, k, hist, r)
            if ps != 0.0:
                tot += (0.5 * det * energy_density(sig[r, 0] + ps, sig[r, 1] + ps,
                                                   sig[r, 2] + ps, sig[r, 3], mtab[k, E],
                                                   mtab[k, NU]) + us * area0[r])
            else:
                tot += 0.5 * det * energy_density(sig[r, 0], sig[r, 1], sig[r, 2], sig[r, 3],
                                                  mtab[k, E], mtab[k, NU])
    return tot


# the quad loop's work arrays (cst.ElementScratch; per quad): X (16) x_0 … x_3, y_0 … y_3 of
# x^{n+1}, then v_x, v_y of v^{n+1/2}; T (16) each Gauss point's σ11, σ22, σ33, σ12 (row 4q + g
# at 4(4q + g)); A (4) each point's mid-step area ½(det J^{n+½} + det J^{n+1}); ok (1) whether
# the quad's Jacobians are all positive; FQ (8) its nodal forces f_x0 … f_x3, f_y0 … f_y3; lam,
# mu (1) its Lamé constants
QuadScratch = ElementScratch


@nb.njit(cache=True)
def quad_scratch(mat, mcon):
    """The :class:`QuadScratch` of quads with material ids ``mat`` (λ, μ from ``mcon``)."""
    return element_scratch(mat, mcon, 4, 4)


@nb.njit(cache=True, inline="always", error_model="numpy")
def trial_point(s, o, mid, vel, rate, lam, mu, dt, xi, eta):
    """Gauss point (ξ, η)'s trial stress (module docstring) from its σ^n at s[o … o + 3]:
    (σ11, σ22, σ33, σ12, det J^{n+½}). ``mid`` = (a1, a2, a3, b1, b2, b3): the mid-step
    configuration's coefficients; ``vel`` = (p1, p2, p3, q1, q2, q3): the velocities';
    ``rate`` = (dil, g12, cc, ss, csn): the centre's dilatation rate, shear increment and
    rotation."""
    a1, a2, a3, b1, b2, b3 = mid
    p1, p2, p3, q1, q2, q3 = vel
    dil, g12, cc, ss, csn = rate
    xx, xe, yx, ye, detm = jacobian(a1, a2, a3, b1, b2, b3, xi, eta)
    # ∂v_x/∂x and ∂v_y/∂y at the point (gradient()'s first and second components)
    inv = 1.0 / detm
    l11 = ((p1 + p3 * eta) * ye - (p2 + p3 * xi) * yx) * inv
    l22 = ((q2 + q3 * xi) * xx - (q1 + q3 * eta) * xe) * inv
    dev = 0.5 * (l11 - l22)
    d11 = (dev + dil) * dt
    d22 = (dil - dev) * dt
    r11, r22, r12 = rotate(s[o], s[o + 1], s[o + 3], cc, ss, csn)
    t11, t22, t33, t12 = predictor(r11, r22, s[o + 2], r12, d11, d22, g12, lam, mu)
    return t11, t22, t33, t12, detm


@nb.njit(cache=True, inline="always")
def store_point(T, A, o, r, t11, t22, t33, t12, detm, detn):
    """Point row r's trial stress into T[o … o + 3], its mid-step area ½(detm + detn) into A[r];
    whether both Jacobians are positive."""
    T[o] = t11
    T[o + 1] = t22
    T[o + 2] = t33
    T[o + 3] = t12
    A[r] = 0.5 * (detm + detn)
    return detm > 0.0 and detn > 0.0


@nb.njit(cache=True, error_model="numpy")
def trial_stresses(X, s, T, A, ok, lam, mu, dt):
    """Every Gauss point's trial stress (rotated σ^n plus the elastic predictor, the module
    docstring) into T, its mid-step area into A, each quad's Jacobian check into ok; s: σ^n
    flat (16 Nq). Written without branches or calls over flat arrays: the loop runs four quads
    at once in SIMD lanes (the LLVM options set at the top of this module)."""
    half = 0.5 * dt
    for q in range(ok.shape[0]):
        o = 16 * q
        x0 = X[o]
        x1 = X[o + 1]
        x2 = X[o + 2]
        x3 = X[o + 3]
        y0 = X[o + 4]
        y1 = X[o + 5]
        y2 = X[o + 6]
        y3 = X[o + 7]
        v0x = X[o + 8]
        v1x = X[o + 9]
        v2x = X[o + 10]
        v3x = X[o + 11]
        v0y = X[o + 12]
        v1y = X[o + 13]
        v2y = X[o + 14]
        v3y = X[o + 15]
        # the mid-step configuration x − (dt/2) v and the velocity field's coefficients
        a1, a2, a3 = coefficients(x0 - half * v0x, x1 - half * v1x, x2 - half * v2x,
                                  x3 - half * v3x)
        b1, b2, b3 = coefficients(y0 - half * v0y, y1 - half * v1y, y2 - half * v2y,
                                  y3 - half * v3y)
        p1, p2, p3 = coefficients(v0x, v1x, v2x, v3x)
        q1, q2, q3 = coefficients(v0y, v1y, v2y, v3y)
        # the centre: dilatation, shear and spin
        detc = a1 * b2 - b1 * a2
        L11, L12 = gradient(a1, a2, b1, b2, detc, p1, p2, p3, 0.0, 0.0)
        L21, L22 = gradient(a1, a2, b1, b2, detc, q1, q2, q3, 0.0, 0.0)
        dil = 0.5 * (L11 + L22)
        g12 = (L12 + L21) * dt  # engineering shear increment 2 D_12 dt
        cc, ss, csn = spin_rotation(dt, L12, L21)
        # the new configuration x^{n+1}
        A1, A2, A3 = coefficients(x0, x1, x2, x3)
        B1, B2, B3 = coefficients(y0, y1, y2, y3)
        mid = (a1, a2, a3, b1, b2, b3)
        vel = (p1, p2, p3, q1, q2, q3)
        rate = (dil, g12, cc, ss, csn)
        lk = lam[q]
        mk = mu[q]
        good = detc > 0.0
        # the four points written out: a loop over them here would not run in SIMD lanes
        t11, t22, t33, t12, detm = trial_point(s, o, mid, vel, rate, lk, mk, dt, -G, -G)
        detn = jacobian(A1, A2, A3, B1, B2, B3, -G, -G)[4]
        good &= store_point(T, A, o, 4 * q, t11, t22, t33, t12, detm, detn)
        t11, t22, t33, t12, detm = trial_point(s, o + 4, mid, vel, rate, lk, mk, dt, G, -G)
        detn = jacobian(A1, A2, A3, B1, B2, B3, G, -G)[4]
        good &= store_point(T, A, o + 4, 4 * q + 1, t11, t22, t33, t12, detm, detn)
        t11, t22, t33, t12, detm = trial_point(s, o + 8, mid, vel, rate, lk, mk, dt, G, G)
        detn = jacobian(A1, A2, A3, B1, B2, B3, G, G)[4]
        good &= store_point(T, A, o + 8, 4 * q + 2, t11, t22, t33, t12, detm, detn)
        t11, t22, t33, t12, detm = trial_point(s, o + 12, mid, vel, rate, lk, mk, dt, -G, G)
        detn = jacobian(A1, A2, A3, B1, B2, B3, -G, G)[4]
        good &= store_point(T, A, o + 12, 4 * q + 3, t11, t22, t33, t12, detm, detn)
        ok[q] = good


@nb.njit(cache=True, inline="always")
def point_share(F, T, o, A1, A2, A3, B1, B2, B3, xi, eta):
    """:func:`point_forces` of the point with stress T[o … o + 3] on x^{n+1}."""
    XX, XE, YX, YE, detn = jacobian(A1, A2, A3, B1, B2, B3, xi, eta)
    return point_forces(F, T[o], T[o + 1], T[o + 3], detn, XX, XE, YX, YE, xi, eta)


@nb.njit(cache=True, error_model="numpy")
def nodal_forces(X, T, s, FQ):
    """Each quad's nodal forces on x^{n+1} from its points' stresses T into FQ, and T into σ
    (s: flat, 16 Nq). Branch-free over flat arrays, as :func:`trial_stresses`."""
    for q in range(FQ.shape[0] // 8):
        o = 16 * q
        A1, A2, A3 = coefficients(X[o], X[o + 1], X[o + 2], X[o + 3])
        B1, B2, B3 = coefficients(X[o + 4], X[o + 5], X[o + 6], X[o + 7])
        F = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        F = point_share(F, T, o, A1, A2, A3, B1, B2, B3, -G, -G)
        F = point_share(F, T, o + 4, A1, A2, A3, B1, B2, B3, G, -G)
        F = point_share(F, T, o + 8, A1, A2, A3, B1, B2, B3, G, G)
        F = point_share(F, T, o + 12, A1, A2, A3, B1, B2, B3, -G, G)
        f = centre_terms(A1, A2, B1, B2, F)
        for i in range(8):
            FQ[8 * q + i] = f[i]
        for j in range(16):
            s[o + j] = T[o + j]


@nb.njit(cache=True)
def scatter_quads(f_int, quad, FQ):
    """f_int += each quad's nodal forces FQ (in the order of the quads and their nodes)."""
    for q in range(quad.shape[0]):
        for i in range(4):
            n = quad[q, i]
            f_int[n, 0] += FQ[8 * q + i]
            f_int[n, 1] += FQ[8 * q + 4 + i]


@nb.njit(cache=True, error_model="numpy")
def quad_elements(fs, fm, mcon, law, scr, dt, last):
    """The quad element loop (module docstring) of one step, after the node update (x = x^{n+1},
    v = v^{n+1/2}, f_int zeroed): the stresses and histories of every Gauss point, f_int^{n+1}.
    Returns (bad, eel, dpl, dvi): the first inverted quad (−1: none; then σ and the histories
    are left at t_n), the elastic energy of σ^n on x^n (``last`` only), the plastic and the
    viscous dissipation of the step. ``scr``: :func:`quad_scratch`'s work arrays.

    In passes over all quads, so that the arithmetic runs in SIMD lanes: the nodes gathered; each
    point's trial stress (rotated σ^n and the elastic predictor, on the mid-step configuration)
    and the Jacobian check; the laws' returns (points of laws that are not elastic only); the
    nodal forces on x^{n+1} and σ^{n+1}; their sum into f_int."""
    x, v, sig, hist, f_int = fs.x, fs.v, fs.sig, fs.hist, fs.f_int
    quad, mat, mtab = fm.quad, fm.mat, fm.mtab
    # the elastic energy of σ^n on x^n = x^{n+1} − dt v, before σ is updated
    eel = quad_elastic_energy(x, v, dt, quad, mat, mtab, sig, hist, fs.area0) if last else 0.0
    s = sig.reshape(sig.size)
    gather_elements(x, v, quad, scr.X)
    trial_stresses(scr.X, s, scr.T, scr.A, scr.ok, scr.lam, scr.mu, dt)
    for q in range(quad.shape[0]):
        if not scr.ok[q]:
            return q, eel, 0.0, 0.0
    dpl, dvi = C.law_returns(scr.T, scr.A, hist, mat, law, mtab, mcon, 4)
    nodal_forces(scr.X, scr.T, s, scr.FQ)
    scatter_quads(f_int, quad, scr.FQ)
    return -1, eel, dpl, dvi


@nb.njit(cache=True)
def quad_internal_forces(x, quad, sig, f_int):
    """f_int = the SRI forces of σ on configuration x (zeroed first)."""
    f_int[:, :] = 0.0
    for q in range(quad.shape[0]):
        n0 = quad[q, 0]
        n1 = quad[q, 1]
        n2 = quad[q, 2]
        n3 = quad[q, 3]
        quad_forces(f_int, n0, n1, n2, n3, x[n0, 0], x[n0, 1], x[n1, 0], x[n1, 1],
                    x[n2, 0], x[n2, 1], x[n3, 0], x[n3, 1], sig, 4 * q)


@nb.njit(cache=True)
def point_areas(x, quad, out):
    """A_g = det J_g (weight 1) of every Gauss point on x, into out (4 Nq,)."""
    for q in range(quad.shape[0]):
        a1, a2, a3 = coefficients(x[quad[q, 0], 0], x[quad[q, 1], 0], x[quad[q, 2], 0],
                                  x[quad[q, 3], 0])
        b1, b2, b3 = coefficients(x[quad[q, 0], 1], x[quad[q, 1], 1], x[quad[q, 2], 1],
                                  x[quad[q, 3], 1])
        for g in range(4):
            out[4 * q + g] = jacobian(a1, a2, a3, b1, b2, b3, XI_G[g], ETA_G[g])[4]


# the critical dt's length: h = DT_FACTOR × A / (longest diagonal); docs/theory/fe.md
DT_FACTOR = 0.95


@nb.njit(cache=True)
def quad_critical_dt(x, quad, mat, mtab, area0, foam_strain):
    """min over quads of h/c_p with h = DT_FACTOR A/(longest diagonal) on ``x`` (A: the quad's
    area, Σ_g A_g), the density ρ_0 A_0/A; quads of a law that crushes are taken compressed
    uniaxially by ``foam_strain`` (dt × √(1 − ε)), and beyond full compaction stiffened by
    E_c/J (``cst.cst_critical_dt``)."""
    best = 1e300
    for q in range(quad.shape[0]):
        x0 = x[quad[q, 0], 0]
        y0 = x[quad[q, 0], 1]
        x1 = x[quad[q, 1], 0]
        y1 = x[quad[q, 1], 1]
        x2 = x[quad[q, 2], 0]
        y2 = x[quad[q, 2], 1]
        x3 = x[quad[q, 3], 0]
        y3 = x[quad[q, 3], 1]
        a = 0.5 * ((x2 - x0) * (y3 - y1) - (x3 - x1) * (y2 - y0))
        if a <= 0.0:
            return 0.0
        d1 = (x2 - x0) ** 2 + (y2 - y0) ** 2
        d2 = (x3 - x1) ** 2 + (y3 - y1) ** 2
        h = DT_FACTOR * a / math.sqrt(max(d1, d2))
        a0 = area0[4 * q] + area0[4 * q + 1] + area0[4 * q + 2] + area0[4 * q + 3]
        k = mat[q]
        E_ = mtab[k, E]
        nu = mtab[k, NU]
        rho = mtab[k, RHO] * a0 / a
        cp = p_wave_speed(E_, nu, rho)
        lk = int(mtab[k, KIND])
        if C.crushes(lk):
            # a fully compacted foam quad: its compaction pressure's tangent E_c/J (cst.py)
            extra = C.compaction_tangent(lk, mtab, k, a / a0)
            if extra > 0.0:
                cp = math.sqrt(cp * cp + extra / rho)
        dte = h / cp
        if C.crushes(lk) and foam_strain > 0.0:
            dte *= math.sqrt(1.0 - foam_strain)
        if dte < best:
            best = dte
    return best
