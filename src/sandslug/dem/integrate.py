"""Velocity-Verlet time stepping of the discs (paper §3.1: Verlet, Newmark β = 0).

One step, as LAMMPS's ``fix nve/sphere`` + gran/hooke/history:

1. half kick  v += ½dt F/m, ω += ½dt T/I, and the walls' impulse J += ½dt F_wall
2. drift      x += dt v (periodic x_1 wrapped at list rebuilds)
3. forces     F(x(t+dt), v(t+½dt)): disc–disc (pair list) + disc–wall (+ any external forces)
4. half kick  v += ½dt F/m, ω += ½dt T/I, J += ½dt F_wall

Because the walls' impulse is accumulated with the same two half kicks as the discs' momentum, the
discs' momentum plus the impulse into all walls equals the initial momentum to round-off.

The building blocks (:func:`half_kick`, :func:`drift`, :func:`compute_forces`) are public so that a
coupled simulation can add the forces of a deformable surface between steps 3 and 4;
:func:`run_steps` fuses them for many steps in one kernel call (no Python in the loop).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .contact import LATERAL_PERIODIC, pair_forces, wall_forces
from .neighbours import build_pairs, displacement_halfdiag


@njit(cache=True)
def half_kick(v, w, f, tq, m, inertia, dt, J, fwall):
    h = 0.5 * dt
    for i in range(v.shape[0]):
        a = h / m[i]
        v[i, 0] += a * f[i, 0]
        v[i, 1] += a * f[i, 1]
        w[i] += h * tq[i] / inertia[i]
    for k in range(J.shape[0]):
        J[k, 0] += h * fwall[k, 0]
        J[k, 1] += h * fwall[k, 1]


@njit(cache=True)
def drift(x, v, dt):
    for i in range(x.shape[0]):
        x[i, 0] += dt * v[i, 0]
        x[i, 1] += dt * v[i, 1]


@njit(cache=True)
def wrap_periodic(x, width):
    for i in range(x.shape[0]):
        x[i, 0] -= width * np.floor(x[i, 0] / width)


@njit(cache=True)
def compute_forces(x, v, w, r, m, pi, pj, xi, xiw, kn, ks, beta, mu, mu_w, mu_lat, has_target,
                   target_y, lateral, width, top_y, dt, f, tq, fwall):
    """Zero f, tq and fill them with disc–disc and disc–wall forces; fwall gets the walls' forces.

    Returns (touching pairs, discs touching the target).
    """
    f[:, :] = 0.0
    tq[:] = 0.0
    npc = pair_forces(x, v, w, r, m, pi, pj, xi, kn, ks, beta, mu,
                      lateral == LATERAL_PERIODIC, width, dt, f, tq)
    nt = wall_forces(x, v, w, r, m, xiw, kn, ks, beta, mu_w, mu_lat, has_target, target_y,
                     lateral, width, top_y, dt, f, tq, fwall)
    return npc, nt


@njit(cache=True)
def kick_drift_rebuild(x, v, w, f, tq, r, m, inertia, x_ref, pi, pj, xi, J, fwall, dt, skin,
                       periodic, width):
    """Steps 1–2 (half kick, drift) and a pair-list rebuild if the displacement criterion asks.
    Returns (pi, pj, xi, 1 if rebuilt else 0)."""
    half_kick(v, w, f, tq, m, inertia, dt, J, fwall)
    drift(x, v, dt)
    if displacement_halfdiag(x, x_ref) > 0.5 * skin:
        if periodic:
            wrap_periodic(x, width)
        pi, pj, xi = build_pairs(x, r, skin, periodic, width, pi, pj, xi)
        x_ref[:, :] = x
        return pi, pj, xi, 1
    return pi, pj, xi, 0


@njit(cache=True)
def run_steps(nsteps, x, v, w, f, tq, r, m, inertia, x_ref, pi, pj, xi, xiw, J, fwall,
              kn, ks, beta, mu, mu_w, mu_lat, has_target, target_y, lateral, width, top_y, dt,
              skin):
    """Advance ``nsteps`` velocity-Verlet steps; rebuild the pair list when needed.

    f, tq, fwall must hold the forces of the current state on entry (as after a previous call or
    :func:`compute_forces`) and hold the new ones on exit. Returns (pi, pj, xi, rebuilds,
    touching pairs, discs touching the target) after the last step.
    """
    periodic = lateral == LATERAL_PERIODIC
    rebuilds = 0
    npc = 0
    nt = 0
    for _ in range(nsteps):
        pi, pj, xi, rb = kick_drift_rebuild(x, v, w, f, tq, r, m, inertia, x_ref, pi, pj, xi, J,
                                            fwall, dt, skin, periodic, width)
        rebuilds += rb
        npc, nt = compute_forces(x, v, w, r, m, pi, pj, xi, xiw, kn, ks, beta, mu, mu_w, mu_lat,
                                 has_target, target_y, lateral, width, top_y, dt, f, tq,
                                 fwall)
        half_kick(v, w, f, tq, m, inertia, dt, J, fwall)
    return pi, pj, xi, rebuilds, npc, nt
