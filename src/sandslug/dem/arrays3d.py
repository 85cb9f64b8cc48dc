"""The sphere kernels' arguments as named structures (the 3D siblings of :mod:`.arrays`).

``Spheres``, ``Walls3``: arrays the kernels update in place; ``Pairs3``: the Verlet list of
contact records (a rebuild replaces it, the kernels that may rebuild return it); ``Planes3`` and
``Box3``: geometry, read only. Every field is a plain array or number, so a checkpoint is these
structures' fields by name (:meth:`sandslug.dem.state3d.SphereSystem.state`).

Boundaries (rows of ``Walls3.J``, ``Walls3.fwall`` and columns of ``Walls3.fb``): first the planes
of ``Planes3`` (row 0 the target), then the three mirror images, :data:`MIRROR_X` (the plane
x_1 = 0), :data:`MIRROR_Y` (x_2 = 0) and :data:`MIRROR_XY` (their corner image).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

N_MIRRORS = 3  # image kinds 1 (x_1 = 0), 2 (x_2 = 0), 3 (both): boundary rows P + img − 1


def mirror_row(n_planes: int, img: int) -> int:
    """The boundary row of image kind ``img`` (1, 2, 3) after ``n_planes`` planes."""
    return n_planes + img - 1


class Spheres(NamedTuple):
    """x (N, 3) centres, m; v (N, 3) velocities (at t + dt/2 between the two half kicks); w (N, 3)
    spins, rad/s; f (N, 3), tq (N, 3) force and torque at the current state; r (N,) radii;
    m (N,) masses, kg; inertia (N,) = (2/5) m r²."""

    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    f: np.ndarray
    tq: np.ndarray
    r: np.ndarray
    m: np.ndarray
    inertia: np.ndarray


class Pairs3(NamedTuple):
    """The contact records' list, sorted by (i, j, img): pi[k], pj[k] the spheres (pi < pj for
    img = 0; img = 1, 2, 3: j's mirror image across x_1 = 0, x_2 = 0 or both, any j, i itself
    too), xi (K, 3) each record's tangential spring; istart (N+1) the records of each i; tstart
    (N+1), trec: the real records (img = 0) in which each sphere is j, ascending (the gather's
    fixed order); rf (K, 3) the force on i and rc (K, 3) n × F_s of each record (scratch of the
    force pass), touch (K,) 1 where touching; x_ref (N, 3) the positions it was built at."""

    pi: np.ndarray
    pj: np.ndarray
    img: np.ndarray
    xi: np.ndarray
    istart: np.ndarray
    tstart: np.ndarray
    trec: np.ndarray
    rf: np.ndarray
    rc: np.ndarray
    touch: np.ndarray
    x_ref: np.ndarray


class Planes3(NamedTuple):
    """Rigid planes (row 0: the target): plane (P, 4) the unit normal n into the sand and the
    offset c of the plane n·x = c; disc (P, 5) a disc's centre on the plane, its radius (inf:
    an infinite plane; a sphere whose centre projects outside the disc does not touch it) and
    the friction μ against it."""

    plane: np.ndarray
    disc: np.ndarray


class Walls3(NamedTuple):
    """xiw (N, P, 3) each sphere's tangential spring against each plane; fb (N, P + 3, 3) the
    force each boundary exerts on each sphere (planes, then the mirror images), summed per
    boundary in sphere order into fwall (P + 3, 3), the force *on* each boundary; J (P + 3, 3)
    the impulse each boundary has received; ttouch (N,) 1 where a sphere touches the target."""

    xiw: np.ndarray
    fb: np.ndarray
    fwall: np.ndarray
    J: np.ndarray
    ttouch: np.ndarray


class Box3(NamedTuple):
    """Periodicity (period lx in x_1, ly in x_2), the mirror planes x_1 = 0 and x_2 = 0 (sand on
    their positive side; a mirror axis is not periodic), and the Verlet skin, m."""

    periodic_x: bool
    periodic_y: bool
    lx: float
    ly: float
    mirror_x: bool
    mirror_y: bool
    skin: float
