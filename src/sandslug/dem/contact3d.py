"""Sphere contacts as records: geometry → law → a fixed-order sum (LAMMPS GRANULAR's shape).

:func:`sphere_forces` is one pass over the spheres (parallel; each sphere writes only its own
rows, so 1, 2 or N threads give the same bits). Each sphere walks its row of the full record
list (:mod:`.neighbours3d`: each pair is a record of both spheres), first a branch-free distance
test of every record, then, for the touching ones only, the geometry — normal n from j (or j's
mirror image) to i, overlap δ = r_i + r_j − |x_i − x_j|, the relative velocity of the contact
points v_r = v_i − v_j − (r_i ω_i + r_j ω_j) × n, r_eff, m_eff, the record's spring — goes to
the law (:mod:`.laws`: ``record_normal``, ``record_tangential``), which returns F_n, F_s and the
new spring; the sphere adds F = F_n n + F_s and the torque −r_i n × F_s (as
gran/hooke/history), then its plane contacts. The pair (j, i) computes, from the negated
separation, velocity and spring, exactly the negated F and the same n × F_s (IEEE arithmetic is
symmetric under negation), so Newton's third law holds to the bit, and the sum runs in the order
the half list's gather did (the records where the sphere is i, by (j, img), then those where it
is j, by i): the same bits as a half list with a gather. A record out of contact is read (x
only) and written only on leaving contact. The force on each boundary is then summed over the
spheres in index order (serial; the spheres no boundary touches add nothing and are skipped).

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


# the scratch rows of a block's touching records (_inputs → _law_loop → the sums)
_D0, _RS, _DV0, _CW0, _MEFF, _REFF, _S0, _G0, _H0 = 0, 3, 4, 7, 10, 11, 12, 15, 18
_N_SCRATCH = 21


@njit(parallel=True, cache=True, error_model="numpy")
def _forces_par(x, v, w, r, m, f, tq, istart, pj, img, xi, touch, xiw, fb, ttouch, near, plane,
                disc, law, law_w, box, dt):
    """The one pass over the spheres on plain arrays (numba's parfors neither write through a
    NamedTuple's fields nor pass one without reference counting in every iteration), block by
    block: the block's touching records (:func:`_touching`), their inputs gathered into rows
    of scratch (:func:`_inputs`), the law over those rows (:func:`_law_loop`: one loop with no
    unpredictable branch and no indirect access), then each sphere's sum of its touching
    records in row order and of its planes (:func:`_planes_of`) into its own rows of f, tq,
    fb; near[i] = 1 where a boundary touches sphere i (else its fb[i] is all +0). Returns the
    touching records of the half list (each pair once). (error_model "numpy": a division
    by zero gives inf or nan instead of a check and a branch in every division; a record's
    distance is never 0, the records of two spheres at one place aside.)"""
    npc = 0
    n = x.shape[0]
    npl = plane.shape[0]
    for q in prange(N_BLOCKS):
        ia, ib = block_range(q, n)
        tk = np.empty(istart[ib] - istart[ia], np.int64)
        c = _touching(ia, ib, tk, x, r, istart, pj, img, xi, touch, box)
        sc = np.empty((_N_SCRATCH, c))
        _inputs(ia, c, tk, sc, x, v, w, r, m, istart, pj, img, xi, box)
        _law_loop(c, sc, law, dt)
        a = 0
        for i in range(ia, ib):
            for b in range(fb.shape[1]):  # read, written only where not zero (most spheres)
                for e in range(3):
                    if fb[i, b, e] != 0.0:
                        fb[i, b, e] = 0.0
            hit = 0
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
            t0 = 0.0
            t1 = 0.0
            t2 = 0.0
            ri = r[i]
            kend = istart[i + 1]
            while a < c and tk[a] < kend:  # sphere i's touching records, in row order
                k = tk[a]
                for e in range(3):
                    xi[k, e] = sc[_S0 + e, a]
                touch[k] = 1
                g0 = sc[_G0, a]
                g1 = sc[_G0 + 1, a]
                g2 = sc[_G0 + 2, a]
                f0 += g0
                f1 += g1
                f2 += g2
                t0 -= ri * sc[_H0, a]
                t1 -= ri * sc[_H0 + 1, a]
                t2 -= ri * sc[_H0 + 2, a]
                im = img[k]
                npc += (im != 0) | (pj[k] > i)
                if im != 0:
                    row = npl + im - 1  # arrays3d.mirror_row
                    fb[i, row, 0] += g0
                    fb[i, row, 1] += g1
                    fb[i, row, 2] += g2
                    hit = 1
                a += 1
            hit, f0, f1, f2, t0, t1, t2 = _planes_of(i, x, v, w, r, m, xiw, fb, ttouch, plane,
                                                     disc, law_w, dt, hit, f0, f1, f2, t0, t1, t2)
            near[i] = hit
            f[i, 0] = f0
            f[i, 1] = f1
            f[i, 2] = f2
            tq[i, 0] = t0
            tq[i, 1] = t1
            tq[i, 2] = t2
    return npc


@njit(cache=True, inline="always")
def _touching(ia, ib, tk, x, r, istart, pj, img, xi, touch, box):
    """The touching records of spheres ia … ib − 1 into tk, ascending (a branch-free distance
    test of every record); a record leaving contact gets xi = 0, touch = 0 (a record out of
    contact is written only then). Returns their number."""
    c = 0
    for i in range(ia, ib):
        x0 = x[i, 0]
        x1 = x[i, 1]
        x2 = x[i, 2]
        ri = r[i]
        for k in range(istart[i], istart[i + 1]):
            j = pj[k]
            im = img[k]
            # j's mirror image: a sign flip (exact), without a branch
            d0 = x0 - (1.0 - 2.0 * (im & 1)) * x[j, 0]
            d1 = x1 - (1.0 - 2.0 * ((im >> 1) & 1)) * x[j, 1]
            d2 = x2 - x[j, 2]
            if box.periodic_x:
                d0 -= box.lx * np.rint(d0 / box.lx)
            if box.periodic_y:
                d1 -= box.ly * np.rint(d1 / box.ly)
            rs = ri + r[j]
            hit = d0 * d0 + d1 * d1 + d2 * d2 < rs * rs
            tk[c] = k
            c += np.int64(hit)
            if touch[k] != 0 and not hit:  # leaving contact (rare)
                for e in range(3):
                    xi[k, e] = 0.0
                touch[k] = 0
    return c


@njit(cache=True, inline="always")
def _inputs(ia, c, tk, sc, x, v, w, r, m, istart, pj, img, xi, box):
    """Each touching record's inputs into its column of sc: the separation x_i − x_j (j's
    image, the minimum image), r_i + r_j, v_i − v_j, r_i ω_i + r_j ω_j, m_eff, r_eff, the
    spring."""
    i = ia
    for a in range(c):
        k = tk[a]
        while k >= istart[i + 1]:
            i += 1
        j = pj[k]
        im = img[k]
        xj0, xj1, xj2 = _image_x(x, j, im)
        d0, d1, d2 = _separation(x, i, xj0, xj1, xj2, box)
        sc[_D0, a] = d0
        sc[_D0 + 1, a] = d1
        sc[_D0 + 2, a] = d2
        rs = r[i] + r[j]
        sc[_RS, a] = rs
        vj0, vj1, vj2, wj0, wj1, wj2 = _image_vw(v, w, j, im)
        sc[_DV0, a] = v[i, 0] - vj0
        sc[_DV0 + 1, a] = v[i, 1] - vj1
        sc[_DV0 + 2, a] = v[i, 2] - vj2
        sc[_CW0, a] = r[i] * w[i, 0] + r[j] * wj0
        sc[_CW0 + 1, a] = r[i] * w[i, 1] + r[j] * wj1
        sc[_CW0 + 2, a] = r[i] * w[i, 2] + r[j] * wj2
        sc[_MEFF, a] = m[i] * m[j] / (m[i] + m[j])
        sc[_REFF, a] = r[i] * r[j] / rs
        for e in range(3):
            sc[_S0 + e, a] = xi[k, e]


@njit(cache=True, inline="always")
def _law_loop(c, sc, law, dt):
    """The law over c touching records (the columns of sc): n, δ, v_r = v_i − v_j − (r_i ω_i +
    r_j ω_j) × n, F_n, F_s, the new spring (into s); g = F = F_n n + F_s on i, h = n × F_s."""
    d0, d1, d2, rs = sc[_D0], sc[_D0 + 1], sc[_D0 + 2], sc[_RS]
    dv0, dv1, dv2 = sc[_DV0], sc[_DV0 + 1], sc[_DV0 + 2]
    cw0, cw1, cw2 = sc[_CW0], sc[_CW0 + 1], sc[_CW0 + 2]
    meff, reff = sc[_MEFF], sc[_REFF]
    s0, s1, s2 = sc[_S0], sc[_S0 + 1], sc[_S0 + 2]
    g0, g1, g2 = sc[_G0], sc[_G0 + 1], sc[_G0 + 2]
    h0, h1, h2 = sc[_H0], sc[_H0 + 1], sc[_H0 + 2]
    for a in range(c):
        dist = math.sqrt(d0[a] * d0[a] + d1[a] * d1[a] + d2[a] * d2[a])
        n0 = d0[a] / dist
        n1 = d1[a] / dist
        n2 = d2[a] / dist
        delta = rs[a] - dist
        vr0 = dv0[a] - (cw1[a] * n2 - cw2[a] * n1)
        vr1 = dv1[a] - (cw2[a] * n0 - cw0[a] * n2)
        vr2 = dv2[a] - (cw0[a] * n1 - cw1[a] * n0)
        vn = vr0 * n0 + vr1 * n1 + vr2 * n2
        fn, cdash = record_normal(law, meff[a], reff[a], delta, -vn)
        fs0, fs1, fs2, q0, q1, q2 = record_tangential(
            law, law.mu, reff[a], delta, fn, dt, (s0[a], s1[a], s2[a]), (n0, n1, n2),
            (vr0 - vn * n0, vr1 - vn * n1, vr2 - vn * n2))
        s0[a] = q0
        s1[a] = q1
        s2[a] = q2
        g0[a] = fn * n0 + fs0
        g1[a] = fn * n1 + fs1
        g2[a] = fn * n2 + fs2
        h0[a] = n1 * fs2 - n2 * fs1
        h1[a] = n2 * fs0 - n0 * fs2
        h2[a] = n0 * fs1 - n1 * fs0


@njit(cache=True)
def _wall_tangential(law_w, mu, r_eff, delta, fn, dt, s, n, vt):
    """record_tangential for a plane contact, a call of its own (scalar arguments only: no
    reference counting; numba's inliner, asked to inline the same function twice into one
    loop, names the copies' variables alike)."""
    return record_tangential(law_w, mu, r_eff, delta, fn, dt, s, n, vt)


@njit(cache=True, inline="always")
def _planes_of(i, x, v, w, r, m, xiw, fb, ttouch, plane, disc, law_w, dt, hit, f0, f1, f2, t0,
               t1, t2):
    """Sphere i against each plane (plane (P, 4): n, offset; disc (P, 5): centre, radius, μ),
    added to its sums in plane order; fb[i, b] the force of plane b, ttouch[i] whether it
    touches the target. Returns (hit, f, T)."""
    ri = r[i]
    ttouch[i] = 0
    for b in range(plane.shape[0]):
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
                if xiw[i, b, c] != 0.0:
                    xiw[i, b, c] = 0.0
            continue
        c0 = ri * w[i, 0]
        c1 = ri * w[i, 1]
        c2 = ri * w[i, 2]
        vr0 = v[i, 0] - (c1 * n2 - c2 * n1)
        vr1 = v[i, 1] - (c2 * n0 - c0 * n2)
        vr2 = v[i, 2] - (c0 * n1 - c1 * n0)
        vn = vr0 * n0 + vr1 * n1 + vr2 * n2
        fn, cdash = record_normal(law_w, m[i], ri, delta, -vn)
        fs0, fs1, fs2, s0, s1, s2 = _wall_tangential(
            law_w, disc[b, 4], ri, delta, fn, dt, (xiw[i, b, 0], xiw[i, b, 1], xiw[i, b, 2]),
            (n0, n1, n2), (vr0 - vn * n0, vr1 - vn * n1, vr2 - vn * n2))
        xiw[i, b, 0] = s0
        xiw[i, b, 1] = s1
        xiw[i, b, 2] = s2
        g0 = fn * n0 + fs0
        g1 = fn * n1 + fs1
        g2 = fn * n2 + fs2
        f0 += g0
        f1 += g1
        f2 += g2
        t0 -= ri * (n1 * fs2 - n2 * fs1)
        t1 -= ri * (n2 * fs0 - n0 * fs2)
        t2 -= ri * (n0 * fs1 - n1 * fs0)
        fb[i, b, 0] = g0
        fb[i, b, 1] = g1
        fb[i, b, 2] = g2
        hit = 1
        if b == 0:
            ttouch[i] = 1
    return hit, f0, f1, f2, t0, t1, t2


@njit(cache=True)
def sphere_forces(d, p, walls, pl, law, law_w, box, dt):
    """d.f, d.tq of each sphere from its records and then its planes, in a fixed order
    (parallel over spheres, each writing its own rows only); walls.fb per sphere and boundary;
    then walls.fwall, the force on each boundary, summed over the spheres in index order (those
    with a row of fb not zero: the others would add zeros). Returns (touching records of the
    half list, spheres on the target)."""
    n = d.x.shape[0]
    fb = walls.fb
    nb = fb.shape[1]
    near = np.empty(n, np.int8)
    npc = _forces_par(d.x, d.v, d.w, d.r, d.m, d.f, d.tq, p.istart, p.pj, p.img, p.xi, p.touch,
                      walls.xiw, fb, walls.ttouch, near, pl.plane, pl.disc, law, law_w, box, dt)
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
    return npc, nt


@njit(cache=True, inline="always")
def _half(i, j, im):
    """Whether record (j, im) of sphere i is in the half list (each pair once)."""
    return im != 0 or j > i


@njit(cache=True)
def contact_energy3(d, p, walls, pl, law, law_w, box):
    """(normal, tangential) spring energy of the model's contacts, J: a record with a mirror
    image counts half (the other half belongs to the mirrored part of the full slug)."""
    x, r = d.x, d.r
    en = 0.0
    et = 0.0
    for i in range(x.shape[0]):
        for k in range(p.istart[i], p.istart[i + 1]):
            j = p.pj[k]
            if not _half(i, j, p.img[k]):
                continue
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
    for i in range(x.shape[0]):
        for k in range(p.istart[i], p.istart[i + 1]):
            j = p.pj[k]
            if not _half(i, j, p.img[k]):
                continue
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
