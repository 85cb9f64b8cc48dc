"""O(N) neighbour search of spheres: a 3D cell grid builds the Verlet list of contact records.

The list holds every pair (i < j) closer than r_i + r_j + skin, and, with mirror planes, every
(i, image of j) as close (any j, i itself too), sorted by (i, j, img). It is built by one
parallel search over the spheres (each sphere's keys into its own row of a scratch table, then
sorted) and one parallel fill at each sphere's prefix-sum offset, so its order and content do not
depend on the number of threads; the tangential spring of each record survives a rebuild (merged
from the old list by key).

Displacement criterion: the list stays valid while every displacement since the build lies within
skin/2 of one common vector c (then any two differ by less than the skin); c is the centre of the
bounding box of the displacements, so this never asks for a rebuild before the half-diagonal
criterion of :mod:`.neighbours` would. With mirror planes the box also holds the reflected
displacements, so c has no component normal to a mirror and a reflected displacement is as far
from c as the displacement itself: the images' relative motion is bounded too.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .arrays3d import Pairs3

BLOCK_BITS = 8
N_BLOCKS = 1 << BLOCK_BITS  # the parallel loops' blocks of spheres (or records)


@njit(cache=True, inline="always")
def block_range(q, n):
    """Items [a, b) of iteration q of ``prange(N_BLOCKS)``: the items 0 … n − 1 cut into
    N_BLOCKS contiguous blocks, block number q bit-reversed, so that each thread's contiguous
    share of the iterations (numba's static schedule) takes blocks from all over the items (the
    dense, touching part of a slug is a run of indices): with 2 threads, one takes the even
    blocks, the other the odd ones. Each item is computed as in any order: no bit changes."""
    b = 0
    for k in range(BLOCK_BITS):  # (q, a parallel loop's index, is never written)
        b |= ((q >> k) & 1) << (BLOCK_BITS - 1 - k)
    return (b * n) // N_BLOCKS, ((b + 1) * n) // N_BLOCKS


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
    """The rebuild criterion's quantity (a rebuild when it exceeds skin/2): max_i |(x_i − x_ref,i)
    − c|, c the centre of the bounding box of the displacements (and of their reflections across
    the mirror planes), never more than that box's half-diagonal: see the module docstring."""
    n = x.shape[0]
    if n == 0:
        return 0.0
    lo0 = hi0 = x[0, 0] - x_ref[0, 0]
    lo1 = hi1 = x[0, 1] - x_ref[0, 1]
    lo2 = hi2 = x[0, 2] - x_ref[0, 2]
    for i in range(1, n):
        d0 = x[i, 0] - x_ref[i, 0]
        d1 = x[i, 1] - x_ref[i, 1]
        d2 = x[i, 2] - x_ref[i, 2]
        lo0 = min(lo0, d0)
        hi0 = max(hi0, d0)
        lo1 = min(lo1, d1)
        hi1 = max(hi1, d1)
        lo2 = min(lo2, d2)
        hi2 = max(hi2, d2)
    # with a mirror the box is symmetric about 0 on that axis, so c_a = 0 there
    c0 = 0.0 if mirror_x else 0.5 * (lo0 + hi0)
    c1 = 0.0 if mirror_y else 0.5 * (lo1 + hi1)
    c2 = 0.5 * (lo2 + hi2)
    most = 0.0
    for i in range(n):
        d0 = x[i, 0] - x_ref[i, 0] - c0
        d1 = x[i, 1] - x_ref[i, 1] - c1
        d2 = x[i, 2] - x_ref[i, 2] - c2
        most = max(most, d0 * d0 + d1 * d1 + d2 * d2)
    return math.sqrt(most)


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


@njit(cache=True, inline="always")
def _candidates(i, img, q0, q1, q2, ri, rmax, xs, rs, order, start, box, gi, gf, buf, c):
    """Sphere i's records (j, img) for one image kind appended to its row of ``buf`` from
    column c on: returns c + their number. The row holds buf.shape[1] − 1 keys 4 j + img; past
    that the count goes on but the keys land in the last column (the caller then searches again
    with wider rows). xs, rs: the positions and radii in cell order (``order``), so the spheres
    of a row of cells are contiguous; q sphere i's centre, ri its radius. The grid as plain
    arrays (this runs once per sphere and image in a parallel loop): gi = n (3), noff (3),
    per (3), offs (9); gf = cs (3), lo (3)."""
    cut = ri + rmax + box.skin
    if img & 1:
        if q0 > cut:
            return c
        q0 = -q0
    if img & 2:
        if q1 > cut:
            return c
        q1 = -q1
    nx = gi[0]
    ny = gi[1]
    nz = gi[2]
    c0 = min(max(int((q0 - gf[3]) / gf[0]), 0), nx - 1)
    c1 = min(max(int((q1 - gf[4]) / gf[1]), 0), ny - 1)
    c2 = min(max(int((q2 - gf[5]) / gf[2]), 0), nz - 1)
    perx = gi[6] != 0
    pery = gi[7] != 0
    last = buf.shape[1] - 1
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
            row = (zz * ny + yy) * nx
            # a non-periodic x_1: the row's cells c0 − 1 … c0 + 1 are one run of the order
            for ox in range(gi[3] if perx else 1):
                if perx:
                    xx = row + (c0 + gi[9 + ox]) % nx
                    sa = start[xx]
                    sb = start[xx + 1]
                else:
                    sa = start[row + max(c0 - 1, 0)]
                    sb = start[row + min(c0 + 1, nx - 1) + 1]
                # branch-free (whether j > i and whether it is near are unpredictable): the key
                # goes to the next free column and is kept only if the record exists
                for s in range(sa, sb):
                    j = order[s]
                    d0 = q0 - xs[s, 0]
                    d1 = q1 - xs[s, 1]
                    d2 = q2 - xs[s, 2]
                    if box.periodic_x:
                        d0 -= box.lx * np.rint(d0 / box.lx)
                    if box.periodic_y:
                        d1 -= box.ly * np.rint(d1 / box.ly)
                    rc = ri + rs[s] + box.skin
                    hit = (d0 * d0 + d1 * d1 + d2 * d2 < rc * rc) & ((img != 0) | (j > i))
                    buf[i, min(c, last)] = 4 * j + img
                    c += np.int64(hit)
    return c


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
def _search_pass(x, r, xs, rs, order, start, box, gi, gf, buf, cnt):
    """The one search: each sphere's keys into its row of buf, sorted (insertion sort: short
    rows), their number into cnt[i + 1]. Returns the largest number (> buf.shape[1] − 1: the
    rows were too narrow, search again). (_candidates is inlined and called for an image only
    near its mirror: a call with array arguments counts references, ~0.1 µs.)"""
    n = x.shape[0]
    rmax = r.max()
    nimg = _n_images(box)
    most = np.zeros(n, np.int64)
    for q in prange(N_BLOCKS):
        ia, ib = block_range(q, n)
        for i in range(ia, ib):
            _search_one(i, x, r, rmax, nimg, xs, rs, order, start, box, gi, gf, buf, cnt, most)
    return most.max() if n else 0


@njit(cache=True, inline="always")
def _search_one(i, x, r, rmax, nimg, xs, rs, order, start, box, gi, gf, buf, cnt, most):
    """Sphere i's part of :func:`_search_pass`."""
    c = 0
    cut = r[i] + rmax + box.skin
    for a in range(nimg):
        im = _image_kind(box, a)
        if ((im & 1) and x[i, 0] > cut) or ((im & 2) and x[i, 1] > cut):
            continue  # too far from the mirror (the test _candidates begins with)
        c = _candidates(i, im, x[i, 0], x[i, 1], x[i, 2], r[i], rmax, xs, rs, order, start,
                        box, gi, gf, buf, c)
    cnt[i + 1] = c
    most[i] = c
    if c < buf.shape[1]:
        for a in range(1, c):
            kk = buf[i, a]
            b = a - 1
            while b >= 0 and buf[i, b] > kk:
                buf[i, b + 1] = buf[i, b]
                b -= 1
            buf[i, b + 1] = kk


@njit(parallel=True, cache=True)
def _fill_pass(buf, istart, ost, opj, oimg, oxi, orf, orc, otouch, pi, pj, img, xi, rf, rc,
               touch):
    """Each sphere's sorted keys at its offset; the spring, force, n × F_s and touch flag of a
    record of the old list merged in by key (a new record: zeros), so that a record out of
    contact keeps xi = rf = rc = 0, touch = 0 (:func:`.contact3d.record_forces` writes those
    only on leaving contact)."""
    n = istart.shape[0] - 1
    for q in prange(N_BLOCKS):
        ia, ib = block_range(q, n)
        for i in range(ia, ib):
            k0 = istart[i]
            ko = ost[i]
            kend = ost[i + 1]
            for a in range(istart[i + 1] - k0):
                key = buf[i, a]
                k = k0 + a
                pi[k] = i
                pj[k] = key // 4
                img[k] = key % 4
                while ko < kend and 4 * opj[ko] + oimg[ko] < key:
                    ko += 1
                if ko < kend and 4 * opj[ko] + oimg[ko] == key:
                    for c in range(3):
                        xi[k, c] = oxi[ko, c]
                        rf[k, c] = orf[ko, c]
                        rc[k, c] = orc[ko, c]
                    touch[k] = otouch[ko]
                else:
                    for c in range(3):
                        xi[k, c] = 0.0
                        rf[k, c] = 0.0
                        rc[k, c] = 0.0
                    touch[k] = 0


@njit(cache=True)
def build_pairs3(x, r, box, old):
    """The new record list for positions x (periodic axes already wrapped); springs of ``old``
    (a Pairs3) carried over by key, with their forces and touch flags. Returns a Pairs3 with
    x_ref = old.x_ref (the caller sets it). One search of the cells into rows of keys as wide as
    the old list's widest (plus room), widened and repeated only if a sphere has more; then the
    rows are packed at their prefix sums."""
    n = x.shape[0]
    g = make_grid(x, r, box)
    gi, gf = _grid_arrays(g)
    xs = np.empty((n, 3))
    rs = np.empty(n)
    for s in range(n):
        j = g.order[s]
        xs[s, 0] = x[j, 0]
        xs[s, 1] = x[j, 1]
        xs[s, 2] = x[j, 2]
        rs[s] = r[j]
    width = 16
    for i in range(n):
        width = max(width, old.istart[i + 1] - old.istart[i] + 8)
    cnt = np.zeros(n + 1, np.int64)
    while True:
        buf = np.empty((n, width + 1), np.int64)
        most = _search_pass(x, r, xs, rs, g.order, g.start, box, gi, gf, buf, cnt)
        if most <= width:
            break
        width = most
    istart = np.cumsum(cnt)
    K = istart[n]
    pi = np.empty(K, np.int64)
    pj = np.empty(K, np.int64)
    img = np.empty(K, np.int64)
    xi = np.empty((K, 3))
    rf = np.empty((K, 3))
    rc = np.empty((K, 3))
    touch = np.empty(K, np.int64)
    _fill_pass(buf, istart, old.istart, old.pj, old.img, old.xi, old.rf, old.rc, old.touch, pi, pj,
               img, xi, rf, rc, touch)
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
    return Pairs3(pi, pj, img, xi, istart, tstart, trec, rf, rc, touch, old.x_ref)


def empty_pairs(n: int) -> Pairs3:
    """A list with no records (before the first build)."""
    z = np.empty(0, np.int64)
    return Pairs3(z, z.copy(), z.copy(), np.empty((0, 3)), np.zeros(n + 1, np.int64),
                  np.zeros(n + 1, np.int64), z.copy(), np.empty((0, 3)), np.empty((0, 3)),
                  z.copy(), np.zeros((n, 3)))
