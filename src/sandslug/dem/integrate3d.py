"""Velocity-Verlet stepping of the spheres (the 3D sibling of :mod:`.integrate`).

One step, as LAMMPS's ``fix nve/sphere`` + gran/hooke/history: half kick (v, ω and the
boundaries' impulse J), drift, a list rebuild when the displacement criterion asks, the forces
(:mod:`.contact3d`: records, then the fixed-order gather), the second half kick. Every loop over
spheres or records is a ``prange`` whose iterations write only their own rows, and every sum runs
in a fixed order, so the result does not depend on the number of threads. :func:`run_steps3`
does a step's second half kick, the next step's first and its drift in one pass (the same
operations in the same order).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .arrays3d import Pairs3
from .contact3d import gather, record_forces
from .neighbours3d import build_pairs3, displacement_halfdiag3


@njit(parallel=True, cache=True)
def _kick(v, w, f, tq, m, inertia, h):
    """v += h f/m, ω += h T/I (arrays passed one by one: numba's parfors do not write through
    a NamedTuple's fields)."""
    for i in prange(v.shape[0]):
        a = h / m[i]
        b = h / inertia[i]
        for c in range(3):
            v[i, c] += a * f[i, c]
            w[i, c] += b * tq[i, c]


@njit(cache=True)
def half_kick3(d, walls, dt):
    """v += ½dt f/m, ω += ½dt T/I (spheres); J += ½dt f_wall (boundaries)."""
    _kick(d.v, d.w, d.f, d.tq, d.m, d.inertia, 0.5 * dt)
    h = 0.5 * dt
    for k in range(walls.J.shape[0]):
        for c in range(3):
            walls.J[k, c] += h * walls.fwall[k, c]


@njit(parallel=True, cache=True)
def drift3(x, v, dt):
    for i in prange(x.shape[0]):
        for c in range(3):
            x[i, c] += dt * v[i, c]


@njit(parallel=True, cache=True)
def _kicks_drift(v, w, f, tq, m, inertia, x, h, nkicks, dt):
    """``nkicks`` (1 or 2) half kicks v += h f/m, ω += h T/I, one after the other (the second
    half kick of a step and the first of the next, on the same forces), then the drift
    x += dt v: one pass, the same operations as :func:`half_kick3` and :func:`drift3`."""
    for i in prange(v.shape[0]):
        a = h / m[i]
        b = h / inertia[i]
        for c in range(3):
            for _ in range(nkicks):
                v[i, c] += a * f[i, c]
                w[i, c] += b * tq[i, c]
            x[i, c] += dt * v[i, c]


@njit(cache=True)
def _impulse(walls, h):
    """J += h f_wall (a half kick of the boundaries)."""
    for k in range(walls.J.shape[0]):
        for c in range(3):
            walls.J[k, c] += h * walls.fwall[k, c]


@njit(cache=True)
def rebuild3(d, p, box):
    """A new record list for the spheres as they are (periodic axes wrapped first), springs
    carried over; x_ref set to the current positions."""
    x = d.x
    if box.periodic_x or box.periodic_y:
        for i in range(x.shape[0]):
            if box.periodic_x:
                x[i, 0] -= box.lx * np.floor(x[i, 0] / box.lx)
            if box.periodic_y:
                x[i, 1] -= box.ly * np.floor(x[i, 1] / box.ly)
    q = build_pairs3(x, d.r, box, p)
    p.x_ref[:, :] = x
    return Pairs3(q.pi, q.pj, q.img, q.xi, q.istart, q.tstart, q.trec, q.rf, q.rc, q.touch,
                  p.x_ref)


@njit(cache=True)
def compute_forces3(d, p, walls, pl, law, law_w, box, dt):
    """Forces of the current state into d.f, d.tq, walls.fb, walls.fwall. Returns (touching
    records, spheres touching the target)."""
    npc = record_forces(d, p, law, box, dt)
    nt = gather(d, p, walls, pl, law_w, dt)
    return npc, nt


@njit(cache=True)
def run_steps3(nsteps, d, p, walls, pl, law, law_w, box, dt):
    """``nsteps`` velocity-Verlet steps; d.f, d.tq, walls.fwall hold the current forces on entry
    and the new ones on exit. Returns (record list, rebuilds, touching records, spheres on the
    target)."""
    rebuilds = 0
    npc = 0
    nt = 0
    h = 0.5 * dt
    for step in range(nsteps):
        # the half kick and drift of this step, fused with the last step's second half kick
        # (the same operations in the same order as half_kick3, drift3, half_kick3, …)
        nk = 1 if step == 0 else 2
        for _ in range(nk):
            _impulse(walls, h)
        _kicks_drift(d.v, d.w, d.f, d.tq, d.m, d.inertia, d.x, h, nk, dt)
        if displacement_halfdiag3(d.x, p.x_ref, box.mirror_x, box.mirror_y) > 0.5 * box.skin:
            p = rebuild3(d, p, box)
            rebuilds += 1
        npc, nt = compute_forces3(d, p, walls, pl, law, law_w, box, dt)
    if nsteps > 0:
        half_kick3(d, walls, dt)
    return p, rebuilds, npc, nt
