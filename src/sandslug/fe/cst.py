"""The constant-strain triangle (CST) in plane strain: geometry, kinematics, rotation, forces.

Small inline numba pieces of the element loop of :mod:`sandslug.fe.solver` (and of its
critical dt and energies); each keeps the floating-point operation order of the fused loop it
came from. Nodes of a triangle are counter-clockwise (``mesh.py``); b_a, c_a are the usual CST
shape-function derivatives times 2A.
"""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True, inline="always")
def element_nodes(x, tri, e):
    """Node indices and coordinates of triangle e on configuration x."""
    n1 = tri[e, 0]
    n2 = tri[e, 1]
    n3 = tri[e, 2]
    return n1, n2, n3, x[n1, 0], x[n1, 1], x[n2, 0], x[n2, 1], x[n3, 0], x[n3, 1]


@nb.njit(cache=True, inline="always")
def element_gather(x, v, tri, e):
    """Node indices, velocities and coordinates of triangle e (the velocities are loaded first:
    the order the element loop is fastest with)."""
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
    return n1, n2, n3, v1x, v1y, v2x, v2y, v3x, v3y, x1, y1, x2, y2, x3, y3


@nb.njit(cache=True, inline="always")
def area2(x1, y1, x2, y2, x3, y3):
    """Twice the signed area of a triangle (> 0: counter-clockwise)."""
    return (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1)


@nb.njit(cache=True, inline="always", error_model="numpy")
def velocity_gradient(x1, y1, x2, y2, x3, y3, v1x, v1y, v2x, v2y, v3x, v3y, half):
    """L = ∂v/∂x of the CST on the mid-step configuration x − (dt/2) v, and its 2A there."""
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
    return L11, L12, L21, L22, a2m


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


@nb.njit(cache=True, inline="always")
def hughes_winget(s11, s22, s12, dt, L12, L21):
    """The in-plane stress rotated by R = (I − dt W/2)^{−1}(I + dt W/2), W_12 = (L12 − L21)/2
    (σ_33 is unchanged)."""
    cc, ss, csn = spin_rotation(dt, L12, L21)
    return rotate(s11, s22, s12, cc, ss, csn)


@nb.njit(cache=True, inline="always")
def area_before(x1, y1, x2, y2, x3, y3, v1x, v1y, v2x, v2y, v3x, v3y, dt):
    """The element's area on x^n = x^{n+1} − dt v^{n+1/2}."""
    return 0.5 * ((x2 - dt * v2x - x1 + dt * v1x) * (y3 - dt * v3y - y1 + dt * v1y)
                  - (x3 - dt * v3x - x1 + dt * v1x) * (y2 - dt * v2y - y1 + dt * v1y))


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
