"""The sphere system as plain arrays, with a thin Python driver around the 3D kernels.

:class:`SphereSystem` is the 3D sibling of :class:`sandslug.dem.state.DemSystem`: its attributes
are named like the fields of the kernels' structures (:mod:`.arrays3d`), packed for each kernel
call without copies; a checkpoint is those fields by name (:meth:`SphereSystem.state`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from ..errors import SandslugError
from .arrays3d import N_MIRRORS, Box3, Pairs3, Planes3, Spheres, Walls3
from .contact3d import contact_energy3, max_overlap3
from .integrate3d import compute_forces3, rebuild3, run_steps3
from .state import CHECKPOINT_LAYOUT, check_checkpoint_layout

_COUNTERS = ("t", "dt", "n_steps", "n_rebuilds", "n_pair_contacts", "n_target_contacts")
_MALLOC_SET = False


def keep_freed_memory() -> None:
    """Ask glibc's malloc (once per process; elsewhere nothing) to keep freed blocks up to
    32 MiB for reuse instead of handing them back to the system: each list rebuild allocates
    a new list of some MB and frees the old one, and with glibc's default thresholds every
    rebuild then page-faults its new memory in afresh (~13 ms of a ~40 ms rebuild of the
    rigid-3d slug on the development machine). Only the allocator's policy changes, never a
    result."""
    global _MALLOC_SET
    if _MALLOC_SET:
        return
    _MALLOC_SET = True
    try:
        import ctypes
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):  # not glibc (or not a C library we can open)
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    mallopt(M_MMAP_THRESHOLD, 32 << 20)  # glibc's largest
    mallopt(M_TRIM_THRESHOLD, 1 << 30)


@dataclass(frozen=True)
class Plane:
    """A rigid plane n·x = offset, sand on the side n points to; a disc of ``radius`` about
    ``centre`` (inf: infinite); ``mu`` the friction against it."""

    normal: tuple
    offset: float
    mu: float
    radius: float = math.inf
    centre: tuple = (0.0, 0.0, 0.0)


@dataclass
class SphereSystem:
    """Spheres, their contact records, the planes (``planes[0]`` the target) and the mirror
    planes x_1 = 0 (``mirror_x``) and x_2 = 0 (``mirror_y``); periodic in x_1 (period ``lx``)
    and/or x_2 (``ly``). ``model``: the contact law's description (a law module's model, with
    ``params()`` and ``wall_params()``)."""

    x: np.ndarray  # (N, 3) m
    v: np.ndarray  # (N, 3) m/s
    r: np.ndarray  # (N,) m
    m: np.ndarray  # (N,) kg
    model: object
    dt: float
    planes: Sequence[Plane] = ()
    periodic_x: bool = False
    periodic_y: bool = False
    lx: float = 0.0
    ly: float = 0.0
    mirror_x: bool = False
    mirror_y: bool = False
    skin: Optional[float] = None  # Verlet skin, m; None: 0.5 × mean diameter
    w: Optional[np.ndarray] = None  # (N, 3) rad/s
    t: float = 0.0
    n_steps: int = 0
    n_rebuilds: int = 0
    n_pair_contacts: int = 0
    n_target_contacts: int = 0
    f: np.ndarray = field(init=False)

    def __post_init__(self):
        keep_freed_memory()
        n = self.x.shape[0]
        self.x = np.ascontiguousarray(self.x, dtype=np.float64).reshape(n, 3)
        self.v = np.ascontiguousarray(self.v, dtype=np.float64).reshape(n, 3)
        self.r = np.ascontiguousarray(self.r, dtype=np.float64).reshape(n)
        self.m = np.ascontiguousarray(self.m, dtype=np.float64).reshape(n)
        self.w = (np.zeros((n, 3)) if self.w is None
                  else np.ascontiguousarray(self.w, dtype=np.float64).reshape(n, 3))
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise SandslugError(f"dt = {self.dt!r} must be a finite number > 0", "dt")
        if self.skin is None:
            self.skin = float(self.r.mean()) if n else 1.0
        for per, mir, L, ax in ((self.periodic_x, self.mirror_x, self.lx, "x_1"),
                                (self.periodic_y, self.mirror_y, self.ly, "x_2")):
            if per and mir:
                raise SandslugError(f"the {ax} axis cannot be periodic and a mirror", "symmetry")
            if per and L <= 2.0 * (2.0 * self.r.max() + self.skin):
                raise SandslugError(f"periodic length {L!r} m along {ax} must exceed "
                                    "2 × (2 r_max + skin)", "width")
        npl = len(self.planes)
        self.inertia = 0.4 * self.m * self.r**2  # spheres: I = (2/5) m r²
        self.f = np.zeros((n, 3))
        self.tq = np.zeros((n, 3))
        self.xiw = np.zeros((n, npl, 3))
        self.fb = np.zeros((n, npl + N_MIRRORS, 3))
        self.fwall = np.zeros((npl + N_MIRRORS, 3))
        self.J = np.zeros((npl + N_MIRRORS, 3))
        self.ttouch = np.zeros(n, np.int64)
        z = np.empty(0, np.int64)
        self.pi, self.pj, self.img, self.trec, self.touch = z, z.copy(), z.copy(), z.copy(), z.copy()
        self.xi, self.rf, self.rc = np.empty((0, 3)), np.empty((0, 3)), np.empty((0, 3))
        self.istart = np.zeros(n + 1, np.int64)
        self.tstart = np.zeros(n + 1, np.int64)
        self.x_ref = self.x.copy()
        pl = list(self.planes)
        self.pl_normal = np.array([p.normal for p in pl], float).reshape(npl, 3)
        self.pl_offset = np.array([p.offset for p in pl], float).reshape(npl)
        self.pl_centre = np.array([p.centre for p in pl], float).reshape(npl, 3)
        self.pl_radius = np.array([p.radius for p in pl], float).reshape(npl)
        self.pl_mu = np.array([p.mu for p in pl], float).reshape(npl)
        nrm = np.linalg.norm(self.pl_normal, axis=1) if npl else np.ones(0)
        self.pl_normal = self.pl_normal / nrm[:, None] if npl else self.pl_normal
        self.pl_plane = np.ascontiguousarray(np.column_stack([self.pl_normal, self.pl_offset]))
        self.pl_disc = np.ascontiguousarray(np.column_stack([self.pl_centre, self.pl_radius,
                                                             self.pl_mu]))
        self.law = self.model.params()
        self.law_w = self.model.wall_params()
        self.rebuild()
        self._forces(dt=0.0)

    # ------------------------------------------------------------------ the kernels' structures
    @property
    def spheres(self) -> Spheres:
        return Spheres(self.x, self.v, self.w, self.f, self.tq, self.r, self.m, self.inertia)

    @property
    def pairs(self) -> Pairs3:
        return Pairs3(self.pi, self.pj, self.img, self.xi, self.istart, self.tstart, self.trec,
                      self.rf, self.rc, self.touch, self.x_ref)

    @pairs.setter
    def pairs(self, p: Pairs3) -> None:
        (self.pi, self.pj, self.img, self.xi, self.istart, self.tstart, self.trec, self.rf,
         self.rc, self.touch, self.x_ref) = p

    @property
    def walls(self) -> Walls3:
        return Walls3(self.xiw, self.fb, self.fwall, self.J, self.ttouch)

    @property
    def plane_arrays(self) -> Planes3:
        return Planes3(self.pl_plane, self.pl_disc)

    @property
    def box(self) -> Box3:
        return Box3(bool(self.periodic_x), bool(self.periodic_y), float(self.lx), float(self.ly),
                    bool(self.mirror_x), bool(self.mirror_y), float(self.skin))

    def rebuild(self) -> None:
        self.pairs = rebuild3(self.spheres, self.pairs, self.box)
        self.n_rebuilds += 1

    def _forces(self, dt: Optional[float] = None) -> None:
        self.n_pair_contacts, self.n_target_contacts = compute_forces3(
            self.spheres, self.pairs, self.walls, self.plane_arrays, self.law, self.law_w,
            self.box, float(self.dt if dt is None else dt))

    def advance(self, nsteps: int) -> None:
        """``nsteps`` velocity-Verlet steps in one kernel call."""
        if nsteps <= 0:
            return
        p, nreb, self.n_pair_contacts, self.n_target_contacts = run_steps3(
            int(nsteps), self.spheres, self.pairs, self.walls, self.plane_arrays, self.law,
            self.law_w, self.box, float(self.dt))
        self.pairs = p
        self.n_rebuilds += nreb
        self.n_steps += nsteps
        self.t += nsteps * self.dt

    # ------------------------------------------------------------------ checkpoints
    def state(self, prefix: str = "") -> dict:
        st = {"layout": np.int64(CHECKPOINT_LAYOUT)}
        for name in ("spheres", "pairs", "walls"):
            s = getattr(self, name)
            st.update({f"{prefix}{name}_{k}": a for k, a in zip(s._fields, s)})
        st.update({f"{prefix}{k}": np.asarray(getattr(self, k)) for k in _COUNTERS})
        return st

    def restore(self, st: dict, prefix: str = "") -> None:
        check_checkpoint_layout(st)
        for name, struct in (("spheres", Spheres), ("pairs", Pairs3), ("walls", Walls3)):
            for k in struct._fields:
                setattr(self, k, np.array(st[f"{prefix}{name}_{k}"]))
        for k in _COUNTERS:
            setattr(self, k, type(getattr(self, k))(np.asarray(st[f"{prefix}{k}"])))

    # ------------------------------------------------------------------ diagnostics
    @property
    def n(self) -> int:
        return self.x.shape[0]

    def momentum(self) -> np.ndarray:
        return (self.m[:, None] * self.v).sum(axis=0)

    def kinetic_energy(self) -> tuple[float, float]:
        """(translational, rotational) kinetic energy of the model, J."""
        et = 0.5 * float(np.sum(self.m * np.einsum("ij,ij->i", self.v, self.v)))
        er = 0.5 * float(np.sum(self.inertia * np.einsum("ij,ij->i", self.w, self.w)))
        return et, er

    def elastic_energy(self) -> tuple[float, float]:
        return contact_energy3(self.spheres, self.pairs, self.walls, self.plane_arrays,
                               self.law, self.law_w, self.box)

    def max_overlap(self) -> tuple[float, int, int]:
        q, i, j = max_overlap3(self.spheres, self.pairs, self.walls, self.plane_arrays, self.box)
        return float(q), int(i), int(j)

    def total_energy(self) -> float:
        return sum(self.kinetic_energy()) + sum(self.elastic_energy())
