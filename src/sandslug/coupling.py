"""Disc ↔ FE-surface contact (paper §3.1, "Coupling of the discrete and finite element
calculations").

The structure's top surface is the polyline through its top nodes ``top`` (ordered along x_1);
segment k joins nodes top[k] and top[k+1], and along it the CST shape functions reduce to linear
interpolation. For a disc of centre p and radius R, the contact point on segment k is the closest
point c = a + s (b − a), the normal n = (p − c)/|p − c| points into the disc and the overlap is
δ_n = R − |p − c| (the paper's δ_n = r − D/2 with the sign of paper-notes C9). The forces are those
of Eqs (3.1)–(3.2) with m_eff = m_p (a disc against the plate), in the same conventions as the
disc–wall contact of :mod:`sandslug.dem.contact`:

* F_n = K_n δ + β √(K_n m_p) δ̇, δ̇ = −(v_p − v_c)·n, v_c = (1 − s) v_a + s v_b (shape functions);
* tangential spring K_s with history, capped at μ|F_n|; slip rate (v_p − v_c)·t − ω R, t = (−n_2, n_1);
* the disc receives F = F_n n + F_s t and torque −R F_s; nodes a and b receive −(1 − s) F and −s F,
  so the coupling conserves linear momentum exactly.

Ownership of contact points, so that a flat surface gives each disc one contact: a segment owns the
points whose projection parameter lies in [0, 1); a vertex (s clamped) is owned by the segment after
it only when the disc lies in the vertex's own cone (convex corner), or at the surface's ends. In a
concave corner a disc touches both segments, which is right. Each disc keeps one tangential spring
for the structure (its deepest contact carries it; a second, concave-corner contact is frictionless)
— the face sheet stays nearly flat, so this is the usual case of one contact.
"""

from __future__ import annotations

import math

from numba import njit

from .dem.contact import tangential_spring


@njit(cache=True, inline="always")
def _proj(px, py, ax, ay, bx, by):
    ex = bx - ax
    ey = by - ay
    L2 = ex * ex + ey * ey
    return ((px - ax) * ex + (py - ay) * ey) / L2


@njit(cache=True, inline="always")
def _segment_contact(px, py, R, k, nseg, top, xn):
    """Disc (px, py, R) against segment k, with the ownership rules of the module docstring.
    Returns (in contact, s, n_x, n_y, δ)."""
    a = top[k]
    b = top[k + 1]
    ax = xn[a, 0]
    ay = xn[a, 1]
    bx = xn[b, 0]
    by = xn[b, 1]
    s = _proj(px, py, ax, ay, bx, by)
    if s >= 1.0 and k < nseg - 1:
        return False, 0.0, 0.0, 0.0, 0.0  # owned by the next segment (its start vertex)
    if s < 0.0 and k > 0:
        pa = top[k - 1]  # vertex a: owned here only in its own cone (convex corner)
        if _proj(px, py, xn[pa, 0], xn[pa, 1], ax, ay) < 1.0:
            return False, 0.0, 0.0, 0.0, 0.0
    sc = min(max(s, 0.0), 1.0)
    dx = px - (ax + sc * (bx - ax))
    dy = py - (ay + sc * (by - ay))
    d = math.sqrt(dx * dx + dy * dy)
    delta = R - d
    if delta <= 0.0 or d == 0.0:
        return False, 0.0, 0.0, 0.0, 0.0
    return True, sc, dx / d, dy / d, delta


@njit(cache=True)
def surface_forces(xd, vd, wd, r, m, xs_hist, top, xn, vn, kn, ks, beta, mu, dt, fd, tqd, fnode,
                   out):
    """Add disc–surface contact forces into the discs' ``fd``, ``tqd`` and the nodes' ``fnode``.

    ``xs_hist`` (N,) tangential spring of each disc against the surface (reset when out of
    contact). ``out`` (4,) receives (F_1, F_2) on the structure, the number of contacts and the
    power dissipated by the normal dashpots. Velocities as given (half-step velocities of the
    explicit schemes). Returns nothing; arrays are updated in place.
    """
    nseg = top.shape[0] - 1
    ymax = -1e300
    mono = True
    for k in range(top.shape[0]):
        nd = top[k]
        if xn[nd, 1] > ymax:
            ymax = xn[nd, 1]
        if k > 0 and xn[nd, 0] <= xn[top[k - 1], 0]:
            mono = False
    F1 = 0.0
    F2 = 0.0
    ncont = 0
    pdamp = 0.0
    espring = 0.0
    for i in range(xd.shape[0]):
        px = xd[i, 0]
        py = xd[i, 1]
        R = r[i]
        if py - R > ymax:
            xs_hist[i] = 0.0
            continue
        # candidate segments: those whose x-range meets [px − R, px + R]
        k0 = 0
        k1 = nseg - 1
        if mono:
            lo = 0
            hi = nseg  # first node index with x >= px - R
            while lo < hi:
                mid = (lo + hi) // 2
                if xn[top[mid], 0] < px - R:
                    lo = mid + 1
                else:
                    hi = mid
            k0 = max(lo - 1, 0)
            lo2 = k0
            hi2 = nseg
            while lo2 < hi2:  # first node index with x > px + R
                mid = (lo2 + hi2) // 2
                if xn[top[mid], 0] <= px + R:
                    lo2 = mid + 1
                else:
                    hi2 = mid
            k1 = min(lo2, nseg - 1)
        best = -1.0
        bk = -1
        # first pass: find the contacts and the deepest one
        for k in range(k0, k1 + 1):
            ok, sc, nx, ny, delta = _segment_contact(px, py, R, k, nseg, top, xn)
            if ok and delta > best:
                best = delta
                bk = k
        if bk < 0:
            xs_hist[i] = 0.0
            continue
        # second pass: apply every contact (spring history on the deepest)
        for k in range(k0, k1 + 1):
            ok, sc, nx, ny, delta = _segment_contact(px, py, R, k, nseg, top, xn)
            if not ok:
                continue
            a = top[k]
            b = top[k + 1]
            tx = -ny
            ty = nx
            vcx = (1.0 - sc) * vn[a, 0] + sc * vn[b, 0]
            vcy = (1.0 - sc) * vn[a, 1] + sc * vn[b, 1]
            rvx = vd[i, 0] - vcx
            rvy = vd[i, 1] - vcy
            ddelta = -(rvx * nx + rvy * ny)
            cdamp = beta * math.sqrt(kn * m[i])
            fn = kn * delta + cdamp * ddelta  # Eq. (3.1), m_eff = m_p
            pdamp += cdamp * ddelta * ddelta
            espring += 0.5 * kn * delta * delta
            ft = 0.0
            if k == bk:
                vt = rvx * tx + rvy * ty - wd[i] * R
                ft, xs = tangential_spring(xs_hist[i], vt, dt, ks, mu, fn)  # Eq. (3.2)
                xs_hist[i] = xs
                espring += 0.5 * ks * xs * xs
            fx = fn * nx + ft * tx
            fy = fn * ny + ft * ty
            fd[i, 0] += fx
            fd[i, 1] += fy
            tqd[i] -= R * ft
            fnode[a, 0] -= (1.0 - sc) * fx
            fnode[a, 1] -= (1.0 - sc) * fy
            fnode[b, 0] -= sc * fx
            fnode[b, 1] -= sc * fy
            F1 -= fx
            F2 -= fy
            ncont += 1
    out[0] = F1
    out[1] = F2
    out[2] = ncont
    out[3] = pdamp
    out[4] = espring
