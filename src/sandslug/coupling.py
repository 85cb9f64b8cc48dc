"""Disc ↔ FE-surface contact (paper §3.1, "Coupling of the discrete and finite element
calculations").

The structure's top surface is the polyline through its top nodes ``top`` (ordered along x_1);
segment k joins nodes top[k] and top[k+1], and along it the CST shape functions reduce to linear
interpolation. For a disc of centre p and radius R, the contact point on segment k is the closest
point c = a + s (b − a), the normal n = (p − c)/|p − c| points into the disc and the overlap is
δ_n = R − |p − c| (the paper's δ_n = r − D/2 with the sign of docs/paper-notes.md C9). The forces
are the contact law's (:mod:`sandslug.dem.laws`, Eqs 3.1–3.2) with m_eff = m_p (a disc against the
plate) and the friction μ = law.mu_w, in the same conventions as the disc–wall contact of
:mod:`sandslug.dem.contact`:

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

:func:`coupled_steps` fuses many steps of the coupled DEM/FE scheme in one kernel (the order of
one step is in its docstring); the coupled scenario (``sandslug.scenarios.coupled``) drives it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .dem.integrate import compute_forces, half_kick, kick_drift_rebuild
from .dem.laws import normal_energy, normal_force, tangential_energy, tangential_force
from .fe.constitutive import constants as fe_constants
from .fe.solver import advance_with as fe_advance_with
from .fe.solver import scratch as fe_scratch

# slots of Surface.out, written by surface_forces at each force evaluation
OUT_F1, OUT_F2 = 0, 1  # force of the sand on the structure, N per metre of depth
OUT_CONTACTS = 2  # number of disc–segment contacts
OUT_DASHPOT_POWER = 3  # power dissipated by the contacts' normal dashpots, W per metre
OUT_SPRING_ENERGY = 4  # energy stored in the contacts' springs, J per metre
N_OUT = 5


class Surface(NamedTuple):
    """The disc–structure contact: top (Ns,) int64 the surface's node ids, ordered along x_1;
    hist (N,) each disc's tangential spring against the surface; f_ext (Nn, 2) the contact forces
    on the structure's nodes (added into); out (N_OUT,) the accumulators OUT_*."""

    top: np.ndarray
    hist: np.ndarray
    f_ext: np.ndarray
    out: np.ndarray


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
def surface_forces(d, law, surf, xn, vn, dt):
    """Add disc–surface contact forces into the discs' d.f, d.tq and the nodes' surf.f_ext.

    ``d``: the discs (:class:`sandslug.dem.arrays.Discs`); ``law``: the contact law's parameters;
    ``xn``, ``vn`` (Nn, 2): the structure's node positions and velocities. ``surf.hist`` is reset
    for discs out of contact; ``surf.out`` receives the OUT_* slots. Velocities as given
    (half-step velocities of the explicit schemes). Returns nothing; arrays are updated in place.
    """
    xd = d.x
    vd = d.v
    wd = d.w
    r = d.r
    m = d.m
    fd = d.f
    tqd = d.tq
    top = surf.top
    xs_hist = surf.hist
    fnode = surf.f_ext
    out = surf.out
    mu = law.mu_w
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
            fn, cdamp = normal_force(law, m[i], delta, ddelta)  # Eq. (3.1), m_eff = m_p
            pdamp += cdamp * ddelta * ddelta
            espring += normal_energy(law, delta)
            ft = 0.0
            if k == bk:
                vt = rvx * tx + rvy * ty - wd[i] * R
                ft, xs = tangential_force(law, mu, xs_hist[i], vt, dt, fn)  # Eq. (3.2)
                xs_hist[i] = xs
                espring += tangential_energy(law, xs, xs)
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
    out[OUT_F1] = F1
    out[OUT_F2] = F2
    out[OUT_CONTACTS] = ncont
    out[OUT_DASHPOT_POWER] = pdamp
    out[OUT_SPRING_ENERGY] = espring


@njit(cache=True)
def coupled_steps(nsteps, dt, dt_fe_first, d, p, walls, law, box, surf, fs, fm):
    """``nsteps`` coupled DEM/FE steps in one kernel. One step:

    1. discs: half kick and drift (velocity Verlet), v^{n+½}, x^{n+1}; Verlet list rebuilt if due;
    2. structure (``fs``: FEArrays, ``fm``: FEModelArrays): one central-difference step with the
       contact forces f_ext^n (``surf.f_ext``), v^{n+½}, x^{n+1}, f_int^{n+1};
    3. forces at n+1: disc–disc and disc–wall, then disc–surface (:func:`surface_forces`) from the
       half-step velocities of both, which also gives f_ext^{n+1}, equal and opposite;
    4. discs: second half kick.

    ``dt_fe_first``: the structure's first step uses ½(dt_old + dt) after a change of dt, so that
    it receives exactly the impulse the discs' two half kicks gave (momentum stays exact). Stops
    after the step where the FE reports a failure. Returns (pair list, rebuilds, steps done, rc of
    the FE, work of the surface contact's dashpots).
    """
    rebuilds = 0
    damp = 0.0
    done = 0
    rc = 0
    # the FE laws' constants of the two step sizes (``law`` is the discs' contact law) and the
    # element loop's work arrays, once for the nsteps (not per step)
    mcon_first, fe_law = fe_constants(fm.mtab, dt_fe_first)
    mcon, _ = fe_constants(fm.mtab, dt)
    scr = fe_scratch(fm, mcon)
    for k in range(nsteps):
        p, rb = kick_drift_rebuild(d, p, walls, box, dt)
        rebuilds += rb
        if k == 0:
            rc = fe_advance_with(fs, fm, surf.f_ext, dt_fe_first, 1, scr, mcon_first, fe_law)
        else:
            rc = fe_advance_with(fs, fm, surf.f_ext, dt, 1, scr, mcon, fe_law)
        compute_forces(d, p, walls, law, box, dt)
        surf.f_ext[:, :] = 0.0
        surface_forces(d, law, surf, fs.x, fs.v, dt)
        half_kick(d, walls, dt)
        damp += surf.out[OUT_DASHPOT_POWER] * dt
        done += 1
        if rc != 0:
            break
    return p, rebuilds, done, rc, damp


def structure_catches_up(y, v, r, y_surf, v_surf, horizon, margin):
    """Whether the structure's surface may reach sand that left it (docs: the detached phase of
    :mod:`sandslug.scenarios.coupled`).

    The discs (centres ``y``, velocities ``v``, radii ``r`` in x_2, where they are now) fly on;
    the surface's highest node is at ``y_surf`` and its fastest moves at ``v_surf``. True when a
    disc that the surface gains on (v_surf > v) would be closer than ``margin`` to it after
    ``horizon`` more seconds. An elastic structure rebounding off the foundation (a slap onto a
    stiff densified core) oscillates about its mean velocity, so its surface can catch up with
    sand that left it moving only a little faster."""
    closing = v_surf - v
    gap = y - r - y_surf
    return bool(np.any((closing > 0.0) & (gap - closing * horizon < margin)))


def least_velocity(M, P_s, m, P_d, E, allowance=0.01):
    """The least x_2 velocity the structure's centre of mass can ever have from now on, while the
    structure (mass ``M``, x_2 momentum ``P_s``) and the discs (total mass ``m``, momentum
    ``P_d``) exchange momentum only with each other (nothing else acts on them in x_2: the
    foundation left behind, frictionless lateral walls or periodic), their total energy ``E``
    (kinetic, and elastic in the structure, the discs' contacts and the surface contact) never
    rising.

    In the frame of the common centre of mass (velocity V = (P_s + P_d)/(M + m)) the structure
    has momentum p and the discs −p, so their kinetic energy is at least p²/(2μ),
    μ = M m/(M + m) (Cauchy–Schwarz), and it is at most the energy not in the centre's motion,
    E_int = E − (P_s + P_d)²/(2(M + m)). Hence |p| ≤ √(2 μ E_int), and the structure's velocity
    stays ≥ V − √(2 μ E_int)/M. ``allowance`` × E is added to E_int for the integrators' energy
    error (the FE runs' 1e-3 to 4.4e-3 of docs/validation_fe.md, "The reference plates")."""
    Mt = M + m
    V = (P_s + P_d) / Mt
    E_int = max(E - 0.5 * (P_s + P_d) ** 2 / Mt, 0.0) + allowance * abs(E)
    mu = M * m / Mt
    return V - math.sqrt(2.0 * mu * E_int) / M
