"""The 8-node hexahedron with selective, assumed-strain integration: the 3D element loop.

Trilinear shape functions N_I = ⅛(1 + ξ_I ξ)(1 + η_I η)(1 + ζ_I ζ); nodes 0–3 the face ζ = −1
counter-clockwise seen from +ζ, (ξ_I, η_I) = (−1, −1), (1, −1), (1, 1), (−1, 1), nodes 4–7 the
same on ζ = +1. Eight Gauss points (±1/√3)³, weight 1, point g next to node g, stored as row
8h + g of the per-point arrays (sig, hist, vol0).

**Fields by coefficients.** A nodal field is u(ξ, η, ζ) = c0 + c1 ξ + c2 η + c3 ζ + c4 ξη +
c5 ηζ + c6 ξζ + c7 ξηζ, c_k = ⅛ Σ_I h_k(I) u_I with h_k the sign patterns :data:`HK`; its
derivatives are u_ξ = c1 + c4 η + c6 ζ + c7 ηζ, u_η = c2 + c4 ξ + c5 ζ + c7 ξζ,
u_ζ = c3 + c5 η + c6 ξ + c7 ξη. A power P = Σ_k G_k · c_k(v) gives the nodal forces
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
  through-thickness variation of a bending strain kept);
* an enhanced thickness strain Δα ζ n⊗n (n the thickness direction g_ζ/|g_ζ|), one parameter per
  hex set each step so that the trial stresses satisfy Σ_g ζ_g V_g σ_nn = 0 (the orthogonality of
  enhanced assumed strains, Simo & Rifai 1990, solved explicitly with the elastic stiffness): a
  trilinear u_3 has no ζ² term, so without it the thickness strain cannot follow the Poisson (or
  plastic, isochoric) contraction of bending, which then locks (+2.7 % on the frequency of
  2 rows elastic, far more in a plastic hinge).

The rate form is the 2D loop's: L on the mid-step configuration x − (dt/2) v, each point's stress
rotated by the Hughes–Winget increment of the centre's spin (objective), the isotropic elastic
predictor with D̄ dt, the law at each point (laws3d.py), the forces on x^{n+1} from the power
Σ_g V_g (dev σ_g : D̄_g + p_g tr D_c), V_g = det J_g.

Stress rows: (σ11, σ22, σ33, σ23, σ13, σ12); plastic strains likewise with engineering shears.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .constitutive.layout import E, K_LAM, K_MU, KIND, NU, RHO
from .laws3d import FOAM_ID, returns

G = 1.0 / math.sqrt(3.0)
# node signs (ξ_I, η_I, ζ_I)
XI_N = (-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0)
ETA_N = (-1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0)
ZETA_N = (-1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0)
# h_k(I) for k = 1 … 7: ξ, η, ζ, ξη, ηζ, ξζ, ξηζ
HK = np.array([[XI_N[i], ETA_N[i], ZETA_N[i], XI_N[i] * ETA_N[i], ETA_N[i] * ZETA_N[i],
                XI_N[i] * ZETA_N[i], XI_N[i] * ETA_N[i] * ZETA_N[i]] for i in range(8)])
# scratch row layout per element (HexScratch.W): position coefficients on the mid-step
# configuration, of the velocity, of x^{n+1}, the power's G_k; each 21 = 7 coefficients × 3
CM, CV, CN, CG = 0, 21, 42, 63
N_W = 84
N_SIG = 6
DT_FACTOR = 0.9  # of the characteristic length V / (largest face area)


@nb.njit(cache=True, inline="always")
def coefficients(w, base, x, hexes, h, d, back, v):
    """w[base + 3(k − 1) + d] = c_k of component d of the nodal field x − back·v of hex h."""
    u0 = x[hexes[h, 0], d] - back * v[hexes[h, 0], d]
    u1 = x[hexes[h, 1], d] - back * v[hexes[h, 1], d]
    u2 = x[hexes[h, 2], d] - back * v[hexes[h, 2], d]
    u3 = x[hexes[h, 3], d] - back * v[hexes[h, 3], d]
    u4 = x[hexes[h, 4], d] - back * v[hexes[h, 4], d]
    u5 = x[hexes[h, 5], d] - back * v[hexes[h, 5], d]
    u6 = x[hexes[h, 6], d] - back * v[hexes[h, 6], d]
    u7 = x[hexes[h, 7], d] - back * v[hexes[h, 7], d]
    w[base + d] = 0.125 * (-u0 + u1 + u2 - u3 - u4 + u5 + u6 - u7)
    w[base + 3 + d] = 0.125 * (-u0 - u1 + u2 + u3 - u4 - u5 + u6 + u7)
    w[base + 6 + d] = 0.125 * (-u0 - u1 - u2 - u3 + u4 + u5 + u6 + u7)
    w[base + 9 + d] = 0.125 * (u0 - u1 + u2 - u3 + u4 - u5 + u6 - u7)
    w[base + 12 + d] = 0.125 * (u0 + u1 - u2 - u3 - u4 - u5 + u6 + u7)
    w[base + 15 + d] = 0.125 * (u0 - u1 - u2 + u3 - u4 + u5 + u6 - u7)
    w[base + 18 + d] = 0.125 * (-u0 + u1 - u2 + u3 + u4 - u5 + u6 - u7)


@nb.njit(cache=True, inline="always")
def deriv(w, base, a, xi, eta, zeta):
    """∂u/∂ξ_a (a = 0: ξ, 1: η, 2: ζ) of the 3-component field with coefficients at ``base``."""
    if a == 0:
        p, q, r, s = base + 0, base + 9, base + 15, base + 18
        fq, fr, fs = eta, zeta, eta * zeta
    elif a == 1:
        p, q, r, s = base + 3, base + 9, base + 12, base + 18
        fq, fr, fs = xi, zeta, xi * zeta
    else:
        p, q, r, s = base + 6, base + 12, base + 15, base + 18
        fq, fr, fs = eta, xi, xi * eta
    return (w[p] + fq * w[q] + fr * w[r] + fs * w[s],
            w[p + 1] + fq * w[q + 1] + fr * w[r + 1] + fs * w[s + 1],
            w[p + 2] + fq * w[q + 2] + fr * w[r + 2] + fs * w[s + 2])


@nb.njit(cache=True, inline="always")
def add_power(w, a, xi, eta, zeta, t0, t1, t2):
    """G += the power term T · ∂v/∂ξ_a at (ξ, η, ζ) (T = (t0, t1, t2))."""
    b = CG
    if a == 0:
        p, q, r, s = b + 0, b + 9, b + 15, b + 18
        fq, fr, fs = eta, zeta, eta * zeta
    elif a == 1:
        p, q, r, s = b + 3, b + 9, b + 12, b + 18
        fq, fr, fs = xi, zeta, xi * zeta
    else:
        p, q, r, s = b + 6, b + 12, b + 15, b + 18
        fq, fr, fs = eta, xi, xi * eta
    w[p] += t0
    w[p + 1] += t1
    w[p + 2] += t2
    w[q] += fq * t0
    w[q + 1] += fq * t1
    w[q + 2] += fq * t2
    w[r] += fr * t0
    w[r + 1] += fr * t1
    w[r + 2] += fr * t2
    w[s] += fs * t0
    w[s + 1] += fs * t1
    w[s + 2] += fs * t2


@nb.njit(cache=True, inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@nb.njit(cache=True, inline="always", error_model="numpy")
def inverse(g0, g1, g2):
    """det J and the rows of J^{−1} (J's columns g0, g1, g2): row a of J^{−1} is the
    contravariant base vector g^a = (g_b × g_c)/det."""
    c0 = (g1[1] * g2[2] - g1[2] * g2[1], g1[2] * g2[0] - g1[0] * g2[2],
          g1[0] * g2[1] - g1[1] * g2[0])
    c1 = (g2[1] * g0[2] - g2[2] * g0[1], g2[2] * g0[0] - g2[0] * g0[2],
          g2[0] * g0[1] - g2[1] * g0[0])
    c2 = (g0[1] * g1[2] - g0[2] * g1[1], g0[2] * g1[0] - g0[0] * g1[2],
          g0[0] * g1[1] - g0[1] * g1[0])
    det = dot(g0, c0)
    inv = 1.0 / det
    return (det, (c0[0] * inv, c0[1] * inv, c0[2] * inv), (c1[0] * inv, c1[1] * inv, c1[2] * inv),
            (c2[0] * inv, c2[1] * inv, c2[2] * inv))


@nb.njit(cache=True, inline="always")
def jac(w, base, xi, eta, zeta):
    """The Jacobian's columns g_ξ, g_η, g_ζ at (ξ, η, ζ) of the configuration at ``base``."""
    return (deriv(w, base, 0, xi, eta, zeta), deriv(w, base, 1, xi, eta, zeta),
            deriv(w, base, 2, xi, eta, zeta))


@nb.njit(cache=True, inline="always")
def cov(w, a, b, xi, eta, zeta):
    """d_ab = ½(v_a·g_b + v_b·g_a) on the mid-step configuration at (ξ, η, ζ)."""
    ga = deriv(w, CM, a, xi, eta, zeta)
    gb = deriv(w, CM, b, xi, eta, zeta)
    va = deriv(w, CV, a, xi, eta, zeta)
    vb = deriv(w, CV, b, xi, eta, zeta)
    return 0.5 * (dot(va, gb) + dot(vb, ga))


@nb.njit(cache=True, inline="always", error_model="numpy")
def to_cartesian(r0, r1, r2, d00, d11, d22, d12, d02, d01):
    """D = J^{−T} d J^{−1}: D_ij = Σ_ab r_a,i d_ab r_b,j with r_a the rows of J^{−1}; returns
    (D11, D22, D33, D23, D13, D12)."""
    # M = d J^{-1}: row a of M = Σ_b d_ab r_b
    m0 = (d00 * r0[0] + d01 * r1[0] + d02 * r2[0], d00 * r0[1] + d01 * r1[1] + d02 * r2[1],
          d00 * r0[2] + d01 * r1[2] + d02 * r2[2])
    m1 = (d01 * r0[0] + d11 * r1[0] + d12 * r2[0], d01 * r0[1] + d11 * r1[1] + d12 * r2[1],
          d01 * r0[2] + d11 * r1[2] + d12 * r2[2])
    m2 = (d02 * r0[0] + d12 * r1[0] + d22 * r2[0], d02 * r0[1] + d12 * r1[1] + d22 * r2[1],
          d02 * r0[2] + d12 * r1[2] + d22 * r2[2])
    # D_ij = Σ_a r_a,i m_a,j
    D11 = r0[0] * m0[0] + r1[0] * m1[0] + r2[0] * m2[0]
    D22 = r0[1] * m0[1] + r1[1] * m1[1] + r2[1] * m2[1]
    D33 = r0[2] * m0[2] + r1[2] * m1[2] + r2[2] * m2[2]
    D23 = r0[1] * m0[2] + r1[1] * m1[2] + r2[1] * m2[2]
    D13 = r0[0] * m0[2] + r1[0] * m1[2] + r2[0] * m2[2]
    D12 = r0[0] * m0[1] + r1[0] * m1[1] + r2[0] * m2[1]
    return D11, D22, D33, D23, D13, D12


@nb.njit(cache=True, inline="always", error_model="numpy")
def to_contravariant(r0, r1, r2, s11, s22, s33, s23, s13, s12):
    """S = J^{−1} s J^{−T}: S^{ab} = r_a · s r_b; returns (S00, S11, S22, S12, S02, S01)."""
    t0 = (s11 * r0[0] + s12 * r0[1] + s13 * r0[2], s12 * r0[0] + s22 * r0[1] + s23 * r0[2],
          s13 * r0[0] + s23 * r0[1] + s33 * r0[2])
    t1 = (s11 * r1[0] + s12 * r1[1] + s13 * r1[2], s12 * r1[0] + s22 * r1[1] + s23 * r1[2],
          s13 * r1[0] + s23 * r1[1] + s33 * r1[2])
    t2 = (s11 * r2[0] + s12 * r2[1] + s13 * r2[2], s12 * r2[0] + s22 * r2[1] + s23 * r2[2],
          s13 * r2[0] + s23 * r2[1] + s33 * r2[2])
    return dot(r0, t0), dot(r1, t1), dot(r2, t2), dot(r1, t2), dot(r0, t2), dot(r0, t1)


@nb.njit(cache=True, error_model="numpy")
def rotation(dt, L):
    """R = (I − A)^{−1}(I + A), A = ½ dt W, W = skw L (Hughes–Winget): I + 2(A + A²)/(1 + |w|²),
    w A's axial vector. L row-major (9,)."""
    w0 = 0.25 * dt * (L[7] - L[5])  # A_32 = ½dt W_32, W_32 = ½(L_32 − L_23)
    w1 = 0.25 * dt * (L[2] - L[6])  # A_13
    w2 = 0.25 * dt * (L[3] - L[1])  # A_21
    f = 2.0 / (1.0 + w0 * w0 + w1 * w1 + w2 * w2)
    # A = [[0, −w2, w1], [w2, 0, −w0], [−w1, w0, 0]]; A² = w wᵀ − |w|² I
    n2 = w0 * w0 + w1 * w1 + w2 * w2
    R00 = 1.0 + f * (w0 * w0 - n2)
    R11 = 1.0 + f * (w1 * w1 - n2)
    R22 = 1.0 + f * (w2 * w2 - n2)
    R01 = f * (-w2 + w0 * w1)
    R10 = f * (w2 + w0 * w1)
    R02 = f * (w1 + w0 * w2)
    R20 = f * (-w1 + w0 * w2)
    R12 = f * (-w0 + w1 * w2)
    R21 = f * (w0 + w1 * w2)
    return (R00, R01, R02, R10, R11, R12, R20, R21, R22)


@nb.njit(cache=True, inline="always")
def rotate(R, s11, s22, s33, s23, s13, s12):
    """R σ Rᵀ of a symmetric stress (Voigt order of the module)."""
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = R
    # T = R σ
    T00 = R00 * s11 + R01 * s12 + R02 * s13
    T01 = R00 * s12 + R01 * s22 + R02 * s23
    T02 = R00 * s13 + R01 * s23 + R02 * s33
    T10 = R10 * s11 + R11 * s12 + R12 * s13
    T11 = R10 * s12 + R11 * s22 + R12 * s23
    T12 = R10 * s13 + R11 * s23 + R12 * s33
    T20 = R20 * s11 + R21 * s12 + R22 * s13
    T21 = R20 * s12 + R21 * s22 + R22 * s23
    T22 = R20 * s13 + R21 * s23 + R22 * s33
    return (T00 * R00 + T01 * R01 + T02 * R02, T10 * R10 + T11 * R11 + T12 * R12,
            T20 * R20 + T21 * R21 + T22 * R22, T10 * R20 + T11 * R21 + T12 * R22,
            T00 * R20 + T01 * R21 + T02 * R22, T00 * R10 + T01 * R11 + T02 * R12)


@nb.njit(cache=True, error_model="numpy")
def energy_density3(s, o, E_, nu):
    """2 × the stored energy per unit volume σ:C^{−1}:σ of row o of ``s`` (isotropic)."""
    a, b, c = s[o, 0], s[o, 1], s[o, 2]
    w = (a * a + b * b + c * c - 2.0 * nu * (a * b + b * c + a * c)) / E_
    return w + 2.0 * (1.0 + nu) * (s[o, 3] ** 2 + s[o, 4] ** 2 + s[o, 5] ** 2) / E_


@nb.njit(cache=True, error_model="numpy")
def centre_gradient(w):
    """L = ∂v/∂x at the centre of the mid-step configuration (row-major 9-tuple), its det J."""
    det, r0, r1, r2 = inverse(deriv(w, CM, 0, 0.0, 0.0, 0.0), deriv(w, CM, 1, 0.0, 0.0, 0.0),
                              deriv(w, CM, 2, 0.0, 0.0, 0.0))
    v0 = deriv(w, CV, 0, 0.0, 0.0, 0.0)
    v1 = deriv(w, CV, 1, 0.0, 0.0, 0.0)
    v2 = deriv(w, CV, 2, 0.0, 0.0, 0.0)
    # L_ij = Σ_a (v_a)_i r_a,j
    L = (v0[0] * r0[0] + v1[0] * r1[0] + v2[0] * r2[0], v0[0] * r0[1] + v1[0] * r1[1] + v2[0] * r2[1],
         v0[0] * r0[2] + v1[0] * r1[2] + v2[0] * r2[2], v0[1] * r0[0] + v1[1] * r1[0] + v2[1] * r2[0],
         v0[1] * r0[1] + v1[1] * r1[1] + v2[1] * r2[1], v0[1] * r0[2] + v1[1] * r1[2] + v2[1] * r2[2],
         v0[2] * r0[0] + v1[2] * r1[0] + v2[2] * r2[0], v0[2] * r0[1] + v1[2] * r1[1] + v2[2] * r2[1],
         v0[2] * r0[2] + v1[2] * r1[2] + v2[2] * r2[2])
    return L, det


@nb.njit(cache=True, inline="always")
def gauss(g):
    return ((G if XI_N[g] > 0 else -G), (G if ETA_N[g] > 0 else -G),
            (G if ZETA_N[g] > 0 else -G))


@nb.njit(cache=True, error_model="numpy")
def hex_trial(w, sig, T, h, dt, lam, mu, vol):
    """The eight trial stresses of hex h (σ^n in sig rows 8h …, trial into T, mid-step volumes
    ½(det J^{n+½} + det J^{n+1}) into vol); False if a Jacobian is not positive."""
    L, detc = centre_gradient(w)
    ok = detc > 0.0
    dil3m = line_dilatation(w, -G) / 3.0
    dil3p = line_dilatation(w, G) / 3.0
    R = rotation(dt, L)
    # the shears at their sampling points (module docstring): index 0 at −G, 1 at +G
    d12m = cov(w, 0, 1, 0.0, 0.0, -G)
    d12p = cov(w, 0, 1, 0.0, 0.0, G)
    d02m = cov(w, 0, 2, 0.0, -G, 0.0)
    d02p = cov(w, 0, 2, 0.0, G, 0.0)
    d12s_m = cov(w, 1, 2, -G, 0.0, 0.0)
    d12s_p = cov(w, 1, 2, G, 0.0, 0.0)
    for g in range(8):
        xi, eta, zeta = gauss(g)
        g0, g1, g2 = jac(w, CM, xi, eta, zeta)
        v0 = deriv(w, CV, 0, xi, eta, zeta)
        v1 = deriv(w, CV, 1, xi, eta, zeta)
        v2 = deriv(w, CV, 2, xi, eta, zeta)
        detm, r0, r1, r2 = inverse(g0, g1, g2)
        dxe = d12p if zeta > 0 else d12m  # d_ξη at (0, 0, ζ_g)
        dxz = d02p if eta > 0 else d02m  # d_ξζ at (0, η_g, 0)
        dez = d12s_p if xi > 0 else d12s_m  # d_ηζ at (ξ_g, 0, 0)
        D11, D22, D33, D23, D13, D12 = to_cartesian(r0, r1, r2, dot(v0, g0), dot(v1, g1),
                                                    dot(v2, g2), dez, dxz, dxe)
        tr3 = (D11 + D22 + D33) / 3.0
        dil3 = dil3p if zeta > 0 else dil3m
        e11 = (D11 - tr3 + dil3) * dt
        e22 = (D22 - tr3 + dil3) * dt
        e33 = (D33 - tr3 + dil3) * dt
        o = 8 * h + g
        s11, s22, s33, s23, s13, s12 = rotate(R, sig[o, 0], sig[o, 1], sig[o, 2], sig[o, 3],
                                              sig[o, 4], sig[o, 5])
        ltr = lam * (e11 + e22 + e33)
        T[o, 0] = s11 + ltr + 2.0 * mu * e11
        T[o, 1] = s22 + ltr + 2.0 * mu * e22
        T[o, 2] = s33 + ltr + 2.0 * mu * e33
        T[o, 3] = s23 + 2.0 * mu * D23 * dt
        T[o, 4] = s13 + 2.0 * mu * D13 * dt
        T[o, 5] = s12 + 2.0 * mu * D12 * dt
        detn = inverse(deriv(w, CN, 0, xi, eta, zeta), deriv(w, CN, 1, xi, eta, zeta),
                       deriv(w, CN, 2, xi, eta, zeta))[0]
        vol[o] = 0.5 * (detm + detn)
        ok = ok and detm > 0.0 and detn > 0.0
    enhance_thickness_strain(w, T, h, vol, lam, mu)
    return ok


@nb.njit(cache=True, error_model="numpy")
def enhance_thickness_strain(w, T, h, vol, lam, mu):
    """The enhanced thickness strain (module docstring): Δε += Δα ζ n⊗n at every point, n the
    unit thickness direction g_ζ/|g_ζ| at the centre, Δα such that Σ_g ζ_g V_g σ_nn,g = 0 with
    the elastic stiffness (an explicit EAS: the residual a plastic return leaves is taken up in
    the next step)."""
    n0, n1, n2 = deriv(w, CM, 2, 0.0, 0.0, 0.0)
    nn = 1.0 / math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    n0 *= nn
    n1 *= nn
    n2 *= nn
    s1 = 0.0
    s2 = 0.0
    for g in range(8):
        z = G if ZETA_N[g] > 0 else -G
        o = 8 * h + g
        snn = (n0 * n0 * T[o, 0] + n1 * n1 * T[o, 1] + n2 * n2 * T[o, 2]
               + 2.0 * (n1 * n2 * T[o, 3] + n0 * n2 * T[o, 4] + n0 * n1 * T[o, 5]))
        s1 += z * vol[o] * snn
        s2 += z * z * vol[o]
    da = -s1 / (s2 * (lam + 2.0 * mu))
    for g in range(8):
        a = da * (G if ZETA_N[g] > 0 else -G)
        o = 8 * h + g
        la = lam * a
        ma = 2.0 * mu * a
        T[o, 0] += la + ma * n0 * n0
        T[o, 1] += la + ma * n1 * n1
        T[o, 2] += la + ma * n2 * n2
        T[o, 3] += ma * n1 * n2
        T[o, 4] += ma * n0 * n2
        T[o, 5] += ma * n0 * n1


@nb.njit(cache=True, error_model="numpy")
def hex_forces(w, T, h, FH):
    """FH[h] = the nodal forces (f_x, f_y, f_z of nodes 0 … 7) of the stresses T rows 8h … on
    x^{n+1} (the power of the module docstring)."""
    for i in range(21):
        w[CG + i] = 0.0
    s12m = 0.0
    s12p = 0.0
    s02m = 0.0
    s02p = 0.0
    s12sm = 0.0
    s12sp = 0.0
    pm = 0.0
    pp = 0.0
    for g in range(8):
        xi, eta, zeta = gauss(g)
        g0, g1, g2 = jac(w, CN, xi, eta, zeta)
        det, r0, r1, r2 = inverse(g0, g1, g2)
        o = 8 * h + g
        p = (T[o, 0] + T[o, 1] + T[o, 2]) / 3.0
        S00, S11, S22, S12, S02, S01 = to_contravariant(r0, r1, r2, T[o, 0] - p, T[o, 1] - p,
                                                        T[o, 2] - p, T[o, 3], T[o, 4], T[o, 5])
        if zeta > 0:
            pp += p * det
        else:
            pm += p * det
        # the normal terms at the point: S^{aa} det g_a · v_a
        add_power(w, 0, xi, eta, zeta, S00 * det * g0[0], S00 * det * g0[1], S00 * det * g0[2])
        add_power(w, 1, xi, eta, zeta, S11 * det * g1[0], S11 * det * g1[1], S11 * det * g1[2])
        add_power(w, 2, xi, eta, zeta, S22 * det * g2[0], S22 * det * g2[1], S22 * det * g2[2])
        if zeta > 0:
            s12p += S01 * det
        else:
            s12m += S01 * det
        if eta > 0:
            s02p += S02 * det
        else:
            s02m += S02 * det
        if xi > 0:
            s12sp += S12 * det
        else:
            s12sm += S12 * det
    # the shears at their sampling points: S^{ab} (v_a·g_b + v_b·g_a)
    shear_power(w, 0, 1, 0.0, 0.0, -G, s12m)
    shear_power(w, 0, 1, 0.0, 0.0, G, s12p)
    shear_power(w, 0, 2, 0.0, -G, 0.0, s02m)
    shear_power(w, 0, 2, 0.0, G, 0.0, s02p)
    shear_power(w, 1, 2, -G, 0.0, 0.0, s12sm)
    shear_power(w, 1, 2, G, 0.0, 0.0, s12sp)
    # the pressure on the thickness line's dilatation: Σ_g p_g V_g tr D(0, 0, ζ_g)
    pressure_power(w, -G, pm)
    pressure_power(w, G, pp)
    # f_I = ⅛ Σ_k h_k(I) G_k
    for i in range(8):
        for d in range(3):
            f = (XI_N[i] * w[CG + d] + ETA_N[i] * w[CG + 3 + d] + ZETA_N[i] * w[CG + 6 + d]
                 + XI_N[i] * ETA_N[i] * w[CG + 9 + d] + ETA_N[i] * ZETA_N[i] * w[CG + 12 + d]
                 + XI_N[i] * ZETA_N[i] * w[CG + 15 + d]
                 + XI_N[i] * ETA_N[i] * ZETA_N[i] * w[CG + 18 + d])
            FH[h, 3 * i + d] = 0.125 * f


@nb.njit(cache=True, error_model="numpy")
def line_dilatation(w, zeta):
    """tr D = Σ_a g^a · v_a at (0, 0, ζ) of the mid-step configuration."""
    det, r0, r1, r2 = inverse(deriv(w, CM, 0, 0.0, 0.0, zeta), deriv(w, CM, 1, 0.0, 0.0, zeta),
                              deriv(w, CM, 2, 0.0, 0.0, zeta))
    return (dot(r0, deriv(w, CV, 0, 0.0, 0.0, zeta)) + dot(r1, deriv(w, CV, 1, 0.0, 0.0, zeta))
            + dot(r2, deriv(w, CV, 2, 0.0, 0.0, zeta)))


@nb.njit(cache=True, error_model="numpy")
def pressure_power(w, zeta, P):
    """G += P tr D(0, 0, ζ) on x^{n+1}: P g^a · v_a for a = ξ, η, ζ."""
    det, c0, c1, c2 = inverse(deriv(w, CN, 0, 0.0, 0.0, zeta), deriv(w, CN, 1, 0.0, 0.0, zeta),
                              deriv(w, CN, 2, 0.0, 0.0, zeta))
    add_power(w, 0, 0.0, 0.0, zeta, P * c0[0], P * c0[1], P * c0[2])
    add_power(w, 1, 0.0, 0.0, zeta, P * c1[0], P * c1[1], P * c1[2])
    add_power(w, 2, 0.0, 0.0, zeta, P * c2[0], P * c2[1], P * c2[2])


@nb.njit(cache=True)
def shear_power(w, a, b, xi, eta, zeta, S):
    """G += S (v_a·g_b + v_b·g_a) at (ξ, η, ζ) on x^{n+1}."""
    ga = deriv(w, CN, a, xi, eta, zeta)
    gb = deriv(w, CN, b, xi, eta, zeta)
    add_power(w, a, xi, eta, zeta, S * gb[0], S * gb[1], S * gb[2])
    add_power(w, b, xi, eta, zeta, S * ga[0], S * ga[1], S * ga[2])


@nb.njit(cache=True, error_model="numpy")
def one_hex(x, v, hexes, mat, mtab, mcon, law, sig, hist, scr, dt, last, h):
    """Hex h's step (:func:`hex_elements`); writes only its own rows of sig, hist and scr
    (a separate, not inlined function: numba's parallel analysis stays out of its tuples)."""
    w = scr.W[h]
    k = mat[h]
    if last:
        for d in range(3):
            coefficients(w, CN, x, hexes, h, d, dt, v)  # x^n
        ee = 0.0
        for g in range(8):
            xi, eta, zeta = gauss(g)
            det = inverse(deriv(w, CN, 0, xi, eta, zeta), deriv(w, CN, 1, xi, eta, zeta),
                          deriv(w, CN, 2, xi, eta, zeta))[0]
            ee += 0.5 * det * energy_density3(sig, 8 * h + g, mtab[k, E], mtab[k, NU])
        scr.EE[h] = ee
    for d in range(3):
        coefficients(w, CM, x, hexes, h, d, 0.5 * dt, v)
        coefficients(w, CV, v, hexes, h, d, 0.0, v)
        coefficients(w, CN, x, hexes, h, d, 0.0, v)
    T = scr.T
    ok = hex_trial(w, sig, T, h, dt, mcon[k, K_LAM], mcon[k, K_MU], scr.VOL)
    scr.OK[h] = ok
    dp = 0.0
    dv = 0.0
    if ok:
        dp, dv = returns(T, scr.VOL, hist, h, law[k], mtab, mcon, k)
        hex_forces(w, T, h, scr.FH)
        for g in range(8):
            for c in range(N_SIG):
                sig[8 * h + g, c] = T[8 * h + g, c]
    scr.DP[h] = dp
    scr.DV[h] = dv


@nb.njit(cache=True, parallel=True, error_model="numpy")
def hex_elements(x, v, hexes, mat, mtab, mcon, law, sig, hist, scr, dt, last):
    """The element loop of one step after the node update (x = x^{n+1}, v = v^{n+1/2}): every
    Gauss point's stress and history, each hex's nodal forces into scr.FH, its plastic and viscous
    dissipation into scr.DP, scr.DV and (``last``) the elastic energy of σ^n on x^n into scr.EE.
    Returns the first inverted hex (−1: none). Each hex writes only its own rows: threads give
    the same bits (the forces are summed per node afterwards, :func:`gather_forces`)."""
    nh = hexes.shape[0]
    for h in nb.prange(nh):
        one_hex(x, v, hexes, mat, mtab, mcon, law, sig, hist, scr, dt, last, h)
    for h in range(nh):
        if not scr.OK[h]:
            return h
    return -1


@nb.njit(cache=True, parallel=True)
def gather_forces(f_int, FH, node_ptr, node_ref):
    """f_int[n] = Σ of FH over the (hex, local node) entries of node n in CSR order
    (``node_ref`` = 3 × (8h + i)): a fixed order, whatever the threads."""
    for n in nb.prange(f_int.shape[0]):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        for j in range(node_ptr[n], node_ptr[n + 1]):
            r = node_ref[j]
            h = r // 24
            c = r - 24 * h
            fx += FH[h, c]
            fy += FH[h, c + 1]
            fz += FH[h, c + 2]
        f_int[n, 0] = fx
        f_int[n, 1] = fy
        f_int[n, 2] = fz


@nb.njit(cache=True)
def point_volumes(x, hexes, out):
    """V_g = det J_g (weight 1) of every Gauss point on x, into out (8 Nh,)."""
    w = np.empty(N_W)
    z = np.zeros_like(x)
    for h in range(hexes.shape[0]):
        for d in range(3):
            coefficients(w, CN, x, hexes, h, d, 0.0, z)
        for g in range(8):
            xi, eta, zeta = gauss(g)
            out[8 * h + g] = inverse(deriv(w, CN, 0, xi, eta, zeta), deriv(w, CN, 1, xi, eta, zeta),
                                     deriv(w, CN, 2, xi, eta, zeta))[0]


@nb.njit(cache=True)
def hex_critical_dt(x, hexes, mat, mtab, vol0, foam_strain):
    """min over hexes of DT_FACTOR · V/(largest face area)/c_p on ``x`` (V: Σ_g V_g), the density
    ρ_0 V_0/V; hexes of a law that crushes are taken compressed by ``foam_strain``."""
    nh = hexes.shape[0]
    vols = np.empty(8 * nh)
    point_volumes(x, hexes, vols)
    best = 1e300
    for h in range(nh):
        amax = 0.0
        for f in range(6):
            amax = max(amax, face_area(x, hexes, h, f))
        V = 0.0
        V0 = 0.0
        for g in range(8):
            V += vols[8 * h + g]
            V0 += vol0[8 * h + g]
        if V <= 0.0:
            return 0.0
        k = mat[h]
        E_ = mtab[k, E]
        nu = mtab[k, NU]
        rho = mtab[k, RHO] * V0 / V
        cp = math.sqrt(E_ * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))
        dte = DT_FACTOR * V / amax / cp
        if int(mtab[k, KIND]) == FOAM_ID and foam_strain > 0.0:
            dte *= math.sqrt(1.0 - foam_strain)
        best = min(best, dte)
    return best


# the six faces of a hex, outward normals for a positive Jacobian (nodes counter-clockwise seen
# from outside)
FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                  [3, 0, 4, 7]], dtype=np.int64)


@nb.njit(cache=True)
def face_area(x, hexes, h, f):
    """Area of face f of hex h (half the cross product of its diagonals' norm)."""
    a = hexes[h, FACES[f, 0]]
    b = hexes[h, FACES[f, 1]]
    c = hexes[h, FACES[f, 2]]
    d = hexes[h, FACES[f, 3]]
    p0 = x[c, 0] - x[a, 0]
    p1 = x[c, 1] - x[a, 1]
    p2 = x[c, 2] - x[a, 2]
    q0 = x[d, 0] - x[b, 0]
    q1 = x[d, 1] - x[b, 1]
    q2 = x[d, 2] - x[b, 2]
    return 0.5 * math.sqrt((p1 * q2 - p2 * q1) ** 2 + (p2 * q0 - p0 * q2) ** 2
                           + (p0 * q1 - p1 * q0) ** 2)

