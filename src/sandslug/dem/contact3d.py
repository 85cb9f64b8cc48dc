"""Sphere contacts as records: geometry → law → a fixed-order sum (LAMMPS GRANULAR's shape).

1. :func:`record_forces` (parallel over spheres, each its own records): the geometry of each
   record (i, j, img) — normal n from j (or j's mirror image) to i, overlap
   δ = r_i + r_j − |x_i − x_j|, the relative velocity of the contact points
   v_r = v_i − v_j − (r_i ω_i + r_j ω_j) × n, r_eff, m_eff, the record's spring — goes to the law
   (:mod:`.laws`: ``record_normal``, ``record_tangential``),
   which returns F_n, F_s and the new spring; the record keeps F = F_n n + F_s (on i) and
   n × F_s (the torques are −r_i n × F_s on i and −r_j n × F_s on j, as gran/hooke/history).
   A record out of contact is read (x only) but written only on leaving contact.
2. :func:`gather` (parallel over spheres): each sphere sums its records in a fixed order (those
   where it is i, then those where it is j, ascending), then its plane contacts (same pass); it
   writes only its own rows, so 1, 2 or N threads give the same bits. The force on each boundary
   is then summed over the spheres in index order (serial; the spheres no boundary touches add
   nothing and are skipped).

The parallel loops run over :data:`.neighbours3d.N_BLOCKS` blocks of spheres dealt to the threads
by bit-reversed number (:func:`.neighbours3d.block_range`), so that each thread gets a share of
the slug's dense, touching part.

Mirror images: j's image across x_1 = 0 has x_1 → −x_1, v_1 → −v_1, ω → (ω_1, −ω_2, −ω_3)
(ω is a pseudovector); across x_2 = 0 likewise. An image record acts on i only (its mirror,
the record of (j, image of i), acts on j), and its force is exerted by the mirror plane.
Planes: a sphere against a static plane of unit normal n into the sand, δ = r − gap, m_eff = m,
r_eff = r, the wall's law (``law_w``); a finite disc is touched only by spheres whose centre
projects inside it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .laws import record_energy, record_normal, record_tangential
from .neighbours3d import N_BLOCKS, block_range


@njit(cache=True)  # not inlined: numba's parallel analysis stays out of its tuples
def wall_force(law_w, mu, ri, mi, v, w, i, n, delta, u, s, dt):
    """Sphere i (radius ri, mass mi; rows of v, w) against a wall of infinite mass with unit
    normal n into the sphere, overlap delta, the wall's velocity u at the contact (a plate's
    face; zeros for a static plane) and the tangential spring s: the force g on the sphere, its
    torque's terms (added to the sphere's torque) and the new spring (the law's sphere–wall
    contact, m_eff = m_i, r_eff = r_i). Shared by the planes (here) and the hex face
    (coupling3d)."""
    n0, n1, n2 = n
    c0 = ri * w[i, 0]
    c1 = ri * w[i, 1]
    c2 = ri * w[i, 2]
    vr0 = v[i, 0] - (c1 * n2 - c2 * n1) - u[0]
    vr1 = v[i, 1] - (c2 * n0 - c0 * n2) - u[1]
    vr2 = v[i, 2] - (c0 * n1 - c1 * n0) - u[2]
    vn = vr0 * n0 + vr1 * n1 + vr2 * n2
    fn, cdash = record_normal(law_w, mi, ri, delta, -vn)
    fs0, fs1, fs2, s0, s1, s2 = record_tangential(
        law_w, mu, ri, delta, fn, dt, s, n, (vr0 - vn * n0, vr1 - vn * n1, vr2 - vn * n2))
    g = (fn * n0 + fs0, fn * n1 + fs1, fn * n2 + fs2)
    t = (-ri * (n1 * fs2 - n2 * fs1), -ri * (n2 * fs0 - n0 * fs2), -ri * (n0 * fs1 - n1 * fs0))
    return g, t, (s0, s1, s2)


@njit(cache=True, inline="always")
def _image_x(x, j, img):
    """Position of sphere j or of its mirror image ``img``."""
    x0, x1, x2 = x[j, 0], x[j, 1], x[j, 2]
    if img & 1:
        x0 = -x0
    if img & 2:
        x1 = -x1
    return x0, x1, x2


@njit(cache=True, inline="always")
def _image_vw(v, w, j, img):
    """Velocity and spin of sphere j or of its mirror image ``img`` (ω a pseudovector)."""
    v0, v1, v2 = v[j, 0], v[j, 1], v[j, 2]
    w0, w1, w2 = w[j, 0], w[j, 1], w[j, 2]
    if img & 1:
        v0 = -v0
        w1 = -w1
        w2 = -w2
    if img & 2:
        v1 = -v1
        w0 = -w0
        w2 = -w2
    return v0, v1, v2, w0, w1, w2


@njit(cache=True, inline="always")
def _separation(x, i, xj0, xj1, xj2, box):
    """x_i − x_j, minimum image along periodic axes."""
    d0 = x[i, 0] - xj0
    d1 = x[i, 1] - xj1
    d2 = x[i, 2] - xj2
    if box.periodic_x:
        d0 -= box.lx * np.rint(d0 / box.lx)
    if box.periodic_y:
        d1 -= box.ly * np.rint(d1 / box.ly)
    return d0, d1, d2


@njit(parallel=True, cache=True)
def _records_par(x, v, w, r, m, istart, pj, img, xi, rf, rc, touch, law, box, dt):
    """The records' loop on plain arrays (numba's parfors neither write through a NamedTuple's
    fields nor pass one without reference counting in every iteration), sphere by sphere (the
    records of i are istart[i] … istart[i + 1] − 1). Returns the number of touching records. A
    record out of contact has xi = rf = rc = 0 and touch = 0: those are written only when it
    leaves contact (most records: only x read, nothing written)."""
    npc = 0
    n = x.shape[0]
    for q in prange(N_BLOCKS):
        ia, ib = block_range(q, n)
        for i in range(ia, ib):
            npc += _records_of(i, x, v, w, r, m, istart, pj, img, xi, rf, rc, touch, law, box, dt)
    return npc


@njit(cache=True, inline="always")
def _records_of(i, x, v, w, r, m, istart, pj, img, xi, rf, rc, touch, law, box, dt):
    """Sphere i's records in :func:`_records_par`: how many touch."""
    nt = 0
    for k in range(istart[i], istart[i + 1]):
        j = pj[k]
        im = img[k]
        xj0, xj1, xj2 = _image_x(x, j, im)
        d0, d1, d2 = _separation(x, i, xj0, xj1, xj2, box)
        dist2 = d0 * d0 + d1 * d1 + d2 * d2
        rs = r[i] + r[j]
        if dist2 >= rs * rs:  # most records: v, w of j not read
            if touch[k] != 0:
                for a in range(3):
                    xi[k, a] = 0.0
                    rf[k, a] = 0.0
                    rc[k, a] = 0.0
                touch[k] = 0
            continue
        vj0, vj1, vj2, wj0, wj1, wj2 = _image_vw(v, w, j, im)
        dist = math.sqrt(dist2)
        n0 = d0 / dist
        n1 = d1 / dist
        n2 = d2 / dist
        delta = rs - dist
        c0 = r[i] * w[i, 0] + r[j] * wj0
        c1 = r[i] * w[i, 1] + r[j] * wj1
        c2 = r[i] * w[i, 2] + r[j] * wj2
        vr0 = v[i, 0] - vj0 - (c1 * n2 - c2 * n1)
        vr1 = v[i, 1] - vj1 - (c2 * n0 - c0 * n2)
        vr2 = v[i, 2] - vj2 - (c0 * n1 - c1 * n0)
        vn = vr0 * n0 + vr1 * n1 + vr2 * n2
        meff = m[i] * m[j] / (m[i] + m[j])
        reff = r[i] * r[j] / rs
        fn, cdash = record_normal(law, meff, reff, delta, -vn)
        fs0, fs1, fs2, s0, s1, s2 = record_tangential(
            law, law.mu, reff, delta, fn, dt, (xi[k, 0], xi[k, 1], xi[k, 2]), (n0, n1, n2),
            (vr0 - vn * n0, vr1 - vn * n1, vr2 - vn * n2))
        xi[k, 0] = s0
        xi[k, 1] = s1
        xi[k, 2] = s2
        rf[k, 0] = fn * n0 + fs0
        rf[k, 1] = fn * n1 + fs1
        rf[k, 2] = fn * n2 + fs2
        rc[k, 0] = n1 * fs2 - n2 * fs1
        rc[k, 1] = n2 * fs0 - n0 * fs2
        rc[k, 2] = n0 * fs1 - n1 * fs0
        touch[k] = 1
        nt += 1
    return nt


@njit(cache=True)
def record_forces(d, p, law, box, dt):
    """Step 1: every record's force and n × F_s into p.rf, p.rc, touch flags into p.touch, the
    springs advanced (reset to zero out of contact). Returns the number of touching records."""
    return _records_par(d.x, d.v, d.w, d.r, d.m, p.istart, p.pj, p.img, p.xi, p.rf, p.rc,
                        p.touch, law, box, dt)


@njit(parallel=True, cache=True)
def _gather_par(d, p, walls, pl, near, law_w, dt):
    """Each sphere's records in a fixed order: where it is i, then where it is j (ascending),
    then each plane (pl.plane (P, 4): n, offset; pl.disc (P, 5): centre, radius, μ): f, tq,
    fb[i], the target flag, and near[i] = 1 where a boundary touches sphere i (else its fb[i] is
    all +0). The structures are unpacked before the loop (its body sees plain arrays only)."""
    x, v, w, r, m, f, tq = d.x, d.v, d.w, d.r, d.m, d.f, d.tq
    istart, tstart, trec, img = p.istart, p.tstart, p.trec, p.img
    rf, rc, touch = p.rf, p.rc, p.touch
    xiw, fb, ttouch = walls.xiw, walls.fb, walls.ttouch
    plane, disc = pl.plane, pl.disc
    npl = plane.shape[0]
    nb = fb.shape[1]
    n = r.shape[0]
    for q in prange(N_BLOCKS):
        ia, ib = block_range(q, n)
        for i in range(ia, ib):
            for b in range(nb):  # read, written only where not zero (most spheres: no boundary)
                for c in range(3):
                    if fb[i, b, c] != 0.0:
                        fb[i, b, c] = 0.0
            hit = 0
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
            t0 = 0.0
            t1 = 0.0
            t2 = 0.0
            ri = r[i]
            for k in range(istart[i], istart[i + 1]):
                if touch[k] == 0:
                    continue
                f0 += rf[k, 0]
                f1 += rf[k, 1]
                f2 += rf[k, 2]
                t0 -= ri * rc[k, 0]
                t1 -= ri * rc[k, 1]
                t2 -= ri * rc[k, 2]
                im = img[k]
                if im != 0:
                    row = npl + im - 1  # arrays3d.mirror_row
                    for c in range(3):
                        fb[i, row, c] += rf[k, c]
                    hit = 1
            for s in range(tstart[i], tstart[i + 1]):
                k = trec[s]
                if touch[k] == 0:
                    continue
                f0 -= rf[k, 0]
                f1 -= rf[k, 1]
                f2 -= rf[k, 2]
                t0 -= ri * rc[k, 0]
                t1 -= ri * rc[k, 1]
                t2 -= ri * rc[k, 2]
            ttouch[i] = 0
            for b in range(npl):
                n0 = plane[b, 0]
                n1 = plane[b, 1]
                n2 = plane[b, 2]
                gap = x[i, 0] * n0 + x[i, 1] * n1 + x[i, 2] * n2 - plane[b, 3]
                delta = ri - gap
                inside = delta > 0.0
                if inside and disc[b, 3] < np.inf:
                    q0 = x[i, 0] - disc[b, 0]
                    q1 = x[i, 1] - disc[b, 1]
                    q2 = x[i, 2] - disc[b, 2]
                    qn = q0 * n0 + q1 * n1 + q2 * n2
                    q0 -= qn * n0
                    q1 -= qn * n1
                    q2 -= qn * n2
                    inside = q0 * q0 + q1 * q1 + q2 * q2 <= disc[b, 3] ** 2
                if not inside:
                    for c in range(3):
                        xiw[i, b, c] = 0.0
                    continue
                (g0, g1, g2), (a0, a1, a2), (s0, s1, s2) = wall_force(
                    law_w, disc[b, 4], ri, m[i], v, w, i, (n0, n1, n2), delta, (0.0, 0.0, 0.0),
                    (xiw[i, b, 0], xiw[i, b, 1], xiw[i, b, 2]), dt)
                xiw[i, b, 0] = s0
                xiw[i, b, 1] = s1
                xiw[i, b, 2] = s2
                f0 += g0
                f1 += g1
                f2 += g2
                t0 += a0
                t1 += a1
                t2 += a2
                fb[i, b, 0] = g0
                fb[i, b, 1] = g1
                fb[i, b, 2] = g2
                hit = 1
                if b == 0:
                    ttouch[i] = 1
            near[i] = hit
            f[i, 0] = f0
            f[i, 1] = f1
            f[i, 2] = f2
            tq[i, 0] = t0
            tq[i, 1] = t1
            tq[i, 2] = t2


@njit(cache=True)
def gather(d, p, walls, pl, law_w, dt):
    """Step 2: d.f, d.tq of each sphere from its records and then its planes, in a fixed order
    (parallel over spheres); walls.fb per sphere and boundary; then walls.fwall, the force on
    each boundary, summed over the spheres in index order (those with a row of fb not zero: the
    others would add zeros). Returns the spheres on the target."""
    n = d.x.shape[0]
    fb = walls.fb
    nb = fb.shape[1]
    near = np.empty(n, np.int8)
    _gather_par(d, p, walls, pl, near, law_w, dt)
    fw = walls.fwall
    for b in range(nb):
        for c in range(3):
            fw[b, c] = 0.0
    nt = 0
    for i in range(n):  # each boundary's sum in sphere order; fw − 0.0 = fw (fw is never −0)
        nt += walls.ttouch[i]
        if near[i] == 0:
            continue
        for b in range(nb):
            for c in range(3):
                fw[b, c] -= fb[i, b, c]
    return nt


@njit(cache=True)
def contact_energy3(d, p, walls, pl, law, law_w, box):
    """(normal, tangential) spring energy of the model's contacts, J: a record with a mirror
    image counts half (the other half belongs to the mirrored part of the full slug)."""
    x, r = d.x, d.r
    en = 0.0
    et = 0.0
    for k in range(p.pi.shape[0]):
        i = p.pi[k]
        j = p.pj[k]
        xj0, xj1, xj2 = _image_x(x, j, p.img[k])
        d0, d1, d2 = _separation(x, i, xj0, xj1, xj2, box)
        delta = r[i] + r[j] - math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if delta > 0.0:
            s2 = p.xi[k, 0] ** 2 + p.xi[k, 1] ** 2 + p.xi[k, 2] ** 2
            a, b = record_energy(law, r[i] * r[j] / (r[i] + r[j]), delta, s2)
            wgt = 1.0 if p.img[k] == 0 else 0.5
            en += wgt * a
            et += wgt * b
    for i in range(x.shape[0]):
        for b in range(pl.plane.shape[0]):
            s2 = walls.xiw[i, b, 0] ** 2 + walls.xiw[i, b, 1] ** 2 + walls.xiw[i, b, 2] ** 2
            if walls.fb[i, b, 0] == 0.0 and walls.fb[i, b, 1] == 0.0 and walls.fb[i, b, 2] == 0.0:
                continue
            gap = (x[i, 0] * pl.plane[b, 0] + x[i, 1] * pl.plane[b, 1]
                   + x[i, 2] * pl.plane[b, 2] - pl.plane[b, 3])
            delta = r[i] - gap
            if delta > 0.0:
                a, c = record_energy(law_w, r[i], delta, s2)
                en += a
                et += c
    return en, et


@njit(cache=True)
def max_overlap3(d, p, walls, pl, box):
    """(largest overlap / smaller radius, i, j) over the records and the planes (j = −1 − b for
    plane b); (0, −1, −1) when nothing touches."""
    x, r = d.x, d.r
    best = 0.0
    bi = -1
    bj = -1
    for k in range(p.pi.shape[0]):
        i = p.pi[k]
        j = p.pj[k]
        xj0, xj1, xj2 = _image_x(x, j, p.img[k])
        d0, d1, d2 = _separation(x, i, xj0, xj1, xj2, box)
        delta = r[i] + r[j] - math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if delta > 0.0 and delta / min(r[i], r[j]) > best:
            best = delta / min(r[i], r[j])
            bi = i
            bj = j
    for i in range(x.shape[0]):
        for b in range(pl.plane.shape[0]):
            gap = (x[i, 0] * pl.plane[b, 0] + x[i, 1] * pl.plane[b, 1]
                   + x[i, 2] * pl.plane[b, 2] - pl.plane[b, 3])
            if walls.ttouch[i] == 0 and b == 0:
                continue
            q = (r[i] - gap) / r[i]
            if q > best and (b > 0 or walls.ttouch[i]):
                best = q
                bi = i
                bj = -1 - b
    return best, bi, bj
