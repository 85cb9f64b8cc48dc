"""O(N) neighbour search of spheres: a 3D cell grid builds the Verlet list of contact records.

The list holds every pair (i < j) closer than r_i + r_j + skin, and, with mirror planes, every
(i, image of j) as close (any j, i itself too), sorted by (i, j, img). It is built in two parallel
passes over the spheres (count, then fill at each sphere's offset), so its order and content do
not depend on the number of threads; the tangential spring of each record survives a rebuild
(merged from the old list by key).

Displacement criterion (as :mod:`.neighbours`): the list stays valid while the half-diagonal of
the bounding box of all displacements since the build is below skin/2; with mirror planes the box
also holds the reflected displacements, which bounds the images' relative motion too.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .arrays3d import Pairs3


class Grid(NamedTuple):
    """Cells of the list build: cell (N,) of each sphere; order, start: spheres by cell (CSR);
    n (3,) cells per axis, cs (3,) cell sizes, lo (3,) the grid's corner; offs (3, 3) the
    neighbour offsets per axis and noff (3,) how many of them (fewer for a periodic axis of 1 or
    2 cells); per (3,) 1 where an axis is periodic."""

    cell: np.ndarray
    order: np.ndarray
    start: np.ndarray
    n: np.ndarray
    cs: np.ndarray
    lo: np.ndarray
    offs: np.ndarray
    noff: np.ndarray
    per: np.ndarray


@njit(cache=True)
def displacement_halfdiag3(x, x_ref, mirror_x, mirror_y):
    """Half-diagonal of the bounding box of x − x_ref (and of its reflections across the mirror
    planes): see the module docstring."""
    n = x.shape[0]
    if n == 0:
        return 0.0
    lo = np.empty(3)
    hi = np.empty(3)
    for a in range(3):
        lo[a] = hi[a] = x[0, a] - x_ref[0, a]
    for i in range(1, n):
        for a in range(3):
            d = x[i, a] - x_ref[i, a]
            if d < lo[a]:
                lo[a] = d
            elif d > hi[a]:
                hi[a] = d
    if mirror_x:
        m = max(abs(lo[0]), abs(hi[0]))
        lo[0], hi[0] = -m, m
    if mirror_y:
        m = max(abs(lo[1]), abs(hi[1]))
        lo[1], hi[1] = -m, m
    return 0.5 * math.sqrt((hi[0] - lo[0]) ** 2 + (hi[1] - lo[1]) ** 2 + (hi[2] - lo[2]) ** 2)


@njit(cache=True)
def make_grid(x, r, box):
    """The cell grid of the spheres (cells ≥ 2 r_max + skin, at most ~4N of them)."""
    n = x.shape[0]
    cs0 = 2.0 * r.max() + box.skin
    lo = np.empty(3)
    hi = np.empty(3)
    for a in range(3):
        lo[a] = x[:, a].min()
        hi[a] = x[:, a].max()
    per = np.zeros(3, np.int64)
    length = np.zeros(3)
    if box.periodic_x:
        per[0] = 1
        length[0] = box.lx
        lo[0] = 0.0
    if box.periodic_y:
        per[1] = 1
        length[1] = box.ly
        lo[1] = 0.0
    if box.mirror_x:
        lo[0] = min(lo[0], 0.0)
    if box.mirror_y:
        lo[1] = min(lo[1], 0.0)
    cs = np.full(3, cs0)
    nc = np.empty(3, np.int64)
    for a in range(3):
        if per[a]:
            nc[a] = max(1, int(length[a] / cs[a]))
            cs[a] = length[a] / nc[a]
        else:
            nc[a] = int((hi[a] - lo[a]) / cs[a]) + 1
    cap = 4 * n + 64
    while nc[0] * nc[1] * nc[2] > cap:
        a = 0
        for b in range(1, 3):
            if nc[b] > nc[a]:
                a = b
        cs[a] *= 2.0
        if per[a]:
            nc[a] = max(1, int(length[a] / cs[a]))
            cs[a] = length[a] / nc[a]
        else:
            nc[a] = int((hi[a] - lo[a]) / cs[a]) + 1
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, np.int64)
    count = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        c = 0
        for a in range(2, -1, -1):
            q = int((x[i, a] - lo[a]) / cs[a])
            q = min(max(q, 0), nc[a] - 1)
            c = c * nc[a] + q
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    order = np.empty(n, np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    offs = np.zeros((3, 3), np.int64)
    noff = np.empty(3, np.int64)
    for a in range(3):
        if per[a] and nc[a] == 1:
            noff[a] = 1
        elif per[a] and nc[a] == 2:
            noff[a] = 2
            offs[a, 1] = 1
        else:
            noff[a] = 3
            offs[a, 0], offs[a, 1], offs[a, 2] = -1, 0, 1
    return Grid(cell, order, count, nc, cs, lo, offs, noff, per)


@njit(cache=True)
def _candidates(i, img, x, r, box, start, order, gi, gf, rmax, out_key, k0, write):
    """The records (j, img) of sphere i for one image kind: their number, and with ``write``
    their keys 4 j + img into out_key[k0:]. The grid as plain arrays (no allocation, no
    NamedTuple of arrays: this runs once per sphere and image in a parallel loop): gi = n (3),
    noff (3), per (3), offs (9); gf = cs (3), lo (3)."""
    q0 = x[i, 0]
    q1 = x[i, 1]
    q2 = x[i, 2]
    cut = r[i] + rmax + box.skin
    if img & 1:
        if q0 > cut:
            return 0
        q0 = -q0
    if img & 2:
        if q1 > cut:
            return 0
        q1 = -q1
    nx = gi[0]
    ny = gi[1]
    nz = gi[2]
    c0 = min(max(int((q0 - gf[3]) / gf[0]), 0), nx - 1)
    c1 = min(max(int((q1 - gf[4]) / gf[1]), 0), ny - 1)
    c2 = min(max(int((q2 - gf[5]) / gf[2]), 0), nz - 1)
    perx = gi[6] != 0
    pery = gi[7] != 0
    nb = 0
    for oz in range(gi[5]):
        zz = c2 + gi[15 + oz]
        if zz < 0 or zz >= nz:
            continue
        for oy in range(gi[4]):
            yy = c1 + gi[12 + oy]
            if pery:
                yy = yy % ny
            elif yy < 0 or yy >= ny:
                continue
            for ox in range(gi[3]):
                xx = c0 + gi[9 + ox]
                if perx:
                    xx = xx % nx
                elif xx < 0 or xx >= nx:
                    continue
                cc = (zz * ny + yy) * nx + xx
                for s in range(start[cc], start[cc + 1]):
                    j = order[s]
                    if img == 0 and j <= i:
                        continue
                    d0 = q0 - x[j, 0]
                    d1 = q1 - x[j, 1]
                    d2 = q2 - x[j, 2]
                    if box.periodic_x:
                        d0 -= box.lx * np.rint(d0 / box.lx)
                    if box.periodic_y:
                        d1 -= box.ly * np.rint(d1 / box.ly)
                    rc = r[i] + r[j] + box.skin
                    if d0 * d0 + d1 * d1 + d2 * d2 < rc * rc:
                        if write:
                            out_key[k0 + nb] = 4 * j + img
                        nb += 1
    return nb


@njit(cache=True)
def _grid_arrays(g):
    """The grid's shape as the two plain arrays :func:`_candidates` takes."""
    gi = np.empty(18, np.int64)
    gf = np.empty(6)
    for a in range(3):
        gi[a] = g.n[a]
        gi[3 + a] = g.noff[a]
        gi[6 + a] = g.per[a]
        gf[a] = g.cs[a]
        gf[3 + a] = g.lo[a]
        for o in range(3):
            gi[9 + 3 * a + o] = g.offs[a, o]
    return gi, gf


@njit(cache=True)
def _n_images(box):
    return 4 if (box.mirror_x and box.mirror_y) else (2 if (box.mirror_x or box.mirror_y) else 1)


@njit(cache=True)
def _image_kind(box, a):
    """The a-th image kind searched (0 first, then the mirrors present)."""
    if a == 0:
        return 0
    if box.mirror_x and box.mirror_y:
        return a
    return 1 if box.mirror_x else 2


@njit(parallel=True, cache=True)
def _count_pass(x, r, box, start, order, gi, gf):
    """Pass 1: the number of records of each sphere, as CSR offsets (N+1)."""
    n = x.shape[0]
    rmax = r.max()
    nimg = _n_images(box)
    dummy = np.empty(0, np.int64)
    cnt = np.zeros(n + 1, np.int64)
    for i in prange(n):
        c = 0
        for a in range(nimg):
            c += _candidates(i, _image_kind(box, a), x, r, box, start, order, gi, gf, rmax,
                             dummy, 0, False)
        cnt[i + 1] = c
    return np.cumsum(cnt)


@njit(parallel=True, cache=True)
def _fill_pass(x, r, box, grid, istart, old, pi, pj, img, xi):
    """Pass 2: each sphere's records at its offset, sorted by key 4 j + img, springs of the old
    list merged in by key."""
    n = x.shape[0]
    rmax = r.max()
    nimg = _n_images(box)
    key = np.empty(istart[n], np.int64)
    start, order, gi, gf = grid
    opj = old.pj
    oimg = old.img
    ost = old.istart
    oxi = old.xi
    okey = 4 * opj + oimg
    for i in prange(n):
        k0 = istart[i]
        c = 0
        for a in range(nimg):
            c += _candidates(i, _image_kind(box, a), x, r, box, start, order, gi, gf, rmax, key,
                             k0 + c, True)
        for a in range(k0 + 1, k0 + c):  # insertion sort: short lists
            kk = key[a]
            b = a - 1
            while b >= k0 and key[b] > kk:
                key[b + 1] = key[b]
                b -= 1
            key[b + 1] = kk
        ko = ost[i]
        kend = ost[i + 1]
        for a in range(k0, k0 + c):
            pi[a] = i
            pj[a] = key[a] // 4
            img[a] = key[a] % 4
            while ko < kend and okey[ko] < key[a]:
                ko += 1
            if ko < kend and okey[ko] == key[a]:
                xi[a, 0] = oxi[ko, 0]
                xi[a, 1] = oxi[ko, 1]
                xi[a, 2] = oxi[ko, 2]


@njit(cache=True)
def build_pairs3(x, r, box, old):
    """The new record list for positions x (periodic axes already wrapped); springs of ``old``
    (a Pairs3) carried over by key. Returns a Pairs3 with x_ref = old.x_ref (the caller sets it).
    """
    n = x.shape[0]
    g = make_grid(x, r, box)
    gi, gf = _grid_arrays(g)
    istart = _count_pass(x, r, box, g.start, g.order, gi, gf)
    K = istart[n]
    pi = np.empty(K, np.int64)
    pj = np.empty(K, np.int64)
    img = np.empty(K, np.int64)
    xi = np.zeros((K, 3))
    _fill_pass(x, r, box, (g.start, g.order, gi, gf), istart, old, pi, pj, img, xi)
    # the real records by their j (ascending record index): the gather's fixed order
    tc = np.zeros(n + 1, np.int64)
    for k in range(K):
        if img[k] == 0:
            tc[pj[k] + 1] += 1
    tstart = np.cumsum(tc)
    trec = np.empty(tstart[n], np.int64)
    fill = tstart[:-1].copy()
    for k in range(K):
        if img[k] == 0:
            trec[fill[pj[k]]] = k
            fill[pj[k]] += 1
    return Pairs3(pi, pj, img, xi, istart, tstart, trec, np.zeros((K, 3)), np.zeros((K, 3)),
                  np.zeros(K, np.int64), old.x_ref)


def empty_pairs(n: int) -> Pairs3:
    """A list with no records (before the first build)."""
    z = np.empty(0, np.int64)
    return Pairs3(z, z.copy(), z.copy(), np.empty((0, 3)), np.zeros(n + 1, np.int64),
                  np.zeros(n + 1, np.int64), z.copy(), np.empty((0, 3)), np.empty((0, 3)),
                  z.copy(), np.zeros((n, 3)))
