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

import numba as nb

from . import constitutive as C
from .constitutive.elastic import predictor
from .constitutive.layout import E, K_LAM, K_MU, KIND, NU, RHO
from .cst import energy_density, rotate, spin_rotation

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
def quad_gather(x, v, quad, q):
    """Node indices, velocities and coordinates of quad q."""
    n0 = quad[q, 0]
    n1 = quad[q, 1]
    n2 = quad[q, 2]
    n3 = quad[q, 3]
    return (n0, n1, n2, n3,
            v[n0, 0], v[n0, 1], v[n1, 0], v[n1, 1], v[n2, 0], v[n2, 1], v[n3, 0], v[n3, 1],
            x[n0, 0], x[n0, 1], x[n1, 0], x[n1, 1], x[n2, 0], x[n2, 1], x[n3, 0], x[n3, 1])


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
def centre_forces(f_int, nodes, a1, a2, b1, b2, F):
    """f_int += the quad's forces: the points' sums F of :func:`point_forces` (deviatoric fx, fy
    per node of ``nodes``, the dilatation P and shear Q times b^c with the coefficients a, b of
    x^{n+1}); returns det J at the centre."""
    n0, n1, n2, n3 = nodes
    fx0, fx1, fx2, fx3, fy0, fy1, fy2, fy3, P, Q = F
    detc = a1 * b2 - b1 * a2
    inv = 1.0 / detc
    # b^c at the centre: ∂N/∂ξ = ¼ξ_I, ∂N/∂η = ¼η_I
    bx0 = 0.25 * (-b2 + b1) * inv
    bx1 = 0.25 * (b2 + b1) * inv
    bx2 = 0.25 * (b2 - b1) * inv
    bx3 = 0.25 * (-b2 - b1) * inv
    by0 = 0.25 * (a2 - a1) * inv
    by1 = 0.25 * (-a2 - a1) * inv
    by2 = 0.25 * (-a2 + a1) * inv
    by3 = 0.25 * (a2 + a1) * inv
    f_int[n0, 0] += fx0 + P * bx0 + Q * by0
    f_int[n0, 1] += fy0 + P * by0 + Q * bx0
    f_int[n1, 0] += fx1 + P * bx1 + Q * by1
    f_int[n1, 1] += fy1 + P * by1 + Q * bx1
    f_int[n2, 0] += fx2 + P * bx2 + Q * by2
    f_int[n2, 1] += fy2 + P * by2 + Q * bx2
    f_int[n3, 0] += fx3 + P * bx3 + Q * by3
    f_int[n3, 1] += fy3 + P * by3 + Q * bx3
    return detc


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


@nb.njit(cache=True)
def quad_elastic_energy(x, v, back, quad, mat, mtab, sig):
    """Σ_g A_g ½ σ:L:σ (isotropic compliance, Eq. 3.11) on the configuration x − back · v (back =
    0: on x; back = dt after a node update: on x^n, with no array allocated)."""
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
            tot += 0.5 * det * energy_density(sig[r, 0], sig[r, 1], sig[r, 2], sig[r, 3],
                                              mtab[k, E], mtab[k, NU])
    return tot


@nb.njit(cache=True, error_model="numpy")
def quad_elements(fs, fm, mcon, law, dt, last):
    """The quad element loop (module docstring) of one step, after the node update (x = x^{n+1},
    v = v^{n+1/2}, f_int zeroed): the stresses and histories of every Gauss point, f_int^{n+1}.
    Returns (bad, eel, dpl, dvi): the first inverted quad (−1: none), the elastic energy of σ^n on
    x^n (``last`` only), the plastic and the viscous dissipation of the step.

    One pass per quad: the centre's gradient and spin (one rotation for the four points), then
    at each point the deviatoric normal rate on the mid-step configuration, the stress, and its
    share of the forces on x^{n+1} (:func:`quad_forces`' sums, with the same Jacobians)."""
    x, v, sig, hist, f_int = fs.x, fs.v, fs.sig, fs.hist, fs.f_int
    quad, mat, mtab = fm.quad, fm.mat, fm.mtab
    half = 0.5 * dt
    # the elastic energy of σ^n on x^n = x^{n+1} − dt v, before σ is updated
    eel = quad_elastic_energy(x, v, dt, quad, mat, mtab, sig) if last else 0.0
    dpl = 0.0
    dvi = 0.0
    for q in range(quad.shape[0]):
        (n0, n1, n2, n3, v0x, v0y, v1x, v1y, v2x, v2y, v3x, v3y,
         x0, y0, x1, y1, x2, y2, x3, y3) = quad_gather(x, v, quad, q)
        # the mid-step configuration x − (dt/2) v and the velocity field's coefficients
        a1, a2, a3 = coefficients(x0 - half * v0x, x1 - half * v1x, x2 - half * v2x,
                                  x3 - half * v3x)
        b1, b2, b3 = coefficients(y0 - half * v0y, y1 - half * v1y, y2 - half * v2y,
                                  y3 - half * v3y)
        p1, p2, p3 = coefficients(v0x, v1x, v2x, v3x)
        q1, q2, q3 = coefficients(v0y, v1y, v2y, v3y)
        # the centre: dilatation, shear and spin
        detc = a1 * b2 - b1 * a2
        if not (detc > 0.0):
            return q, eel, dpl, dvi
        L11, L12 = gradient(a1, a2, b1, b2, detc, p1, p2, p3, 0.0, 0.0)
        L21, L22 = gradient(a1, a2, b1, b2, detc, q1, q2, q3, 0.0, 0.0)
        dil = 0.5 * (L11 + L22)
        g12 = (L12 + L21) * dt  # engineering shear increment 2 D_12 dt
        cc, ss, csn = spin_rotation(dt, L12, L21)
        # the new configuration x^{n+1}
        A1, A2, A3 = coefficients(x0, x1, x2, x3)
        B1, B2, B3 = coefficients(y0, y1, y2, y3)
        k = mat[q]
        lk = law[k]
        lam = mcon[k, K_LAM]
        mu = mcon[k, K_MU]
        F = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for g in range(4):
            xi = XI_G[g]
            eta = ETA_G[g]
            r = 4 * q + g
            xx, xe, yx, ye, detm = jacobian(a1, a2, a3, b1, b2, b3, xi, eta)
            if not (detm > 0.0):
                return q, eel, dpl, dvi
            # ∂v_x/∂x and ∂v_y/∂y at the point (gradient()'s first and second components)
            inv = 1.0 / detm
            l11 = ((p1 + p3 * eta) * ye - (p2 + p3 * xi) * yx) * inv
            l22 = ((q2 + q3 * xi) * xx - (q1 + q3 * eta) * xe) * inv
            dev = 0.5 * (l11 - l22)
            d11 = (dev + dil) * dt
            d22 = (dil - dev) * dt
            s11 = sig[r, 0]
            s22 = sig[r, 1]
            s33 = sig[r, 2]
            s12 = sig[r, 3]
            r11, r22, r12 = rotate(s11, s22, s12, cc, ss, csn)
            t11, t22, t33, t12 = predictor(r11, r22, s33, r12, d11, d22, g12, lam, mu)
            XX, XE, YX, YE, detn = jacobian(A1, A2, A3, B1, B2, B3, xi, eta)
            if not (detn > 0.0):
                return q, eel, dpl, dvi
            # the law's return; A_g at the step's mid-point
            t11, t22, t33, t12, w_pl, w_vi = C.law_update(lk, t11, t22, t33, t12, mtab, mcon, k,
                                                          sig, hist, r, 0.5 * (detm + detn))
            dvi += w_vi
            dpl += w_pl
            # the point's forces on x^{n+1}
            F = point_forces(F, t11, t22, t12, detn, XX, XE, YX, YE, xi, eta)
        centre_forces(f_int, (n0, n1, n2, n3), A1, A2, B1, B2, F)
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
    uniaxially by ``foam_strain`` (dt × √(1 − ε))."""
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
        cp = math.sqrt(E_ * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))
        dte = h / cp
        if C.crushes(int(mtab[k, KIND])) and foam_strain > 0.0:
            dte *= math.sqrt(1.0 - foam_strain)
        if dte < best:
            best = dte
    return best
