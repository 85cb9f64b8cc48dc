"""The 3×3 algebra of the hexahedron (hex.py): vectors as 3-tuples, the inverse of the Jacobian
by its rows, covariant ↔ Cartesian tensors, and the Hughes–Winget rotation of a stress
(σ11, σ22, σ33, σ23, σ13, σ12). Scalars and tuples only: inlined into the SIMD passes."""

from __future__ import annotations

import numba as nb

@nb.njit(cache=True, inline="always")
def scale(a, v):
    return (a * v[0], a * v[1], a * v[2])


@nb.njit(cache=True, inline="always")
def plus(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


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


@nb.njit(cache=True, inline="always", error_model="numpy")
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
