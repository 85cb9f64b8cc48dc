"""Explicit updated-Lagrangian 3D solver on hexahedra: the 2D solver's scheme in three dimensions.

One central-difference step (Newmark β = 0, lumped mass), as in :mod:`sandslug.fe.solver`:

1. v^{n+1/2} = v^{n−1/2} + dt (f_ext^n − f_int^n)/m, then the supports (:class:`Supports3D`:
   held dofs, the compression-only foundation x_3 ≥ 0) and the momentum they remove booked as
   their reaction impulse, by direction (:func:`update_nodes`, serial: its sums in node order);
2. x^{n+1} = x^n + dt v^{n+1/2};
3. the element loop (:func:`sandslug.fe.hex.hex_elements`, ``prange`` over blocks of hexes, each
   hex writing only its own rows and its 24 nodal forces, four hexes at a time in SIMD lanes),
   then f_int^{n+1} gathered per node in a fixed order (:func:`gather_forces`), the dissipations
   summed over hexes in order: 1, 2 or N threads give the same bits.

:func:`step` keeps the loop's work arrays (:class:`HexScratch`) on the state between calls;
:func:`advance3` makes them per call, :func:`advance3_with` takes them from its caller.

Units SI, whole 3D model (forces N, momenta N s, energies J: of the model, a quarter of the plate
for a quarter model; the scenarios scale by ``Mesh3D.factor``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numba as nb
import numpy as np

from ..errors import BlowUpError, SandslugError
from . import constitutive as C
from . import materials as M
from .constitutive.layout import E, KIND, NU, RHO
from .hex import (BLOCK, DT_FACTOR, ETA_N, FACES, G, N_T, N_W, XI_N, ZETA_N, coef, hex_elements,
                  inverse_at)
from .laws3d import FOAM_ID, N_HIST3, compaction3
from .mesh3d import Mesh3D
from .supports3d import Supports3D, plate_supports  # noqa: F401  (their home before)

# accumulator slots (state.acc)
A_J = 0  # 0, 1, 2: the supports' impulse on the structure in x_1, x_2, x_3 (N s)
A_JE = 3  # 3, 4, 5: applied external impulse
A_W_EXT = 6
A_W_INT = 7
A_D_PLASTIC = 8
A_D_VISCOUS = 9
A_D_CONTACT = 10  # kinetic energy removed by the unattached foundation
A_STEPS = 11
A_BAD = 12
A_KE_N = 13
A_EEL_N = 14
A_T_WEXT = 15
A_T_WINT = 16
A_T_DCON = 17
A_L_DPL = 18
A_L_DVI = 19
N_ACC = 24

CHECKPOINT_ARRAYS = ("x", "v", "f_int", "sig", "hist", "acc")
# below this many hexes :func:`step` runs on one thread (the results are the same bits either way;
# benchmarks/fe3d.py measures the threads' gain)
PARALLEL_MIN_HEXES = 2000


class FE3Arrays(NamedTuple):
    """What a step changes: x, v (Nn, 3), m (Nn,), f_int (Nn, 3), sig (Np, 6), hist (Np,
    N_HIST3), vol0 (Np,), acc (N_ACC,); Np = 8 × hexes."""

    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    f_int: np.ndarray
    sig: np.ndarray
    hist: np.ndarray
    vol0: np.ndarray
    acc: np.ndarray


class FE3ModelArrays(NamedTuple):
    """What it only reads: hexes (Nh, 8), mat (Nh,), mtab, the supports ``fixed`` (Nn, 3) and
    ``contact`` (Nn,), the nodes' CSR of (hex, local node) entries (Mesh3D.node_csr)."""

    hexes: np.ndarray
    mat: np.ndarray
    mtab: np.ndarray
    fixed: np.ndarray
    contact: np.ndarray
    node_ptr: np.ndarray
    node_ref: np.ndarray


class HexScratch(NamedTuple):
    """The element loop's work arrays (:func:`scratch3`; :func:`step` keeps them on the state):
    per block of hex.BLOCK hexes (row b), the tables of hex.py's layout: W (Nb, N_W BLOCK) the
    gathered nodes, σ^n, λ, μ; T (Nb, N_T BLOCK) trial stresses and mid-step volumes; FH (Nb,
    24 BLOCK) nodal forces; OK (Nb, BLOCK); and per hex DP, DV, EE (Nh,) its dissipations and
    elastic energy."""

    W: np.ndarray
    T: np.ndarray
    FH: np.ndarray
    OK: np.ndarray
    DP: np.ndarray
    DV: np.ndarray
    EE: np.ndarray


@nb.njit(cache=True)
def scratch3(nh):
    """The :class:`HexScratch` of nh hexes (every entry the loop reads it writes first)."""
    nb_ = (nh + BLOCK - 1) // BLOCK
    return HexScratch(np.empty((nb_, N_W * BLOCK)), np.empty((nb_, N_T * BLOCK)),
                      np.empty((nb_, 24 * BLOCK)), np.empty((nb_, BLOCK), dtype=np.bool_),
                      np.empty(nh), np.empty(nh), np.empty(nh))


@nb.njit(cache=True, parallel=True)
def gather_forces(f_int, FH, node_ptr, node_ref):
    """f_int[n] = Σ of FH over the (hex, local node) entries of node n in CSR order
    (``node_ref`` = 3 × (8h + i); FH (blocks, 24 BLOCK), :class:`HexScratch`): a fixed
    order, whatever the threads."""
    for n in nb.prange(f_int.shape[0]):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        for j in range(node_ptr[n], node_ptr[n + 1]):
            r = node_ref[j]
            h = r // 24
            c = r - 24 * h
            b = h // BLOCK
            o = c * BLOCK + h - b * BLOCK
            fx += FH[b, o]
            fy += FH[b, o + BLOCK]
            fz += FH[b, o + 2 * BLOCK]
        f_int[n, 0] = fx
        f_int[n, 1] = fy
        f_int[n, 2] = fz


@nb.njit(cache=True, inline="always")
def node_comp(x, v, back, hexes, h, d):
    """(c1 … c7) of component d of x − back·v at the nodes of hex h."""
    n = hexes[h]
    return coef(x[n[0], d] - back * v[n[0], d], x[n[1], d] - back * v[n[1], d],
                x[n[2], d] - back * v[n[2], d], x[n[3], d] - back * v[n[3], d],
                x[n[4], d] - back * v[n[4], d], x[n[5], d] - back * v[n[5], d],
                x[n[6], d] - back * v[n[6], d], x[n[7], d] - back * v[n[7], d])


@nb.njit(cache=True, error_model="numpy")
def energy_density3(s, o, E_, nu, ps):
    """2 × the stored energy per unit volume σ_s:C^{−1}:σ_s of row o of ``s`` (isotropic), of
    the skeleton's stress σ_s = σ + p_s I (p_s: a fully compacted foam's pressure, else 0)."""
    a, b, c = s[o, 0] + ps, s[o, 1] + ps, s[o, 2] + ps
    w = (a * a + b * b + c * c - 2.0 * nu * (a * b + b * c + a * c)) / E_
    return w + 2.0 * (1.0 + nu) * (s[o, 3] ** 2 + s[o, 4] ** 2 + s[o, 5] ** 2) / E_


@nb.njit(cache=True, error_model="numpy")
def hex_energy(x, v, hexes, mat, mtab, sig, hist, vol0, dt, h):
    """½ Σ_g V_g σ_s^n:C^{−1}:σ_s^n of hex h on x^n = x^{n+1} − dt v, plus Σ_g U_s V_0,g of a
    fully compacted foam (laws3d.compaction3; not inlined: numba's parallel analysis stays out
    of its tuples)."""
    N = (node_comp(x, v, dt, hexes, h, 0), node_comp(x, v, dt, hexes, h, 1),
         node_comp(x, v, dt, hexes, h, 2))
    k = mat[h]
    foam = int(mtab[k, KIND]) == FOAM_ID
    ee = 0.0
    for g in range(8):
        o = 8 * h + g
        ps = 0.0
        us = 0.0
        if foam:
            ps, us = compaction3(hist, o, mtab, k)
        det = inverse_at(N, G * XI_N[g], G * ETA_N[g], G * ZETA_N[g])[0]
        ee += 0.5 * det * energy_density3(sig, o, mtab[k, E], mtab[k, NU], ps) + us * vol0[o]
    return ee


@nb.njit(cache=True, parallel=True)
def elastic_energies(x, v, hexes, mat, mtab, sig, hist, vol0, EE, dt):
    """EE[h] = :func:`hex_energy` of every hex."""
    for h in nb.prange(hexes.shape[0]):
        EE[h] = hex_energy(x, v, hexes, mat, mtab, sig, hist, vol0, dt, h)


@nb.njit(cache=True)
def point_volumes(x, hexes, out):
    """V_g = det J_g (weight 1) of every Gauss point on x, into out (8 Nh,)."""
    for h in range(hexes.shape[0]):
        N = (node_comp(x, x, 0.0, hexes, h, 0), node_comp(x, x, 0.0, hexes, h, 1),
             node_comp(x, x, 0.0, hexes, h, 2))
        for g in range(8):
            out[8 * h + g] = inverse_at(N, G * XI_N[g], G * ETA_N[g], G * ZETA_N[g])[0]


@nb.njit(cache=True)
def hex_critical_dt(x, hexes, mat, mtab, vol0, foam_strain):
    """min over hexes of DT_FACTOR · V/(largest face area)/c_p on ``x`` (V: Σ_g V_g), the density
    ρ_0 V_0/V; hexes of a law that crushes are taken compressed by ``foam_strain``, and a foam
    hex beyond its full compaction (J = V/V_0 < J_f) adds its compaction pressure's tangent
    E_c/J to the constrained modulus (as the 2D cst_critical_dt)."""
    nh = hexes.shape[0]
    vols = np.empty(8 * nh)
    point_volumes(x, hexes, vols)
    best = 1e300
    for h in range(nh):
        amax = 0.0
        for f in range(6):
            amax = max(amax, face_area(x, hexes, h, f))
        V = 0.0
        V0 = 0.0
        Jg = 1e300
        for g in range(8):
            V += vols[8 * h + g]
            V0 += vol0[8 * h + g]
            Jg = min(Jg, vols[8 * h + g] / vol0[8 * h + g])
        if V <= 0.0:
            return 0.0
        k = mat[h]
        E_ = mtab[k, E]
        nu = mtab[k, NU]
        rho = mtab[k, RHO] * V0 / V
        cp = math.sqrt(E_ * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))
        lk = int(mtab[k, KIND])
        if C.crushes(lk):
            extra = C.compaction_tangent(lk, mtab, k, Jg)  # its most compacted point's
            if extra > 0.0:
                cp = math.sqrt(cp * cp + extra / rho)
        dte = DT_FACTOR * V / amax / cp
        if int(mtab[k, KIND]) == FOAM_ID and foam_strain > 0.0:
            dte *= math.sqrt(1.0 - foam_strain)
        best = min(best, dte)
    return best


@nb.njit(cache=True)
def face_area(x, hexes, h, f):
    """Area of face f of hex h (half the cross product of its diagonals' norm)."""
    a = hexes[h, FACES[f, 0]]
    b = hexes[h, FACES[f, 1]]
    c = hexes[h, FACES[f, 2]]
    d = hexes[h, FACES[f, 3]]
    p0 = x[c, 0] - x[a, 0]
    p1 = x[c, 1] - x[a, 1]
    p2 = x[c, 2] - x[a, 2]
    q0 = x[d, 0] - x[b, 0]
    q1 = x[d, 1] - x[b, 1]
    q2 = x[d, 2] - x[b, 2]
    return 0.5 * math.sqrt((p1 * q2 - p2 * q1) ** 2 + (p2 * q0 - p0 * q2) ** 2
                           + (p0 * q1 - p1 * q0) ** 2)


@nb.njit(cache=True, error_model="numpy")
def update_nodes(fs, fm, f_ext, dt, last):
    """v^{n+1/2} with the supports, x^{n+1}; books impulses and works (node order)."""
    x, v, m, f_int, acc = fs.x, fs.v, fs.m, fs.f_int, fs.acc
    fixed, contact = fm.fixed, fm.contact
    half = 0.5 * dt
    j0 = 0.0
    j1 = 0.0
    j2 = 0.0
    e0 = 0.0
    e1 = 0.0
    e2 = 0.0
    wext = 0.0
    wint = 0.0
    dcon = 0.0
    ke = 0.0
    twe = 0.0
    twi = 0.0
    tdc = 0.0
    for i in range(x.shape[0]):
        mi = m[i]
        a0 = v[i, 0]
        a1 = v[i, 1]
        a2 = v[i, 2]
        b0 = a0 + dt * (f_ext[i, 0] - f_int[i, 0]) / mi
        b1 = a1 + dt * (f_ext[i, 1] - f_int[i, 1]) / mi
        b2 = a2 + dt * (f_ext[i, 2] - f_int[i, 2]) / mi
        e0 += dt * f_ext[i, 0]
        e1 += dt * f_ext[i, 1]
        e2 += dt * f_ext[i, 2]
        if fixed[i, 0] != 0:
            j0 -= mi * b0
            b0 = 0.0
        if fixed[i, 1] != 0:
            j1 -= mi * b1
            b1 = 0.0
        if fixed[i, 2] != 0:
            j2 -= mi * b2
            b2 = 0.0
        if contact[i] != 0 and x[i, 2] + dt * b2 < 0.0:
            vn = -x[i, 2] / dt
            J = mi * (vn - b2)
            j2 += J
            dcon -= J * 0.5 * (vn + a2)
            tdc -= J * 0.5 * vn
            b2 = vn
        m0 = 0.5 * (a0 + b0)
        m1 = 0.5 * (a1 + b1)
        m2 = 0.5 * (a2 + b2)
        wext += dt * (f_ext[i, 0] * m0 + f_ext[i, 1] * m1 + f_ext[i, 2] * m2)
        wint += dt * (f_int[i, 0] * m0 + f_int[i, 1] * m1 + f_int[i, 2] * m2)
        if last:
            ke += 0.5 * mi * (a0 * b0 + a1 * b1 + a2 * b2)
            twe += half * (f_ext[i, 0] * b0 + f_ext[i, 1] * b1 + f_ext[i, 2] * b2)
            twi += half * (f_int[i, 0] * b0 + f_int[i, 1] * b1 + f_int[i, 2] * b2)
        v[i, 0] = b0
        v[i, 1] = b1
        v[i, 2] = b2
        x[i, 0] += dt * b0
        x[i, 1] += dt * b1
        x[i, 2] += dt * b2
    acc[A_J] += j0
    acc[A_J + 1] += j1
    acc[A_J + 2] += j2
    acc[A_JE] += e0
    acc[A_JE + 1] += e1
    acc[A_JE + 2] += e2
    acc[A_W_EXT] += wext
    acc[A_W_INT] += wint
    acc[A_D_CONTACT] += dcon
    if last:
        acc[A_KE_N] = ke
        acc[A_T_WEXT] = twe
        acc[A_T_WINT] = twi
        acc[A_T_DCON] = tdc


@nb.njit(cache=True, error_model="numpy")
def update_elements(fs, fm, mcon, law, scr, dt, last):
    """The element loop and the force gather; books the dissipation (in hex order). 1 on an
    inverted hex (its index in acc[A_BAD])."""
    if last:  # before σ is updated
        elastic_energies(fs.x, fs.v, fm.hexes, fm.mat, fm.mtab, fs.sig, fs.hist, fs.vol0,
                         scr.EE, dt)
    bad = hex_elements(fs.x, fs.v, fm.hexes, fm.mat, fm.mtab, mcon, law, fs.sig, fs.hist, scr,
                       dt)
    acc = fs.acc
    if bad >= 0:
        acc[A_BAD] = bad
        return 1
    gather_forces(fs.f_int, scr.FH, fm.node_ptr, fm.node_ref)
    dpl = 0.0
    dvi = 0.0
    eel = 0.0
    for h in range(scr.DP.shape[0]):
        dpl += scr.DP[h]
        dvi += scr.DV[h]
    acc[A_D_PLASTIC] += dpl
    acc[A_D_VISCOUS] += dvi
    if last:
        for h in range(scr.EE.shape[0]):
            eel += scr.EE[h]
        acc[A_EEL_N] = eel
        acc[A_L_DPL] = dpl
        acc[A_L_DVI] = dvi
    return 0


@nb.njit(cache=True)
def _all_finite(x, acc):
    for i in range(x.shape[0]):
        if not (abs(x[i, 0]) < 1e300 and abs(x[i, 1]) < 1e300 and abs(x[i, 2]) < 1e300):
            acc[A_BAD] = -2.0 - i
            return 1
    return 0


@nb.njit(cache=True, error_model="numpy")
def advance3_with(fs, fm, scr, f_ext, dt, nsteps):
    """:func:`advance3` with the work arrays ``scr`` (:func:`scratch3` of the model's hexes,
    kept between calls: a caller that steps a few steps at a time saves their allocation)."""
    mcon, law = C.constants(fm.mtab, dt)
    for step in range(nsteps):
        last = step == nsteps - 1
        update_nodes(fs, fm, f_ext, dt, last)
        if update_elements(fs, fm, mcon, law, scr, dt, last) != 0:
            return 1
        fs.acc[A_STEPS] += 1.0
    return _all_finite(fs.x, fs.acc)


@nb.njit(cache=True, error_model="numpy")
def advance3(fs, fm, f_ext, dt, nsteps):
    """``nsteps`` steps of the structure (f_ext held fixed); 0, or 1 (NaN / inverted hex)."""
    return advance3_with(fs, fm, scratch3(fm.hexes.shape[0]), f_ext, dt, nsteps)


# --------------------------------------------------------------------------------------------
# Python-level API
# --------------------------------------------------------------------------------------------


@dataclass
class FE3Model:
    mesh: Mesh3D
    materials: list
    supports: Supports3D
    mtab: np.ndarray = field(init=False)

    def __post_init__(self):
        self.mtab = M.table(self.materials)
        if self.mesh.mat.max() >= len(self.materials) or self.mesh.mat.min() < 0:
            raise SandslugError("mesh material ids do not match the material list", "materials")
        self._csr = self.mesh.node_csr()

    def arrays(self) -> FE3ModelArrays:
        s = self.supports
        return FE3ModelArrays(self.mesh.hexes, self.mesh.mat, self.mtab, s.fixed, s.contact,
                              *self._csr)


@dataclass
class FE3State:
    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    f_int: np.ndarray
    sig: np.ndarray
    hist: np.ndarray
    vol0: np.ndarray
    acc: np.ndarray
    x0: np.ndarray
    t: float = 0.0
    n_steps: int = 0
    _scr: object = field(default=None, repr=False, compare=False)  # step()'s work arrays

    def arrays(self) -> FE3Arrays:
        return FE3Arrays(self.x, self.v, self.m, self.f_int, self.sig, self.hist, self.vol0,
                         self.acc)

    @property
    def eps_p_eq(self) -> np.ndarray:
        """An equivalent plastic strain per point: J2's ε̄^p where it is one, else
        √(2/3 ε^p:ε^p) of the plastic strain (the foam)."""
        e = self.hist[:, :6]
        return np.maximum(self.hist[:, 6], np.sqrt(2.0 / 3.0 * (
            (e[:, :3] ** 2).sum(axis=1) + 0.5 * (e[:, 3:] ** 2).sum(axis=1))))


def init_state(model: FE3Model) -> FE3State:
    mesh = model.mesh
    vol = np.empty(mesh.n_points)
    point_volumes(np.ascontiguousarray(mesh.x), mesh.hexes, vol)
    if np.any(vol <= 0):
        raise SandslugError("mesh has non-positive hex volumes", "mesh")
    m = np.zeros(mesh.n_nodes)
    rho = np.repeat(model.mtab[mesh.mat, RHO], 8)
    # row-sum lumping: each Gauss point's ρ V_g to the nodes by N_I there (exact mass; ⅛ each on
    # a parallelepiped)
    m_h = (rho * vol).reshape(-1, 8).sum(axis=1) / 8.0
    np.add.at(m, mesh.hexes.reshape(-1), np.repeat(m_h, 8))
    nn, npt = mesh.n_nodes, mesh.n_points
    acc = np.zeros(N_ACC)
    acc[A_BAD] = -1.0
    return FE3State(x=mesh.x.copy(), v=np.zeros((nn, 3)), m=m, f_int=np.zeros((nn, 3)),
                    sig=np.zeros((npt, 6)), hist=np.zeros((npt, N_HIST3)), vol0=vol, acc=acc,
                    x0=mesh.x.copy())


def stable_dt(model: FE3Model, state: FE3State | None = None, compressed: bool = True) -> float:
    """min over hexes of DT_FACTOR V/(largest face)/c_p (hex.hex_critical_dt); ``compressed``:
    foam hexes taken crushed to ε_D + 0.05 (as the 2D solver's stable_dt)."""
    mesh, mtab = model.mesh, model.mtab
    x = mesh.x if state is None else state.x
    vol0 = state.vol0 if state is not None else None
    if vol0 is None:
        vol0 = np.empty(mesh.n_points)
        point_volumes(np.ascontiguousarray(mesh.x), mesh.hexes, vol0)
    fs = 0.0
    if compressed:
        foam_rows = mtab[mtab[:, M.KIND] == M.FOAM]
        if len(foam_rows):
            fs = min(0.95, 1.0 - math.exp(-float(foam_rows[:, M.EPS_D].max())) + 0.05)
    return float(hex_critical_dt(np.ascontiguousarray(x), mesh.hexes, mesh.mat, mtab, vol0, fs))


_ZEROS: dict = {}


def step(model: FE3Model, state: FE3State, dt: float, f_ext: np.ndarray | None = None,
         n: int = 1) -> None:
    """Advance ``n`` steps of ``dt`` with external nodal forces ``f_ext`` (Nn, 3) held fixed;
    :class:`BlowUpError` on NaN or an inverted hex."""
    if f_ext is None:
        f_ext = _ZEROS.get(state.x.shape)
        if f_ext is None:
            f_ext = _ZEROS.setdefault(state.x.shape, np.zeros(state.x.shape))
    threads = nb.get_num_threads()
    if model.mesh.n_elements < PARALLEL_MIN_HEXES and threads > 1:
        nb.set_num_threads(1)  # a small mesh: the threads' barriers cost more than they give
    try:
        nh = model.mesh.n_elements
        scr = state._scr
        if scr is None or scr.DP.shape[0] != nh:
            scr = state._scr = scratch3(nh)
        rc = advance3_with(state.arrays(), model.arrays(), scr, f_ext, float(dt), int(n))
    finally:
        nb.set_num_threads(threads)
    done = int(round(state.acc[A_STEPS])) - state.n_steps
    state.n_steps += done
    state.t += done * dt
    if rc != 0:
        bad = int(state.acc[A_BAD])
        if bad >= 0:
            c = state.x[model.mesh.hexes[bad]].mean(axis=0)
            err = BlowUpError(f"FE hex {bad} inverted (J <= 0) at x = ({c[0]:.6g}, {c[1]:.6g}, "
                              f"{c[2]:.6g}) m, t = {state.t:.6g} s (dt = {dt:.3g} s)")
            err.element, err.law = bad, None
            if int(model.mtab[int(model.mesh.mat[bad]), M.KIND]) == M.FOAM:
                err.hint = ("likely cause: a core hex distorted or crushed past what the step "
                            "resolves: a smaller run.dt_fraction, a finer core mesh, a thicker "
                            "core (target.core_thickness) or a milder load")
            raise err
        raise BlowUpError(f"FE solution is NaN/inf at node {-bad - 2}, t = {state.t:.6g} s")


def kinetic_energy(state: FE3State) -> float:
    return 0.5 * float(np.sum(state.m[:, None] * state.v ** 2))


def momentum(state: FE3State) -> np.ndarray:
    return (state.m[:, None] * state.v).sum(axis=0)


def energies(state: FE3State) -> dict:
    """The energy balance at t_n, the start of the last step (as :func:`sandslug.fe.solver.energies`):
    kinetic + elastic + plastic + viscous + contact_loss = external_work."""
    a = state.acc
    if state.n_steps == 0:
        return dict.fromkeys(("kinetic", "elastic", "plastic", "viscous", "contact_loss",
                              "external_work", "internal_work"), 0.0)
    return {
        "kinetic": float(a[A_KE_N]), "elastic": float(a[A_EEL_N]),
        "plastic": float(a[A_D_PLASTIC] - a[A_L_DPL]),
        "viscous": float(a[A_D_VISCOUS] - a[A_L_DVI]),
        "contact_loss": float(a[A_D_CONTACT] - a[A_T_DCON]),
        "external_work": float(a[A_W_EXT] - a[A_T_WEXT]),
        "internal_work": float(a[A_W_INT] - a[A_T_WINT]),
    }


def checkpoint_arrays(state: FE3State) -> dict:
    return {k: getattr(state, k) for k in CHECKPOINT_ARRAYS}


def restore_arrays(state: FE3State, saved) -> None:
    for k in CHECKPOINT_ARRAYS:
        if k not in saved or np.shape(saved[k]) != getattr(state, k).shape:
            raise SandslugError(f"the checkpoint's FE array {k!r} is missing or does not fit "
                                "this model: start the run afresh", "checkpoint")
    for k in CHECKPOINT_ARRAYS:
        setattr(state, k, np.array(saved[k]))
