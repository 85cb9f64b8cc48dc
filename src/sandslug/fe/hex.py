"""The 8-node hexahedron with selective, assumed-strain integration: the 3D element loop.

Trilinear shape functions N_I = ⅛(1 + ξ_I ξ)(1 + η_I η)(1 + ζ_I ζ); nodes 0–3 the face ζ = −1
counter-clockwise seen from +ζ, (ξ_I, η_I) = (−1, −1), (1, −1), (1, 1), (−1, 1), nodes 4–7 the
same on ζ = +1. Eight Gauss points (±1/√3)³, weight 1, point g next to node g, stored as row
8h + g of the per-point arrays (sig, hist, vol0).

**Fields by coefficients.** A nodal field is u(ξ, η, ζ) = c0 + c1 ξ + c2 η + c3 ζ + c4 ξη +
c5 ηζ + c6 ξζ + c7 ξηζ, c_k = ⅛ Σ_I h_k(I) u_I with h_k(I) the signs of ξ_I, η_I, …,
ξ_I η_I ζ_I; its derivatives are u_ξ = c1 + c4 η + c6 ζ + c7 ηζ,
u_η = c2 + c4 ξ + c5 ζ + c7 ξζ, u_ζ = c3 + c5 η + c6 ξ + c7 ξη. A power P = Σ_k G_k · c_k(v) gives the nodal forces
f_I = ⅛ Σ_k h_k(I) G_k.

**The strain** (docs/theory/fe3d.md). With g_a = ∂x/∂ξ_a (the Jacobian's columns) and
v_a = ∂v/∂ξ_a, the covariant rate of deformation is d_ab = ½(v_a·g_b + v_b·g_a), zero for any
rigid motion at any point. At Gauss point g the element uses

* the normal components d_aa at the point itself (they give the element its rank);
* each shear d_ab (a ≠ b) sampled where ξ_a = ξ_b = 0, keeping the third coordinate of the
  point: d_12 at (0, 0, ζ_g), d_13 at (0, η_g, 0), d_23 at (ξ_g, 0, 0) (an assumed natural
  strain, the 3D form of the 2D quad's centre shear: the parasitic shear of bending, linear in
  ξ_a along a, vanishes there, so thin plates bend without shear locking whatever the element's
  aspect, while twist and the hourglass patterns keep their energy: only the six rigid modes are
  free, tests/test_fe3d_element.py);
* D = J_g^{−T} d̄ J_g^{−1} in Cartesian axes, its dilatation replaced by that on the element's
  thickness line, D̄ = dev D + ⅓ tr D(0, 0, ζ_g) I (no in-plane volumetric constraint, the
  through-thickness variation of a bending strain kept) — for the plastically incompressible
  laws (elastic, J2). A **foam** hex takes each point's own dilatation instead,
  D̄ = dev D + ⅓ tr L_g I with tr L_g = g^a · v_a at the point (d ln J_g/dt exactly; its flow changes
  volume, so there is no volumetric locking to avoid, and a point's volume is then resisted by
  its own pressure: a crushed core sheared into a wedge cannot take one corner's volume to zero
  while the line's stays positive, as it did with the line's — clamped-sandwich-3d). The
  choice is the per-hex weight w (1: the line's, 0: the point's) in the gathered table; a foam
  hex has no enhanced strain either (below), so that each point's strain is a displacement's
  and the trace its law integrates is its own ln J_g (the full compaction's measure, laws3d);
* an enhanced thickness strain Δα ζ n⊗n (n the thickness direction g_ζ/|g_ζ|), one parameter per
  hex set each step so that the trial stresses satisfy Σ_g ζ_g V_g σ_nn = 0 (the orthogonality of
  enhanced assumed strains, Simo & Rifai 1990, solved explicitly with the elastic stiffness): a
  trilinear u_3 has no ζ² term, so without it the thickness strain cannot follow the Poisson (or
  plastic, isochoric) contraction of bending, which then locks (+2.7 % on the frequency of
  2 rows elastic, far more in a plastic hinge). Faces only (w = 1): a foam core is not thin
  in bending and its flow is not isochoric.

The rate form is the 2D loop's: L on the mid-step configuration x − (dt/2) v, each point's stress
rotated by the Hughes–Winget increment of the centre's spin (objective), the isotropic elastic
predictor with D̄ dt, the law at each point (laws3d.py), the forces on x^{n+1} from the power
Σ_g V_g (dev σ_g : D̄_g + p_g tr D_c), V_g = det J_g, tr D_c on the line (w = 1) or tr L_g (w = 0).

Stress rows: (σ11, σ22, σ33, σ23, σ13, σ12); plastic strains likewise with engineering shears.

**The loop** (:func:`hex_elements`) runs over blocks of :data:`BLOCK` hexes (``prange``), each
block in passes over its hexes: the nodes' x, v and σ^n gathered into the block's table (row r
of its hex j at r·BLOCK + j); the trial stresses and the enhanced strain (:func:`trial_block`);
the laws (points outside the yield surface only, laws3d.hex_returns); the nodal forces
(:func:`forces_block`). The trial and force passes are written without branches or calls, the
eight points spelled out, over these tables with unsigned indices: LLVM runs four hexes at once
in SIMD lanes (without fast-math: no sum is reordered, the bits are those of one hex at a time).
"""

from __future__ import annotations

import math

import llvmlite.binding as llvm
import numba as nb
import numpy as np

from .constitutive import FOAM
from .constitutive.layout import K_LAM, K_MU
from .laws3d import law_block
from .tensor3 import (dot, inverse, plus, rotate, rotation, scale, to_cartesian,  # noqa: F401
                      to_contravariant)

# SIMD lanes need LLVM's loop vectorizer to check at run time that the passes' arrays do not
# overlap: more segments than its default limits (fe/quad.py) and more loads to merge (100).
for _opt in ("-runtime-memory-check-threshold=256", "-vectorize-memory-check-threshold=256",
             "-vectorize-scev-check-threshold=256", "-memory-check-merge-threshold=4096"):
    llvm.set_option("sandslug", _opt)

G = 1.0 / math.sqrt(3.0)
# node signs (ξ_I, η_I, ζ_I)
XI_N = (-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0)
ETA_N = (-1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0)
ZETA_N = (-1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0)
N_SIG = 6
# The element loop's block tables (HexScratch): row r of the block's hex j at r BLOCK + j.
# The gathered W: x_d of node i in row 8d + i, v_d in 24 + 8d + i, σ^n of point g in S_ROW + 6g …,
# λ and μ in LAM_ROW, LAM_ROW + 1, the dilatation's weight w in DIL_ROW (module docstring); T: point
# g's stress in rows 6g …, its volume in VOL_ROW + g.
BLOCK = 32  # hexes per block of the element loop
S_ROW = 48
LAM_ROW = 96
DIL_ROW = 98
N_W = 99
VOL_ROW = 48
N_T = 56
DT_FACTOR = 0.9  # of the characteristic length V / (largest face area)


@nb.njit(cache=True, inline="always")
def coef(u0, u1, u2, u3, u4, u5, u6, u7):
    """(c1 … c7) of the nodal values u0 … u7; a field is (cx, cy, cz), one such per component."""
    return (0.125 * (-u0 + u1 + u2 - u3 - u4 + u5 + u6 - u7),
            0.125 * (-u0 - u1 + u2 + u3 - u4 - u5 + u6 + u7),
            0.125 * (-u0 - u1 - u2 - u3 + u4 + u5 + u6 + u7),
            0.125 * (u0 - u1 + u2 - u3 + u4 - u5 + u6 - u7),
            0.125 * (u0 + u1 - u2 - u3 - u4 - u5 + u6 + u7),
            0.125 * (u0 - u1 - u2 + u3 - u4 + u5 + u6 - u7),
            0.125 * (-u0 + u1 - u2 + u3 + u4 - u5 + u6 - u7))


@nb.njit(cache=True, inline="always")
def at(A, r, j):
    """Row r of hex j of a block table (module docstring); an unsigned index: no wraparound
    test, so that the loop's addresses stay affine for the vectorizer."""
    return A[np.uint64(r * BLOCK + j)]


@nb.njit(cache=True, inline="always")
def put(A, r, j, value):
    A[np.uint64(r * BLOCK + j)] = value


@nb.njit(cache=True, inline="always")
def comp(X, h, r, back, rv):
    """The coefficients of component rows r … r + 7 of hex h of X, less back × rows rv …"""
    return coef(at(X, r, h) - back * at(X, rv, h), at(X, r + 1, h) - back * at(X, rv + 1, h),
                at(X, r + 2, h) - back * at(X, rv + 2, h),
                at(X, r + 3, h) - back * at(X, rv + 3, h),
                at(X, r + 4, h) - back * at(X, rv + 4, h),
                at(X, r + 5, h) - back * at(X, rv + 5, h),
                at(X, r + 6, h) - back * at(X, rv + 6, h),
                at(X, r + 7, h) - back * at(X, rv + 7, h))


@nb.njit(cache=True, inline="always")
def fields(X, h, back):
    """The fields of hex h: x − back·v, v and x (columns h of the gathered table X)."""
    M = (comp(X, h, 0, back, 24), comp(X, h, 8, back, 32), comp(X, h, 16, back, 40))
    V = (comp(X, h, 24, 0.0, 24), comp(X, h, 32, 0.0, 32), comp(X, h, 40, 0.0, 40))
    N = (comp(X, h, 0, 0.0, 24), comp(X, h, 8, 0.0, 32), comp(X, h, 16, 0.0, 40))
    return M, V, N


@nb.njit(cache=True, inline="always")
def d_xi(F, eta, zeta):
    """∂u/∂ξ = c1 + c4 η + c6 ζ + c7 ηζ of the field F."""
    cx, cy, cz = F
    fs = eta * zeta
    return (cx[0] + eta * cx[3] + zeta * cx[5] + fs * cx[6],
            cy[0] + eta * cy[3] + zeta * cy[5] + fs * cy[6],
            cz[0] + eta * cz[3] + zeta * cz[5] + fs * cz[6])


@nb.njit(cache=True, inline="always")
def d_eta(F, xi, zeta):
    """∂u/∂η = c2 + c4 ξ + c5 ζ + c7 ξζ."""
    cx, cy, cz = F
    fs = xi * zeta
    return (cx[1] + xi * cx[3] + zeta * cx[4] + fs * cx[6],
            cy[1] + xi * cy[3] + zeta * cy[4] + fs * cy[6],
            cz[1] + xi * cz[3] + zeta * cz[4] + fs * cz[6])


@nb.njit(cache=True, inline="always")
def d_zeta(F, xi, eta):
    """∂u/∂ζ = c3 + c5 η + c6 ξ + c7 ξη."""
    cx, cy, cz = F
    fs = xi * eta
    return (cx[2] + eta * cx[4] + xi * cx[5] + fs * cx[6],
            cy[2] + eta * cy[4] + xi * cy[5] + fs * cy[6],
            cz[2] + eta * cz[4] + xi * cz[5] + fs * cz[6])


@nb.njit(cache=True, inline="always")
def jac(F, xi, eta, zeta):
    """The Jacobian's columns g_ξ, g_η, g_ζ of the configuration F at (ξ, η, ζ)."""
    return d_xi(F, eta, zeta), d_eta(F, xi, zeta), d_zeta(F, xi, eta)


@nb.njit(cache=True, inline="always")
def add_xi(c, fq, fr, fs, t):
    """c + the power term t ∂v/∂ξ's shares (slots c1, c4, c6, c7)."""
    return (c[0] + t, c[1], c[2], c[3] + fq * t, c[4], c[5] + fr * t, c[6] + fs * t)


@nb.njit(cache=True, inline="always")
def add_eta(c, fq, fr, fs, t):
    return (c[0], c[1] + t, c[2], c[3] + fq * t, c[4] + fr * t, c[5], c[6] + fs * t)


@nb.njit(cache=True, inline="always")
def add_zeta(c, fq, fr, fs, t):
    return (c[0], c[1], c[2] + t, c[3], c[4] + fq * t, c[5] + fr * t, c[6] + fs * t)


@nb.njit(cache=True, inline="always")
def power(P, a, xi, eta, zeta, t):
    """P (the G_k of x, y, z) + the power term T · ∂v/∂ξ_a at (ξ, η, ζ), T = t (a literal)."""
    px, py, pz = P
    if a == 0:
        fs = eta * zeta
        return (add_xi(px, eta, zeta, fs, t[0]), add_xi(py, eta, zeta, fs, t[1]),
                add_xi(pz, eta, zeta, fs, t[2]))
    if a == 1:
        fs = xi * zeta
        return (add_eta(px, xi, zeta, fs, t[0]), add_eta(py, xi, zeta, fs, t[1]),
                add_eta(pz, xi, zeta, fs, t[2]))
    fs = xi * eta
    return (add_zeta(px, eta, xi, fs, t[0]), add_zeta(py, eta, xi, fs, t[1]),
            add_zeta(pz, eta, xi, fs, t[2]))


@nb.njit(cache=True, inline="always", error_model="numpy")
def inverse_at(F, xi, eta, zeta):
    """:func:`inverse` of the Jacobian of F at (ξ, η, ζ)."""
    g0, g1, g2 = jac(F, xi, eta, zeta)
    return inverse(g0, g1, g2)


@nb.njit(cache=True, inline="always")
def cov(M, V, a, b, xi, eta, zeta):
    """d_ab = ½(v_a·g_b + v_b·g_a) on the mid-step configuration M at (ξ, η, ζ) (a < b)."""
    if a == 0 and b == 1:
        ga, gb = d_xi(M, eta, zeta), d_eta(M, xi, zeta)
        va, vb = d_xi(V, eta, zeta), d_eta(V, xi, zeta)
    elif a == 0:
        ga, gb = d_xi(M, eta, zeta), d_zeta(M, xi, eta)
        va, vb = d_xi(V, eta, zeta), d_zeta(V, xi, eta)
    else:
        ga, gb = d_eta(M, xi, zeta), d_zeta(M, xi, eta)
        va, vb = d_eta(V, xi, zeta), d_zeta(V, xi, eta)
    return 0.5 * (dot(va, gb) + dot(vb, ga))


@nb.njit(cache=True, inline="always", error_model="numpy")
def centre_gradient(M, V):
    """L = ∂v/∂x at the centre of the mid-step configuration (row-major 9-tuple), its det J."""
    det, r0, r1, r2 = inverse_at(M, 0.0, 0.0, 0.0)
    v0 = d_xi(V, 0.0, 0.0)
    v1 = d_eta(V, 0.0, 0.0)
    v2 = d_zeta(V, 0.0, 0.0)
    # L_ij = Σ_a (v_a)_i r_a,j
    L = (v0[0] * r0[0] + v1[0] * r1[0] + v2[0] * r2[0], v0[0] * r0[1] + v1[0] * r1[1] + v2[0] * r2[1],
         v0[0] * r0[2] + v1[0] * r1[2] + v2[0] * r2[2], v0[1] * r0[0] + v1[1] * r1[0] + v2[1] * r2[0],
         v0[1] * r0[1] + v1[1] * r1[1] + v2[1] * r2[1], v0[1] * r0[2] + v1[1] * r1[2] + v2[1] * r2[2],
         v0[2] * r0[0] + v1[2] * r1[0] + v2[2] * r2[0], v0[2] * r0[1] + v1[2] * r1[1] + v2[2] * r2[1],
         v0[2] * r0[2] + v1[2] * r1[2] + v2[2] * r2[2])
    return L, det


@nb.njit(cache=True, inline="always", error_model="numpy")
def line_dilatation(M, V, zeta):
    """tr D = Σ_a g^a · v_a at (0, 0, ζ) of the mid-step configuration."""
    det, r0, r1, r2 = inverse_at(M, 0.0, 0.0, zeta)
    return (dot(r0, d_xi(V, 0.0, zeta)) + dot(r1, d_eta(V, 0.0, zeta))
            + dot(r2, d_zeta(V, 0.0, 0.0)))


@nb.njit(cache=True, inline="always", error_model="numpy")
def trial_point(F, X, h, g, q, xi, eta, zeta, s):
    """Gauss point g (ξ, η, ζ)'s trial stress (rotated σ^n, block rows S_ROW + 6g …, plus the
    elastic predictor with D̄ dt) before the enhanced strain, its mid-step volume
    ½(det J^{n+½} + det J^{n+1}) and whether both are positive. F = (M, V, N) the fields,
    q = (R, λ, μ, dt), s = (d_ξη, d_ξζ, d_ηζ at their sampling points, ⅓ the line's dilatation,
    the weight w of the line's dilatation against the point's own)."""
    M, V, N = F
    R, lam, mu, dt = q
    dxe, dxz, dez, dil3, w = s
    g0, g1, g2 = jac(M, xi, eta, zeta)
    v0 = d_xi(V, eta, zeta)
    v1 = d_eta(V, xi, zeta)
    v2 = d_zeta(V, xi, eta)
    detm, r0, r1, r2 = inverse(g0, g1, g2)
    D11, D22, D33, D23, D13, D12 = to_cartesian(r0, r1, r2, dot(v0, g0), dot(v1, g1),
                                                dot(v2, g2), dez, dxz, dxe)
    tr3 = (D11 + D22 + D33) / 3.0
    # the line's dilatation (w = 1: dil3 to the bit) or the point's own, tr L = g^a · v_a (w = 0)
    dil = w * dil3 + (1.0 - w) * ((dot(r0, v0) + dot(r1, v1) + dot(r2, v2)) / 3.0)
    e11 = (D11 - tr3 + dil) * dt
    e22 = (D22 - tr3 + dil) * dt
    e33 = (D33 - tr3 + dil) * dt
    r = S_ROW + 6 * g
    s11, s22, s33, s23, s13, s12 = rotate(R, at(X, r, h), at(X, r + 1, h), at(X, r + 2, h),
                                          at(X, r + 3, h), at(X, r + 4, h), at(X, r + 5, h))
    ltr = lam * (e11 + e22 + e33)
    t = (s11 + ltr + 2.0 * mu * e11, s22 + ltr + 2.0 * mu * e22, s33 + ltr + 2.0 * mu * e33,
         s23 + 2.0 * mu * D23 * dt, s13 + 2.0 * mu * D13 * dt, s12 + 2.0 * mu * D12 * dt)
    detn = inverse_at(N, xi, eta, zeta)[0]
    return t, 0.5 * (detm + detn), (detm > 0.0) & (detn > 0.0)


@nb.njit(cache=True, inline="always")
def snn(t, n0, n1, n2):
    return (n0 * n0 * t[0] + n1 * n1 * t[1] + n2 * n2 * t[2]
            + 2.0 * (n1 * n2 * t[3] + n0 * n2 * t[4] + n0 * n1 * t[5]))


@nb.njit(cache=True, inline="always")
def store_enhanced(T, h, g, t, vol, a, e):
    """Point g's trial stress t plus the enhanced strain a n⊗n (e = (λ, μ, n)) and its volume
    into T."""
    lam, mu, n0, n1, n2 = e
    la = lam * a
    ma = 2.0 * mu * a
    r = 6 * g
    put(T, r, h, t[0] + (la + ma * n0 * n0))
    put(T, r + 1, h, t[1] + (la + ma * n1 * n1))
    put(T, r + 2, h, t[2] + (la + ma * n2 * n2))
    put(T, r + 3, h, t[3] + ma * n1 * n2)
    put(T, r + 4, h, t[4] + ma * n0 * n2)
    put(T, r + 5, h, t[5] + ma * n0 * n1)
    put(T, VOL_ROW + g, h, vol)


@nb.njit(cache=True, error_model="numpy")
def trial_block(X, T, OK, dt, n):
    """The first n hexes of a block: the eight trial stresses (σ^n from the gathered X) with
    the enhanced thickness strain and the mid-step volumes into T, whether every Jacobian is
    positive into OK. The enhanced strain (module docstring): Δε += Δα ζ n⊗n at
    every point, n the unit thickness direction g_ζ/|g_ζ| at the centre, Δα such that
    Σ_g ζ_g V_g σ_nn,g = 0 with the elastic stiffness (an explicit EAS: the residual a plastic
    return leaves is taken up in the next step)."""
    for h in range(n):
        M, V, N = fields(X, h, 0.5 * dt)
        lam = at(X, LAM_ROW, h)
        mu = at(X, LAM_ROW + 1, h)
        w = at(X, DIL_ROW, h)
        L, detc = centre_gradient(M, V)
        dil3m = line_dilatation(M, V, -G) / 3.0
        dil3p = line_dilatation(M, V, G) / 3.0
        R = rotation(dt, L)
        # the shears at their sampling points: m at −G, p at +G
        d01m = cov(M, V, 0, 1, 0.0, 0.0, -G)
        d01p = cov(M, V, 0, 1, 0.0, 0.0, G)
        d02m = cov(M, V, 0, 2, 0.0, -G, 0.0)
        d02p = cov(M, V, 0, 2, 0.0, G, 0.0)
        d12m = cov(M, V, 1, 2, -G, 0.0, 0.0)
        d12p = cov(M, V, 1, 2, G, 0.0, 0.0)
        F = (M, V, N)
        q = (R, lam, mu, dt)
        t0, w0, k0 = trial_point(F, X, h, 0, q, -G, -G, -G, (d01m, d02m, d12m, dil3m, w))
        t1, w1, k1 = trial_point(F, X, h, 1, q, G, -G, -G, (d01m, d02m, d12p, dil3m, w))
        t2, w2, k2 = trial_point(F, X, h, 2, q, G, G, -G, (d01m, d02p, d12p, dil3m, w))
        t3, w3, k3 = trial_point(F, X, h, 3, q, -G, G, -G, (d01m, d02p, d12m, dil3m, w))
        t4, w4, k4 = trial_point(F, X, h, 4, q, -G, -G, G, (d01p, d02m, d12m, dil3p, w))
        t5, w5, k5 = trial_point(F, X, h, 5, q, G, -G, G, (d01p, d02m, d12p, dil3p, w))
        t6, w6, k6 = trial_point(F, X, h, 6, q, G, G, G, (d01p, d02p, d12p, dil3p, w))
        t7, w7, k7 = trial_point(F, X, h, 7, q, -G, G, G, (d01p, d02p, d12m, dil3p, w))
        OK[np.uint64(h)] = (detc > 0.0) & k0 & k1 & k2 & k3 & k4 & k5 & k6 & k7
        # the enhanced thickness strain
        n0, n1, n2 = d_zeta(M, 0.0, 0.0)
        nn = 1.0 / math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        n0 *= nn
        n1 *= nn
        n2 *= nn
        zz = -G * -G
        s1 = 0.0 + -G * w0 * snn(t0, n0, n1, n2)
        s1 += -G * w1 * snn(t1, n0, n1, n2)
        s1 += -G * w2 * snn(t2, n0, n1, n2)
        s1 += -G * w3 * snn(t3, n0, n1, n2)
        s1 += G * w4 * snn(t4, n0, n1, n2)
        s1 += G * w5 * snn(t5, n0, n1, n2)
        s1 += G * w6 * snn(t6, n0, n1, n2)
        s1 += G * w7 * snn(t7, n0, n1, n2)
        s2 = 0.0 + zz * w0 + zz * w1 + zz * w2 + zz * w3 + G * G * w4 + G * G * w5
        s2 += G * G * w6 + G * G * w7
        da = w * (-s1 / (s2 * (lam + 2.0 * mu)))  # none in a foam hex (w = 0)
        e = (lam, mu, n0, n1, n2)
        store_enhanced(T, h, 0, t0, w0, da * -G, e)
        store_enhanced(T, h, 1, t1, w1, da * -G, e)
        store_enhanced(T, h, 2, t2, w2, da * -G, e)
        store_enhanced(T, h, 3, t3, w3, da * -G, e)
        store_enhanced(T, h, 4, t4, w4, da * G, e)
        store_enhanced(T, h, 5, t5, w5, da * G, e)
        store_enhanced(T, h, 6, t6, w6, da * G, e)
        store_enhanced(T, h, 7, t7, w7, da * G, e)


@nb.njit(cache=True, inline="always", error_model="numpy")
def force_point(P, N, T, h, g, xi, eta, zeta, w):
    """Point g's normal power terms S^{aa} det g_a · v_a added to P; its p det and its
    S^{ξη} det, S^{ξζ} det, S^{ηζ} det (for the lines and the shears). The pressure p works on
    the line's dilatation (w = 1: returned, for :func:`pressure_power`) or on the point's own,
    p det g^a · v_a (w = 0: added here, and 0 returned)."""
    g0, g1, g2 = jac(N, xi, eta, zeta)
    det, r0, r1, r2 = inverse(g0, g1, g2)
    r = 6 * g
    t0, t1, t2 = at(T, r, h), at(T, r + 1, h), at(T, r + 2, h)
    p = (t0 + t1 + t2) / 3.0
    t3, t4, t5 = at(T, r + 3, h), at(T, r + 4, h), at(T, r + 5, h)
    S00, S11, S22, S12, S02, S01 = to_contravariant(r0, r1, r2, t0 - p, t1 - p, t2 - p, t3, t4,
                                                    t5)
    pw = (1.0 - w) * p * det  # 0 for w = 1: a + 0 = a, the sums' bits unchanged
    P = power(P, 0, xi, eta, zeta, plus(scale(S00 * det, g0), scale(pw, r0)))
    P = power(P, 1, xi, eta, zeta, plus(scale(S11 * det, g1), scale(pw, r1)))
    P = power(P, 2, xi, eta, zeta, plus(scale(S22 * det, g2), scale(pw, r2)))
    return P, w * p * det, S01 * det, S02 * det, S12 * det


@nb.njit(cache=True, inline="always")
def shear_power(P, N, a, b, xi, eta, zeta, S):
    """P + S (v_a·g_b + v_b·g_a) at (ξ, η, ζ) on x^{n+1} (a < b, literals)."""
    if a == 0 and b == 1:
        ga, gb = d_xi(N, eta, zeta), d_eta(N, xi, zeta)
    elif a == 0:
        ga, gb = d_xi(N, eta, zeta), d_zeta(N, xi, eta)
    else:
        ga, gb = d_eta(N, xi, zeta), d_zeta(N, xi, eta)
    P = power(P, a, xi, eta, zeta, scale(S, gb))
    return power(P, b, xi, eta, zeta, scale(S, ga))


@nb.njit(cache=True, inline="always", error_model="numpy")
def pressure_power(P, N, zeta, Q):
    """P + Q tr D(0, 0, ζ) on x^{n+1}: Q g^a · v_a for a = ξ, η, ζ."""
    det, c0, c1, c2 = inverse_at(N, 0.0, 0.0, zeta)
    P = power(P, 0, 0.0, 0.0, zeta, scale(Q, c0))
    P = power(P, 1, 0.0, 0.0, zeta, scale(Q, c1))
    return power(P, 2, 0.0, 0.0, zeta, scale(Q, c2))


@nb.njit(cache=True, inline="always")
def node_force(c, sx, sy, sz):
    """⅛ Σ_k h_k(I) G_k of one component, node signs (sx, sy, sz)."""
    return 0.125 * (sx * c[0] + sy * c[1] + sz * c[2] + sx * sy * c[3] + sy * sz * c[4]
                    + sx * sz * c[5] + sx * sy * sz * c[6])


@nb.njit(cache=True, inline="always")
def store_node(FH, h, i, P, sx, sy, sz):
    put(FH, 3 * i, h, node_force(P[0], sx, sy, sz))
    put(FH, 3 * i + 1, h, node_force(P[1], sx, sy, sz))
    put(FH, 3 * i + 2, h, node_force(P[2], sx, sy, sz))


@nb.njit(cache=True, error_model="numpy")
def forces_block(X, T, FH, n):
    """The first n hexes of a block: the nodal forces of the stresses T on x^{n+1} (the power
    of the module docstring) into FH: f_x, f_y, f_z of local node i in rows 3i …"""
    z = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for h in range(n):
        N = (comp(X, h, 0, 0.0, 24), comp(X, h, 8, 0.0, 32), comp(X, h, 16, 0.0, 40))
        P = (z, z, z)
        w = at(X, DIL_ROW, h)
        P, q0, a0, b0, c0 = force_point(P, N, T, h, 0, -G, -G, -G, w)
        P, q1, a1, b1, c1 = force_point(P, N, T, h, 1, G, -G, -G, w)
        P, q2, a2, b2, c2 = force_point(P, N, T, h, 2, G, G, -G, w)
        P, q3, a3, b3, c3 = force_point(P, N, T, h, 3, -G, G, -G, w)
        P, q4, a4, b4, c4 = force_point(P, N, T, h, 4, -G, -G, G, w)
        P, q5, a5, b5, c5 = force_point(P, N, T, h, 5, G, -G, G, w)
        P, q6, a6, b6, c6 = force_point(P, N, T, h, 6, G, G, G, w)
        P, q7, a7, b7, c7 = force_point(P, N, T, h, 7, -G, G, G, w)
        # the shears at their sampling points: S^{ab} (v_a·g_b + v_b·g_a)
        P = shear_power(P, N, 0, 1, 0.0, 0.0, -G, 0.0 + a0 + a1 + a2 + a3)
        P = shear_power(P, N, 0, 1, 0.0, 0.0, G, 0.0 + a4 + a5 + a6 + a7)
        P = shear_power(P, N, 0, 2, 0.0, -G, 0.0, 0.0 + b0 + b1 + b4 + b5)
        P = shear_power(P, N, 0, 2, 0.0, G, 0.0, 0.0 + b2 + b3 + b6 + b7)
        P = shear_power(P, N, 1, 2, -G, 0.0, 0.0, 0.0 + c0 + c3 + c4 + c7)
        P = shear_power(P, N, 1, 2, G, 0.0, 0.0, 0.0 + c1 + c2 + c5 + c6)
        # the pressure on the thickness line's dilatation: Σ_g p_g V_g tr D(0, 0, ζ_g)
        P = pressure_power(P, N, -G, 0.0 + q0 + q1 + q2 + q3)
        P = pressure_power(P, N, G, 0.0 + q4 + q5 + q6 + q7)
        store_node(FH, h, 0, P, -1.0, -1.0, -1.0)
        store_node(FH, h, 1, P, 1.0, -1.0, -1.0)
        store_node(FH, h, 2, P, 1.0, 1.0, -1.0)
        store_node(FH, h, 3, P, -1.0, 1.0, -1.0)
        store_node(FH, h, 4, P, -1.0, -1.0, 1.0)
        store_node(FH, h, 5, P, 1.0, -1.0, 1.0)
        store_node(FH, h, 6, P, 1.0, 1.0, 1.0)
        store_node(FH, h, 7, P, -1.0, 1.0, 1.0)


@nb.njit(cache=True)
def gather_block(x, v, sig, hexes, mat, mcon, law, X, h0, n):
    """Block table X of hexes h0 … h0 + n − 1: their nodes' x and v, σ^n, λ and μ, and the
    dilatation's weight w (0 for the foam: module docstring)."""
    for j in range(n):
        h = h0 + j
        for i in range(8):
            nd = hexes[h, i]
            for d in range(3):
                X[(8 * d + i) * BLOCK + j] = x[nd, d]
                X[(24 + 8 * d + i) * BLOCK + j] = v[nd, d]
        for g in range(8):
            for c in range(N_SIG):
                X[(S_ROW + 6 * g + c) * BLOCK + j] = sig[8 * h + g, c]
        k = mat[h]
        X[LAM_ROW * BLOCK + j] = mcon[k, K_LAM]
        X[(LAM_ROW + 1) * BLOCK + j] = mcon[k, K_MU]
        X[DIL_ROW * BLOCK + j] = 0.0 if law[k] == FOAM else 1.0


@nb.njit(cache=True, parallel=True, error_model="numpy")
def hex_elements(x, v, hexes, mat, mtab, mcon, law, sig, hist, scr, dt):
    """The element loop of one step after the node update (x = x^{n+1}, v = v^{n+1/2}): every
    Gauss point's stress and history, each hex's nodal forces into scr.FH, its plastic and viscous
    dissipation into scr.DP, scr.DV.
    Returns the first inverted hex (−1: none). Each hex writes only its own rows: threads give
    the same bits (the forces are summed per node afterwards, :func:`gather_forces`)."""
    nh = hexes.shape[0]
    for b in nb.prange((nh + BLOCK - 1) // BLOCK):
        h0 = b * BLOCK
        n = min(nh - h0, BLOCK)
        X = scr.W[b]
        T = scr.T[b]
        OK = scr.OK[b]
        gather_block(x, v, sig, hexes, mat, mcon, law, X, h0, n)
        trial_block(X, T, OK, dt, n)
        law_block(T, OK, sig, hist, mat, law, mtab, mcon, scr.DP, scr.DV, h0, n, BLOCK, VOL_ROW)
        forces_block(X, T, scr.FH[b], n)
    for b in range(scr.OK.shape[0]):
        for j in range(min(nh - b * BLOCK, BLOCK)):
            if not scr.OK[b, j]:
                return b * BLOCK + j
    return -1


# the six faces of a hex, outward normals for a positive Jacobian (nodes counter-clockwise seen
# from outside)
FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                  [3, 0, 4, 7]], dtype=np.int64)
