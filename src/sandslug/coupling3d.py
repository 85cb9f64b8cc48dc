"""Sphere ↔ hex-surface contact and the sand's sub-steps within one FE step (the 3D sibling of
:mod:`sandslug.coupling`; issue 23 item 4).

The struck surface is the plate's front face: the quads ``quads`` (Nf, 4) of the top level of
the hex mesh, counter-clockwise seen from the sand (outward normal +x_3). Along a face the hex's
trilinear shape functions reduce to the bilinear x(ξ, η) = Σ N_a(ξ, η) x_a, ξ, η ∈ [−1, 1].

Geometry of one sphere (centre p, radius R) and one face: the closest point c = x(ξ*, η*) by
Gauss–Newton on |x(ξ, η) − p|² from the face's centre (three iterations, clamped to the face:
exact for a parallelogram after one), the face normal n_f = x_,ξ × x_,η / |…| there. Inside the
face, n = n_f and the gap g = (p − c)·n_f (negative: the centre below the face, still one
contact); on an edge or corner (clamped), n = (p − c)/|p − c| and g = |p − c| where p lies in
front of the face. The sphere's one surface contact is its nearest face (smallest |p − c|, ties
to the lowest face index); δ = R − g > 0 touches. A sphere over the edge shared by two faces
gets the same point from both: one contact, continuous across the edge.

The force is the contact law's sphere–wall force (:func:`sandslug.dem.contact3d.wall_force`, the
planes' own, over :mod:`sandslug.dem.laws`' ``record_normal``, ``record_tangential``; m_eff = m_p, r_eff = R, μ = the wall friction), from the relative
velocity of the contact point v_r = v_p − R ω × n − v_c with v_c = Σ N_a v_a; the tangential
spring (one per sphere, ``hist``) is carried and rotated as against a plane. The sphere receives
F and −R n × F_s; node a receives −N_a(ξ*, η*) F: the coupling conserves linear momentum
exactly. The per-sphere contacts are found in parallel (each sphere writes its own row), then
scattered onto the nodes in sphere order (serial): 1, 2 or N threads give the same bits.

Faces near a sphere come from a plan grid (x_1, x_2) of the faces' bounding boxes widened by
``margin`` (the largest radius and the plate's in-plane motion over the grid's life): the face
under a sphere's centre is listed in the cell that holds it.

Sub-cycling (:func:`sand_substeps`): one FE step Δ = k dt (central difference, the sand's
forces of the previous Δ as f_ext) moves the nodes from x^n to x^{n+1} at v^{n+½}; the sand then
takes its k velocity-Verlet steps against the surface interpolated linearly, x^n + (τ − t_n)
v^{n+½}, and every half kick's impulse on the nodes, ½ dt f_node, is summed into ``J_node``,
which the next FE step applies (centred on its time: ``scenarios/coupled3d.py``). Nothing is
lost: sand + structure + the impulse not yet applied + the supports' and the mirror planes'
impulse = the slug's momentum.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .dem.integrate3d import compute_forces3, drift3, half_kick3, rebuild3
from .dem.contact3d import wall_force
from .dem.neighbours3d import displacement_halfdiag3

# slots of Surface3.out
OUT_F = 0  # 0, 1, 2: the sand's force on the structure (N, the model's)
OUT_CONTACTS = 3  # spheres touching the surface
N_OUT = 4
GAUSS_NEWTON = 3  # closest-point iterations


class Surface3(NamedTuple):
    """The sphere–surface contact: quads (Nf, 4) node ids; grid (6,) x0, y0, cell, nx, ny,
    margin of the face grid with start (nx ny + 1,), faces (·,) its CSR lists; hist (N, 3) each
    sphere's tangential spring; face (N,) its contact face (−1: none); wts (N, 4) the shape
    functions at its contact point; geo (N, 7) its normal n, overlap δ and the contact point's
    velocity v_c; fs (N, 3) its force from the surface; f_node (Nn, 3) the
    sand's force on the nodes; out (N_OUT,) the OUT_* slots."""

    quads: np.ndarray
    grid: np.ndarray
    start: np.ndarray
    faces: np.ndarray
    hist: np.ndarray
    face: np.ndarray
    wts: np.ndarray
    geo: np.ndarray
    fs: np.ndarray
    f_node: np.ndarray
    out: np.ndarray


@njit(cache=True)
def face_grid(x, quads, margin):
    """(grid, start, faces): a uniform plan grid (cell = the mean face's size) of the faces'
    bounding boxes widened by ``margin``, as CSR lists of face ids in ascending order."""
    nf = quads.shape[0]
    lo = np.empty((nf, 2))
    hi = np.empty((nf, 2))
    size = 0.0
    for f in range(nf):
        for c in range(2):
            a = x[quads[f, 0], c]
            b = a
            for k in range(1, 4):
                q = x[quads[f, k], c]
                a = min(a, q)
                b = max(b, q)
            lo[f, c] = a - margin
            hi[f, c] = b + margin
            size += b - a
    h = max(size / (2.0 * nf), 1e-12)
    x0 = lo[:, 0].min()
    y0 = lo[:, 1].min()
    nx = int((hi[:, 0].max() - x0) / h) + 1
    ny = int((hi[:, 1].max() - y0) / h) + 1
    count = np.zeros(nx * ny + 1, np.int64)
    for f in range(nf):
        for ix in range(int((lo[f, 0] - x0) / h), int((hi[f, 0] - x0) / h) + 1):
            for iy in range(int((lo[f, 1] - y0) / h), int((hi[f, 1] - y0) / h) + 1):
                count[ix * ny + iy + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    faces = np.empty(start[-1], np.int64)
    for f in range(nf):
        for ix in range(int((lo[f, 0] - x0) / h), int((hi[f, 0] - x0) / h) + 1):
            for iy in range(int((lo[f, 1] - y0) / h), int((hi[f, 1] - y0) / h) + 1):
                faces[fill[ix * ny + iy]] = f
                fill[ix * ny + iy] += 1
    grid = np.array([x0, y0, h, float(nx), float(ny), margin])
    return grid, start, faces


@njit(cache=True, inline="always")
def _shape(xi, eta):
    return (0.25 * (1 - xi) * (1 - eta), 0.25 * (1 + xi) * (1 - eta),
            0.25 * (1 + xi) * (1 + eta), 0.25 * (1 - xi) * (1 + eta))


@njit(cache=True, inline="always")
def _point(xs, q, xi, eta):
    """x(ξ, η), x_,ξ and x_,η of face ``q`` (scalars)."""
    N0, N1, N2, N3 = _shape(xi, eta)
    a0, a1, a2 = xs[q[0], 0], xs[q[0], 1], xs[q[0], 2]
    b0, b1, b2 = xs[q[1], 0], xs[q[1], 1], xs[q[1], 2]
    c0, c1, c2 = xs[q[2], 0], xs[q[2], 1], xs[q[2], 2]
    d0, d1, d2 = xs[q[3], 0], xs[q[3], 1], xs[q[3], 2]
    e = 1.0 - eta
    f = 1.0 + eta
    g = 1.0 - xi
    h = 1.0 + xi
    return (N0 * a0 + N1 * b0 + N2 * c0 + N3 * d0, N0 * a1 + N1 * b1 + N2 * c1 + N3 * d1,
            N0 * a2 + N1 * b2 + N2 * c2 + N3 * d2,
            0.25 * ((b0 - a0) * e + (c0 - d0) * f), 0.25 * ((b1 - a1) * e + (c1 - d1) * f),
            0.25 * ((b2 - a2) * e + (c2 - d2) * f),
            0.25 * ((d0 - a0) * g + (c0 - b0) * h), 0.25 * ((d1 - a1) * g + (c1 - b1) * h),
            0.25 * ((d2 - a2) * g + (c2 - b2) * h))


@njit(cache=True)
def closest_point(p0, p1, p2, xs, q):
    """(ξ, η, c_1, c_2, c_3, n_1, n_2, n_3, clamped): the point c of face ``q`` (4 node ids into
    ``xs``) nearest to p and the face's unit normal n_f there (module docstring)."""
    xi = 0.0
    eta = 0.0
    clamped = False
    for _ in range(GAUSS_NEWTON):
        x0, x1, x2, u0, u1, u2, s0, s1, s2 = _point(xs, q, xi, eta)
        r0 = p0 - x0
        r1 = p1 - x1
        r2 = p2 - x2
        a11 = u0 * u0 + u1 * u1 + u2 * u2
        a22 = s0 * s0 + s1 * s1 + s2 * s2
        a12 = u0 * s0 + u1 * s1 + u2 * s2
        b1 = u0 * r0 + u1 * r1 + u2 * r2
        b2 = s0 * r0 + s1 * r1 + s2 * r2
        det = a11 * a22 - a12 * a12
        xi_n = xi + (a22 * b1 - a12 * b2) / det
        eta_n = eta + (a11 * b2 - a12 * b1) / det
        clamped = xi_n > 1.0 or xi_n < -1.0 or eta_n > 1.0 or eta_n < -1.0
        xi = min(1.0, max(-1.0, xi_n))
        eta = min(1.0, max(-1.0, eta_n))
    x0, x1, x2, u0, u1, u2, s0, s1, s2 = _point(xs, q, xi, eta)
    n0 = u1 * s2 - u2 * s1
    n1 = u2 * s0 - u0 * s2
    n2 = u0 * s1 - u1 * s0
    L = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    return xi, eta, x0, x1, x2, n0 / L, n1 / L, n2 / L, clamped


@njit(parallel=True, cache=True)
def _geometry(x, r, quads, grid, start, faces, xs, vs, zmax, face, wts, geo):
    """Step 1: each sphere's one surface contact (module docstring): face[i] (−1: none),
    wts[i] its shape functions, geo[i] = (n, δ, v_c)."""
    x0, y0, h = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    for i in prange(x.shape[0]):
        face[i] = -1
        R = r[i]
        p0, p1, p2 = x[i, 0], x[i, 1], x[i, 2]
        ix = int(math.floor((p0 - x0) / h))
        iy = int(math.floor((p1 - y0) / h))
        if p2 - R > zmax or ix < 0 or iy < 0 or ix >= nx or iy >= ny:
            continue
        cell = ix * ny + iy
        best = 1e300
        bf = -1
        bxi = 0.0
        beta = 0.0
        g = 0.0
        n0 = 0.0
        n1 = 0.0
        n2 = 0.0
        for s in range(start[cell], start[cell + 1]):
            fc = faces[s]
            xi, eta, c0, c1, c2, f0, f1, f2, clamped = closest_point(p0, p1, p2, xs,
                                                                      quads[fc])
            d0, d1, d2 = p0 - c0, p1 - c1, p2 - c2
            dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            side = d0 * f0 + d1 * f1 + d2 * f2
            if dist >= best or side < -R:
                continue
            if clamped:
                if side <= 0.0 or dist == 0.0:
                    continue
                gg, m0, m1, m2 = dist, d0 / dist, d1 / dist, d2 / dist
            else:
                gg, m0, m1, m2 = side, f0, f1, f2
            best, bf, bxi, beta, g, n0, n1, n2 = dist, fc, xi, eta, gg, m0, m1, m2
        delta = R - g
        if bf < 0 or delta <= 0.0:
            continue
        q = quads[bf]
        N0, N1, N2, N3 = _shape(bxi, beta)
        face[i] = bf
        wts[i, 0] = N0
        wts[i, 1] = N1
        wts[i, 2] = N2
        wts[i, 3] = N3
        geo[i, 0] = n0
        geo[i, 1] = n1
        geo[i, 2] = n2
        geo[i, 3] = delta
        for c in range(3):
            geo[i, 4 + c] = (N0 * vs[q[0], c] + N1 * vs[q[1], c] + N2 * vs[q[2], c]
                             + N3 * vs[q[3], c])


@njit(parallel=True, cache=True)
def _law(v, w, r, m, f, tq, face, geo, hist, fs, law_w, mu, dt):
    """Step 2: the law's force of each touching sphere (module docstring), added into f, tq,
    kept in fs; the tangential springs of the others reset."""
    for i in prange(v.shape[0]):
        if face[i] < 0:
            for c in range(3):
                hist[i, c] = 0.0
                fs[i, c] = 0.0
            continue
        (g0, g1, g2), (a0, a1, a2), (s0, s1, s2) = wall_force(
            law_w, mu, r[i], m[i], v, w, i, (geo[i, 0], geo[i, 1], geo[i, 2]), geo[i, 3],
            (geo[i, 4], geo[i, 5], geo[i, 6]), (hist[i, 0], hist[i, 1], hist[i, 2]), dt)
        hist[i, 0] = s0
        hist[i, 1] = s1
        hist[i, 2] = s2
        f[i, 0] += g0
        f[i, 1] += g1
        f[i, 2] += g2
        tq[i, 0] += a0
        tq[i, 1] += a1
        tq[i, 2] += a2
        fs[i, 0] = g0
        fs[i, 1] = g1
        fs[i, 2] = g2


@njit(cache=True)
def surface_forces3(d, law_w, mu, surf, xs, vs, dt):
    """The surface's forces on the spheres ``d`` (added into d.f, d.tq) at node positions ``xs``
    and velocities ``vs`` (Nn, 3); surf.f_node := the sand's force on each node, summed in
    sphere order; surf.out the totals. Returns the spheres touching."""
    zmax = -1e300
    q = surf.quads
    for fc in range(q.shape[0]):
        for k in range(4):
            zmax = max(zmax, xs[q[fc, k], 2])
    _geometry(d.x, d.r, q, surf.grid, surf.start, surf.faces, xs, vs, zmax, surf.face,
              surf.wts, surf.geo)
    _law(d.v, d.w, d.r, d.m, d.f, d.tq, surf.face, surf.geo, surf.hist, surf.fs, law_w, mu, dt)
    fn = surf.f_node
    fn[:, :] = 0.0
    F0 = 0.0
    F1 = 0.0
    F2 = 0.0
    nc = 0
    for i in range(d.x.shape[0]):
        fc = surf.face[i]
        if fc < 0:
            continue
        nc += 1
        for k in range(4):
            a = q[fc, k]
            wk = surf.wts[i, k]
            fn[a, 0] -= wk * surf.fs[i, 0]
            fn[a, 1] -= wk * surf.fs[i, 1]
            fn[a, 2] -= wk * surf.fs[i, 2]
        F0 -= surf.fs[i, 0]
        F1 -= surf.fs[i, 1]
        F2 -= surf.fs[i, 2]
    surf.out[OUT_F] = F0
    surf.out[OUT_F + 1] = F1
    surf.out[OUT_F + 2] = F2
    surf.out[OUT_CONTACTS] = nc
    return nc


@njit(cache=True)
def _book(J_node, f_node, h):
    for a in range(J_node.shape[0]):
        for c in range(3):
            J_node[a, c] += h * f_node[a, c]


@njit(cache=True)
def sand_substeps(k, dt, d, p, walls, pl, law, law_w, mu, box, surf, x_old, x_new, vs,
                  J_node, xs):
    """The sand's ``k`` velocity-Verlet steps of ``dt`` over one FE step (module docstring):
    the surface at x_old + (j/k)(x_new − x_old), j = 1..k, velocity ``vs``; the half kicks'
    impulses on the nodes summed into J_node. d.f, d.tq, surf.f_node hold the forces at the
    start on entry and at the end on exit. Returns (records, rebuilds, touching records)."""
    rebuilds = 0
    npc = 0
    h = 0.5 * dt
    for j in range(k):
        half_kick3(d, walls, dt)
        _book(J_node, surf.f_node, h)
        drift3(d.x, d.v, dt)
        if displacement_halfdiag3(d.x, p.x_ref, box.mirror_x, box.mirror_y) > 0.5 * box.skin:
            p = rebuild3(d, p, box)
            rebuilds += 1
        s = (j + 1.0) / k
        for a in range(xs.shape[0]):
            for c in range(3):
                xs[a, c] = x_old[a, c] + s * (x_new[a, c] - x_old[a, c])
        npc, _ = compute_forces3(d, p, walls, pl, law, law_w, box, dt)
        surface_forces3(d, law_w, mu, surf, xs, vs, dt)
        half_kick3(d, walls, dt)
        _book(J_node, surf.f_node, h)
    return p, rebuilds, npc


def surface_quads(mesh) -> np.ndarray:
    """The front (struck) face's quads of a layered plate mesh (:class:`sandslug.fe.mesh3d.
    Mesh3D`): the outer faces whose four nodes lie on its top level, ordered counter-clockwise
    seen from +x_3."""
    q, _, n = mesh.surface()
    top = np.zeros(mesh.n_nodes, bool)
    top[mesh.top] = True
    keep = top[q].all(axis=1) & (n[:, 2] > 0.5)
    return np.ascontiguousarray(q[keep], dtype=np.int64)


def new_surface(quads: np.ndarray, n_spheres: int, n_nodes: int, x: np.ndarray,
                margin: float) -> Surface3:
    """A :class:`Surface3` for ``n_spheres`` against ``quads`` of a mesh at ``x``."""
    grid, start, faces = face_grid(np.ascontiguousarray(x), quads, float(margin))
    return Surface3(quads, grid, start, faces, np.zeros((n_spheres, 3)),
                    np.full(n_spheres, -1, np.int64), np.zeros((n_spheres, 4)),
                    np.zeros((n_spheres, 7)), np.zeros((n_spheres, 3)), np.zeros((n_nodes, 3)), np.zeros(N_OUT))


def regrid(surf: Surface3, x: np.ndarray) -> Surface3:
    """The surface with its face grid rebuilt for nodes at ``x`` (its other arrays kept)."""
    grid, start, faces = face_grid(np.ascontiguousarray(x), surf.quads, float(surf.grid[5]))
    return surf._replace(grid=grid, start=start, faces=faces)


@njit(cache=True)
def plan_drift(x, x_grid, nodes):
    """The largest in-plane displacement of ``nodes`` between ``x_grid`` and ``x`` (m)."""
    u = 0.0
    for a in nodes:
        d0 = x[a, 0] - x_grid[a, 0]
        d1 = x[a, 1] - x_grid[a, 1]
        u = max(u, d0 * d0 + d1 * d1)
    return math.sqrt(u)


@njit(cache=True)
def fe_load(J_node, f_now, f_prev, J_lag, Dt, f_ext):
    """The FE step's load (scenarios/coupled3d.py, ``_fe_step``): A = J + ½Δ (F(t_n) −
    F(t_{n−1})) as the force f_ext = A/Δ; J_lag += J − A; f_prev := F(t_n); J := 0."""
    h = 0.5 * Dt
    for a in range(J_node.shape[0]):
        for c in range(3):
            A = J_node[a, c] + h * (f_now[a, c] - f_prev[a, c])
            J_lag[a, c] += J_node[a, c] - A
            f_prev[a, c] = f_now[a, c]
            J_node[a, c] = 0.0
            f_ext[a, c] = A / Dt


# ------------------------------------------------------------------ the spheres stepped
def stepped_set(x, v, r, anchor, skin, T, mirror_x, mirror_y, isolated_only=True) -> np.ndarray:
    """The spheres that must be stepped over the next ``T`` (a mask): the ``anchor``s (those
    touching something or within reach of the face or of their own mirror image) and every
    sphere linked to one by a chain of spheres that, flying on at their velocities, could
    come within ``skin`` of each other (or of the other's mirror image) within T:
    |x_i − x_j| ≤ r_i + r_j + skin + T |v_i − v_j|. The others (the chains without an anchor)
    touch nothing stepped over T: they may fly on ballistically, their collisions among
    themselves not resolved — unless ``isolated_only`` (the default), where every sphere with
    such a link is stepped, and those that fly on can touch nothing at all over T. The
    candidates: pairs within 2 r_max + 3 skin (both slower than
    skin/T), and around each faster sphere within r_max + r_i + skin + T (|v_i| + max |v|)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    act = np.array(anchor, dtype=bool)
    n = len(act)
    if act.all() or not (act.any() or isolated_only):
        return act
    speed = np.sqrt(np.einsum("ij,ij->i", v, v))
    vmax, rmax = float(speed.max()), float(r.max())
    R = 2.0 * rmax + 3.0 * skin
    fast = np.flatnonzero(speed * T > skin)
    reach = rmax + r[fast] + skin + T * (speed[fast] + vmax)
    far = max(R, float(reach.max()) if len(fast) else 0.0)
    # the points: the spheres, and the mirror images of those within ``far`` of a mirror plane
    pts, vel, own = [x], [v], [np.arange(n)]
    signs = [(-1.0, 1.0)] if mirror_x else []
    if mirror_y:
        signs += [(1.0, -1.0)] + ([(-1.0, -1.0)] if mirror_x else [])
    for a, b in signs:
        near = np.flatnonzero(((x[:, 0] < far) | (a > 0)) & ((x[:, 1] < far) | (b > 0)))
        s_ = np.array([a, b, 1.0])
        pts.append(x[near] * s_)
        vel.append(v[near] * s_)
        own.append(near)
    P, V, O = np.concatenate(pts), np.concatenate(vel), np.concatenate(own)
    tree = cKDTree(P)
    e = [tree.query_pairs(R, output_type="ndarray").reshape(-1, 2)]
    if len(fast):
        lists = tree.query_ball_point(x[fast], reach)
        cnt = np.fromiter((len(q) for q in lists), np.int64, len(lists))
        if cnt.sum():
            e.append(np.column_stack([np.repeat(fast, cnt),
                                      np.concatenate([np.asarray(q, np.int64) for q in lists])]))
    e = np.concatenate(e)
    e = e[(e[:, 0] < n) | (e[:, 1] < n)]  # a pair of images is the mirror of a real pair
    p, q = e[:, 0], e[:, 1]
    d = np.linalg.norm(P[p] - P[q], axis=1)
    dv = np.linalg.norm(V[p] - V[q], axis=1)
    i, j = O[p], O[q]
    link = (d <= r[i] + r[j] + skin + T * dv) & (i != j)
    if not link.any():
        return act
    if not isolated_only:
        g = coo_matrix((np.ones(int(link.sum()), np.int8), (i[link], j[link])), shape=(n, n))
        _, label = connected_components(g, directed=False)
        return np.isin(label, np.unique(label[act]))
    act[i[link]] = True
    act[j[link]] = True
    return act


def subset_pairs(p, keep: np.ndarray, new_index: np.ndarray, n_new: int):
    """The record list ``p`` (a :class:`sandslug.dem.arrays3d.Pairs3`) of the spheres kept
    (``keep`` over its spheres), renumbered by ``new_index`` (ascending) into a system of
    ``n_new``: the old list a rebuild carries springs, forces and touch flags from."""
    from .dem.arrays3d import Pairs3

    k = keep[p.pi] & keep[p.pj]
    pi, pj = new_index[p.pi[k]], new_index[p.pj[k]]
    istart = np.zeros(n_new + 1, np.int64)
    np.cumsum(np.bincount(pi, minlength=n_new), out=istart[1:])
    z = np.empty(0, np.int64)
    return Pairs3(pi, pj, p.img[k].copy(), p.xi[k].copy(), istart, np.zeros(n_new + 1, np.int64),
                  z, p.rf[k].copy(), p.rc[k].copy(), p.touch[k].copy(), np.zeros((n_new, 3)))


def subset_surface(surf: Surface3, rows: np.ndarray, n_new: int) -> Surface3:
    """``surf`` for a new set of ``n_new`` spheres: row i of its per-sphere arrays from old row
    ``rows[i]`` (−1: a sphere that touches nothing: no contact, no spring)."""
    old = rows >= 0
    out = {}
    for name, fill in (("hist", 0.0), ("face", -1), ("wts", 0.0), ("geo", 0.0), ("fs", 0.0)):
        a = getattr(surf, name)
        b = np.full((n_new,) + a.shape[1:], fill, dtype=a.dtype)
        b[old] = a[rows[old]]
        out[name] = b
    return surf._replace(**out)
