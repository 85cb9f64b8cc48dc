"""O(N) neighbour search: a cell grid builds a Verlet pair list with a skin.

The list holds every pair (i < j) closer than r_i + r_j + skin, ordered by i, then j. It is
rebuilt when the discs have moved far enough that a pair outside the list could touch
(:func:`needs_rebuild`); the tangential spring of each pair survives the rebuild (:func:`build_pairs`
merges the old list into the new one).

Displacement criterion: for any constant vector c, a pair's separation changes by at most
|Δx_i − c| + |Δx_j − c|. With c the centre of the bounding box of all displacements since the last
build, the list stays valid while the half-diagonal of that box is below skin/2. A slug translating
as a whole therefore does not trigger rebuilds; only relative motion does.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def displacement_halfdiag(x, x_ref):
    """Half-diagonal of the bounding box of the displacements x − x_ref (see module doc)."""
    n = x.shape[0]
    if n == 0:
        return 0.0
    lo0 = hi0 = x[0, 0] - x_ref[0, 0]
    lo1 = hi1 = x[0, 1] - x_ref[0, 1]
    for i in range(1, n):
        d0 = x[i, 0] - x_ref[i, 0]
        d1 = x[i, 1] - x_ref[i, 1]
        if d0 < lo0:
            lo0 = d0
        elif d0 > hi0:
            hi0 = d0
        if d1 < lo1:
            lo1 = d1
        elif d1 > hi1:
            hi1 = d1
    return 0.5 * math.sqrt((hi0 - lo0) ** 2 + (hi1 - lo1) ** 2)


@njit(cache=True)
def build_pairs(x, r, skin, periodic, width, old_pi, old_pj, old_xi):
    """New pair list (pi, pj, xi) for positions x; xi carries old tangential springs over.

    Cells of size ≥ 2 r_max + skin over the discs' bounding box (x_1 ∈ [0, width) when periodic,
    positions must already be wrapped); the number of cells is capped at ~4N so that a few discs
    flying far away cannot blow up the grid.
    """
    n = x.shape[0]
    cs = 2.0 * (r.max() if n > 0 else 0.0) + skin
    if n == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.float64)
    xmin = x[:, 0].min()
    xmax = x[:, 0].max()
    ymin = x[:, 1].min()
    ymax = x[:, 1].max()
    if periodic:
        xmin = 0.0
        nx = max(1, int(width / cs))
        csx = width / nx
    else:
        nx = int((xmax - xmin) / cs) + 1
        csx = cs
    csy = cs
    ny = int((ymax - ymin) / csy) + 1
    cap = 4 * n + 64
    while nx * ny > cap:
        if periodic or nx <= ny:
            csy *= 2.0
            ny = int((ymax - ymin) / csy) + 1
        else:
            csx *= 2.0
            nx = int((xmax - xmin) / csx) + 1
    ncell = nx * ny
    cell = np.empty(n, np.int64)
    count = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        cx = int((x[i, 0] - xmin) / csx)
        if cx >= nx:
            cx = nx - 1
        if cx < 0:
            cx = 0
        cy = int((x[i, 1] - ymin) / csy)
        if cy >= ny:
            cy = ny - 1
        c = cy * nx + cx
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    start = count.copy()
    order = np.empty(n, np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    # x-offsets of neighbour cells (deduplicated when a periodic row has < 3 cells)
    if periodic and nx == 1:
        offs = np.array([0])
    elif periodic and nx == 2:
        offs = np.array([0, 1])
    else:
        offs = np.array([-1, 0, 1])
    # old list: start index of each i (sorted by i then j)
    old_start = np.full(n + 1, old_pi.shape[0], np.int64)
    for k in range(old_pi.shape[0] - 1, -1, -1):
        old_start[old_pi[k]] = k
    for i in range(n - 1, -1, -1):
        if old_start[i] > old_start[i + 1]:
            old_start[i] = old_start[i + 1]
    capacity = max(16, 4 * n)
    pi = np.empty(capacity, np.int64)
    pj = np.empty(capacity, np.int64)
    xi = np.zeros(capacity, np.float64)
    buf = np.empty(64, np.int64)
    npair = 0
    for i in range(n):
        c = cell[i]
        cx = c % nx
        cy = c // nx
        nb = 0
        for oy in range(-1, 2):
            yy = cy + oy
            if yy < 0 or yy >= ny:
                continue
            for o in offs:
                xx = cx + o
                if periodic:
                    xx = xx % nx
                elif xx < 0 or xx >= nx:
                    continue
                cc = yy * nx + xx
                for s in range(start[cc], start[cc + 1]):
                    j = order[s]
                    if j <= i:
                        continue
                    dx = x[i, 0] - x[j, 0]
                    dy = x[i, 1] - x[j, 1]
                    if periodic:
                        dx -= width * np.rint(dx / width)
                    rc = r[i] + r[j] + skin
                    if dx * dx + dy * dy < rc * rc:
                        if nb == buf.shape[0]:
                            nbuf = np.empty(2 * nb, np.int64)
                            nbuf[:nb] = buf
                            buf = nbuf
                        buf[nb] = j
                        nb += 1
        # sort this disc's neighbours (insertion sort: short lists)
        for a in range(1, nb):
            key = buf[a]
            b = a - 1
            while b >= 0 and buf[b] > key:
                buf[b + 1] = buf[b]
                b -= 1
            buf[b + 1] = key
        if npair + nb > pi.shape[0]:
            newcap = max(2 * pi.shape[0], npair + nb)
            t1 = np.empty(newcap, np.int64)
            t2 = np.empty(newcap, np.int64)
            t3 = np.zeros(newcap, np.float64)
            t1[:npair] = pi[:npair]
            t2[:npair] = pj[:npair]
            t3[:npair] = xi[:npair]
            pi, pj, xi = t1, t2, t3
        # merge with the old list of i to carry tangential springs over
        ko = old_start[i]
        kend = old_start[i + 1]
        for a in range(nb):
            j = buf[a]
            while ko < kend and old_pj[ko] < j:
                ko += 1
            pi[npair] = i
            pj[npair] = j
            if ko < kend and old_pj[ko] == j:
                xi[npair] = old_xi[ko]
            else:
                xi[npair] = 0.0
            npair += 1
    return pi[:npair].copy(), pj[:npair].copy(), xi[:npair].copy()


@njit(cache=True)
def all_pairs(n):
    """Every pair i < j (for brute-force checks)."""
    npair = n * (n - 1) // 2
    pi = np.empty(npair, np.int64)
    pj = np.empty(npair, np.int64)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            pi[k] = i
            pj[k] = j
            k += 1
    return pi, pj
