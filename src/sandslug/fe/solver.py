"""Explicit updated-Lagrangian plane-strain CST solver (paper §3.1, Eqs 3.5–3.6; foam Eqs 3.7–3.12).

One step of the central-difference scheme (Newmark β = 0, lumped mass), from x^n, v^{n−1/2} and the
internal forces f_int^n = Σ_e A_e B_e^T σ_e^n:

1. v^{n+1/2} = v^{n−1/2} + dt (f_ext^n − f_int^n)/m, then the supports (supports.py: held dofs,
   the foundation contact, the velocity driver) modify v^{n+1/2} and the momentum they remove is
   their reaction impulse (:func:`_update_nodes`);
2. x^{n+1} = x^n + dt v^{n+1/2};
3. per element (the element type's loop, from the registry :mod:`.elements`; the CST's is one
   fused loop, ``cst.cst_elements``): the velocity gradient
   L = ∂v^{n+1/2}/∂x on the mid-step configuration x^{n+1/2}, D = sym L, W = skw L; the stress is
   rotated by the Hughes–Winget increment R = (I − dt W/2)^{−1}(I + dt W/2) (an objective
   Jaumann-type update: a rigid rotation, for which D = 0 exactly on the mid-step configuration,
   rotates the stress and creates none); the isotropic elastic predictor C:D dt is added and the
   element's constitutive law (:mod:`sandslug.fe.constitutive`, by material kind) returns it if
   it yields (the foam's over-stress flow (3.9) by an implicit backward-Euler update) and updates
   the element's history; then f_int^{n+1} on x^{n+1} (``cst.py``). A quad mesh
   (``FEModelArrays.quad`` not empty) runs the selectively integrated quadrilateral's loop
   instead, the same steps per Gauss point, in passes over all the quads (``quad.py``).

Plane strain: ε_33 = 0 and σ_33 is kept (it enters the foam's yield of component 3 and the
elastic energy). Stress components are stored as (σ_11, σ_22, σ_33, σ_12); the history's plastic
strains as (ε^p_11, ε^p_22, ε^p_33, γ^p_12) (γ = engineering shear, the ε_6 of Eq. 3.11).

Units SI; unit depth in x_3 (forces per metre, areas in m², energies in J/m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from .blowup import fe_blowup
from ..errors import SandslugError
from . import constitutive as C
from . import materials as M
from .arrays import FEArrays, FEModelArrays
from .constitutive.layout import H_EPS, N_EPS, RHO
from .cst import cst_scratch
from .elements import critical_dt as element_critical_dt
from .elements import element_type
from .elements import update as element_update
from .mesh import Mesh
from .quad import quad_scratch
from .supports import Supports

# accumulator slots (state.acc)
A_J_FOUND = 0  # impulse of the supports on the structure, +x_2 (N s / m): the held u_2 dofs
#                (the attached foundation, clamps) and the unattached foundation's contact
A_J_DRIVE = 1  # impulse of the velocity driver on the structure, x_2
A_J_EXT = 2  # applied external impulse, x_2 (Σ dt f_ext,2)
A_W_EXT = 3  # work of f_ext
A_W_DRIVE = 4  # work of the velocity driver
A_W_INT = 5  # discrete internal work Σ dt f_int·v̄
A_D_PLASTIC = 6  # plastic dissipation Σ Y_i |Δε^p_i| A
A_D_VISCOUS = 7  # viscous dissipation Σ (η/dt) (Δε^p_i)² A
A_D_CONTACT = 8  # kinetic energy removed by the unattached contact (landing nodes)
A_J_LAT = 9  # impulse of the supports in x_1: the held u_1 dofs (the lateral walls, clamps)
A_STEPS = 10
A_BAD = 11  # index of an inverted element (−1: none)
A_J_EXT1 = 12  # applied external impulse, x_1
# the energy balance at the start time t_n of the last step of a call (see `energies`):
A_KE_N = 13  # ½ v^{n−1/2}·M v^{n+1/2}: the kinetic energy at t_n of the leapfrog's conserved energy
A_EEL_N = 14  # elastic energy of σ^n on x^n
A_T_WEXT = 15  # ½ dt v^{n+1/2}·f_ext^n: the part of the last step's work that belongs after t_n
A_T_WDRV = 16
A_T_WINT = 17
A_T_DCON = 18
A_L_DPL = 19  # dissipation of the last step (it happens after t_n)
A_L_DVI = 20
N_ACC = 24

# the FEState arrays that continue a run bit for bit (checkpoints); m, area0 follow from the model
CHECKPOINT_ARRAYS = ("x", "v", "f_int", "sig", "hist", "acc")


# --------------------------------------------------------------------------------------------
# step 1–2: nodes
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def _update_nodes(fs, fm, f_ext, dt, last):
    """v^{n+1/2} with the supports, x^{n+1}; books the impulses and works; zeroes f_int."""
    x, v, m, f_int, acc = fs.x, fs.v, fs.m, fs.f_int, fs.acc
    fixed, contact, drive, v_drive = fm.fixed, fm.contact, fm.drive, fm.v_drive
    half = 0.5 * dt
    jf = 0.0
    jd = 0.0
    jl = 0.0
    je = 0.0
    je1 = 0.0
    wext = 0.0
    wdrv = 0.0
    wint = 0.0
    dcon = 0.0
    ke = 0.0
    twe = 0.0
    twd = 0.0
    twi = 0.0
    tdc = 0.0
    for i in range(x.shape[0]):
        mi = m[i]
        v0x = v[i, 0]
        v0y = v[i, 1]
        vx = v0x + dt * (f_ext[i, 0] - f_int[i, 0]) / mi
        vy = v0y + dt * (f_ext[i, 1] - f_int[i, 1]) / mi
        je += dt * f_ext[i, 1]
        je1 += dt * f_ext[i, 0]
        if fixed[i, 0] != 0:
            jl += mi * (0.0 - vx)
            vx = 0.0
        if fixed[i, 1] != 0:
            jf += mi * (0.0 - vy)
            vy = 0.0
        if contact[i] != 0:
            # compression-only contact: never below x_2 = 0
            if x[i, 1] + dt * vy < 0.0:
                vnew = -x[i, 1] / dt
                J = mi * (vnew - vy)
                jf += J
                dcon -= J * 0.5 * (vnew + v0y)
                tdc -= J * 0.5 * vnew
                vy = vnew
        if drive[i] != 0:
            J = mi * (v_drive - vy)
            jd += J
            wdrv += J * 0.5 * (v_drive + v0y)
            twd += J * 0.5 * v_drive
            vy = v_drive
        mvx = 0.5 * (vx + v0x)
        mvy = 0.5 * (vy + v0y)
        wext += dt * (f_ext[i, 0] * mvx + f_ext[i, 1] * mvy)
        wint += dt * (f_int[i, 0] * mvx + f_int[i, 1] * mvy)
        if last:
            ke += 0.5 * mi * (vx * v0x + vy * v0y)
            twe += half * (f_ext[i, 0] * vx + f_ext[i, 1] * vy)
            twi += half * (f_int[i, 0] * vx + f_int[i, 1] * vy)
        v[i, 0] = vx
        v[i, 1] = vy
        x[i, 0] += dt * vx
        x[i, 1] += dt * vy
        f_int[i, 0] = 0.0
        f_int[i, 1] = 0.0
    acc[A_J_FOUND] += jf
    acc[A_J_DRIVE] += jd
    acc[A_J_LAT] += jl
    acc[A_J_EXT] += je
    acc[A_J_EXT1] += je1
    acc[A_W_EXT] += wext
    acc[A_W_DRIVE] += wdrv
    acc[A_W_INT] += wint
    acc[A_D_CONTACT] += dcon
    if last:
        acc[A_KE_N] = ke
        acc[A_T_WEXT] = twe
        acc[A_T_WDRV] = twd
        acc[A_T_WINT] = twi
        acc[A_T_DCON] = tdc


# --------------------------------------------------------------------------------------------
# step 3: elements (the CST pieces: cst.py; the laws: constitutive/)
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def _book(acc, eel, dpl, dvi, last):
    """Either element loop's step into the accumulators: the dissipation, and on the last step
    the elastic energy of σ^n and the step's own dissipation (for the balance at t_n)."""
    acc[A_D_PLASTIC] += dpl
    acc[A_D_VISCOUS] += dvi
    if last:
        acc[A_EEL_N] = eel
        acc[A_L_DPL] = dpl
        acc[A_L_DVI] = dvi


@nb.njit(cache=True)
def _all_finite(x, acc):
    """0, or 1 with the first non-finite node in acc[A_BAD] as −2 − i."""
    for i in range(x.shape[0]):
        if not (abs(x[i, 0]) < 1e300 and abs(x[i, 1]) < 1e300):
            acc[A_BAD] = -2.0 - i
            return 1
    return 0


@nb.njit(cache=True)
def scratch(fm, mcon):
    """The element loops' work arrays for many steps of the model ``fm`` (``mcon``: its
    :func:`constitutive.constants`): a ``cst.ElementScratch`` sized for the model's quads or
    triangles. Allocated once per kernel call, not per step."""
    nq = fm.quad.shape[0]
    if nq > 0:
        return quad_scratch(fm.mat[:nq], mcon)
    return cst_scratch(fm.mat[:fm.tri.shape[0]], mcon)


@nb.njit(cache=True, error_model="numpy")
def _update_elements(fs, fm, mcon, law, scr, dt, last):
    """Step 3 by the registry (elements.py): the update of the element type the model's mesh
    has; books its dissipation (and, on the last step, the elastic energy at t_n). 1 on an
    inverted element (its index in acc[A_BAD])."""
    bad, eel, dpl, dvi = element_update(fs, fm, mcon, law, scr, dt, last)
    if bad >= 0:
        fs.acc[A_BAD] = bad
        return 1
    _book(fs.acc, eel, dpl, dvi, last)
    return 0


@nb.njit(cache=True, error_model="numpy")
def advance_with(fs, fm, f_ext, dt, nsteps, scr, mcon, law):
    """:func:`advance` with the work arrays ``scr`` (:func:`scratch`) and the laws' constants
    ``mcon``, ``law`` of this dt (:func:`constitutive.constants`) given: a kernel that runs one
    structure step at a time (the coupled one) makes them once, not per step."""
    for step in range(nsteps):
        last = step == nsteps - 1
        _update_nodes(fs, fm, f_ext, dt, last)
        if _update_elements(fs, fm, mcon, law, scr, dt, last) != 0:
            return 1
        fs.acc[A_STEPS] += 1.0
    # a NaN anywhere reaches the positions within a step or two; check them once per call
    return _all_finite(fs.x, fs.acc)


@nb.njit(cache=True, error_model="numpy")
def advance(fs, fm, f_ext, dt, nsteps):
    """Advance ``nsteps`` central-difference steps of the structure ``fs`` (:class:`FEArrays`)
    on the model ``fm`` (:class:`FEModelArrays`) with external nodal forces ``f_ext`` held
    fixed; returns 0, or 1 (NaN / inverted element, index in acc[A_BAD])."""
    mcon, law = C.constants(fm.mtab, dt)  # per material, once per call (not per step)
    return advance_with(fs, fm, f_ext, dt, nsteps, scratch(fm, mcon), mcon, law)


@nb.njit(cache=True)
def critical_dt(fs, fm, foam_strain):
    """The critical dt (the element type's, elements.py) of the structure as it is (``fs``:
    FEArrays, ``fm``: FEModelArrays); elements of a law that crushes taken crushed by
    ``foam_strain`` (:func:`stable_dt`)."""
    return element_critical_dt(fs, fm, foam_strain)


# --------------------------------------------------------------------------------------------
# Python-level API
# --------------------------------------------------------------------------------------------


@dataclass
class FEModel:
    """What does not change during a run: mesh, material table, supports."""

    mesh: Mesh
    materials: list
    supports: Supports
    mtab: np.ndarray = field(init=False)

    def __post_init__(self):
        self.mtab = M.table(self.materials)
        if self.mesh.mat.max() >= len(self.materials) or self.mesh.mat.min() < 0:
            raise SandslugError("mesh material ids do not match the material list", "materials")
        for m in self.materials:
            if m.kind not in range(len(C.LAWS)):
                raise SandslugError(f"material {m.name!r}: kind {m.kind} is no registered law "
                                    f"(sandslug.fe.constitutive.LAWS)", "materials")


@dataclass
class FEState:
    """Arrays the kernels update in place (the coupled loop reads and writes them).

    ``x`` (Nn, 2) current positions at t; ``v`` (Nn, 2) velocities at t − dt/2 (leapfrog);
    ``m`` (Nn,) lumped masses; ``f_int`` (Nn, 2) internal forces at x; ``sig`` (Np, 4) Cauchy
    stress (σ11, σ22, σ33, σ12); ``hist`` (Np, N_HIST) the constitutive laws' per-point
    history, whose first four columns are the plastic strains ``epsp`` (ε11, ε22, ε33, γ12);
    ``area0`` (Np,) initial areas (Np = ``Mesh.n_points``: a row per triangle, or per Gauss
    point of a quad, row 4q + g, with its det J_g); ``acc`` accumulators (impulses, works, dissipation: see
    ``A_*``); ``t`` time; ``x0`` initial positions.
    """

    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    f_int: np.ndarray
    sig: np.ndarray
    hist: np.ndarray
    area0: np.ndarray
    acc: np.ndarray
    x0: np.ndarray
    t: float = 0.0
    n_steps: int = 0

    @property
    def epsp(self) -> np.ndarray:
        """The plastic strains (Ne, 4): a view of the history's columns H_EPS … H_EPS + 3."""
        return self.hist[:, H_EPS:H_EPS + N_EPS]

    @epsp.setter
    def epsp(self, value) -> None:
        self.hist[:, H_EPS:H_EPS + N_EPS] = value


def state_arrays(state: "FEState") -> FEArrays:
    """The kernel view of a state (the same arrays, no copies)."""
    return FEArrays(state.x, state.v, state.m, state.f_int, state.sig, state.hist, state.area0,
                    state.acc)


def model_arrays(model: "FEModel") -> FEModelArrays:
    """The kernel view of a model (the same arrays, no copies)."""
    s = model.supports
    return FEModelArrays(model.mesh.tri, model.mesh.mat, model.mtab, s.fixed, s.contact, s.drive,
                         float(s.v_drive), model.mesh.quad)


def checkpoint_arrays(state: "FEState") -> dict:
    """The FE part of a checkpoint: the arrays that continue a run bit for bit (the same arrays,
    no copies; m and area0 follow from the model)."""
    return {k: getattr(state, k) for k in CHECKPOINT_ARRAYS}


def restore_arrays(state: "FEState", saved) -> None:
    """Set ``state``'s arrays from a checkpoint's FE part (:func:`checkpoint_arrays`); one from
    before the per-element history (its ``epsp`` is the same data) or with fewer history columns
    (written before a law with more, e.g. J2's ε̄^p, was registered: those columns start at 0) is
    read too, anything else that does not fit the model is refused."""
    if "hist" not in saved and "epsp" in saved:
        saved = {**saved, "hist": saved["epsp"]}
    h = np.asarray(saved.get("hist", np.zeros((0, 0))))
    ne, nh = state.hist.shape
    if h.ndim == 2 and h.shape[0] == ne and N_EPS <= h.shape[1] < nh:
        saved = {**saved, "hist": np.hstack([h, np.zeros((ne, nh - h.shape[1]))])}
    for k in CHECKPOINT_ARRAYS:
        if k not in saved or np.shape(saved[k]) != getattr(state, k).shape:
            raise SandslugError(
                f"the checkpoint's FE array {k!r} is missing or does not fit this model "
                f"(written by another version or for another mesh): start the run afresh",
                "checkpoint")
    for k in CHECKPOINT_ARRAYS:
        setattr(state, k, np.array(saved[k]))


def lumped_masses(mesh: Mesh, mtab: np.ndarray) -> np.ndarray:
    """Row-sum lumped mass: each triangle gives ρ A / 3 to each of its nodes, each quad ρ A / 4."""
    a = mesh.element_areas()
    rho = mtab[mesh.mat, RHO]
    m = np.zeros(mesh.n_nodes)
    conn = mesh.elements
    nper = conn.shape[1]
    for j in range(nper):
        np.add.at(m, conn[:, j], rho * a / nper)
    return m


def init_state(model: FEModel) -> FEState:
    mesh = model.mesh
    a0 = mesh.point_areas()
    if np.any(a0 <= 0):
        raise SandslugError("mesh has non-positive element areas", "mesh")
    nn, ne = mesh.n_nodes, mesh.n_points
    acc = np.zeros(N_ACC)
    acc[A_BAD] = -1.0
    return FEState(
        x=mesh.x.copy(), v=np.zeros((nn, 2)), m=lumped_masses(mesh, model.mtab),
        f_int=np.zeros((nn, 2)), sig=np.zeros((ne, 4)), hist=np.zeros((ne, C.N_HIST)),
        area0=a0, acc=acc, x0=mesh.x.copy(),
    )


def internal_forces(model: FEModel, state: FEState, out: np.ndarray | None = None) -> np.ndarray:
    """f_int = Σ_e A_e B_e^T σ_e on the current configuration (Eq. 3.6's F, less the tractions).

    Also stores it in ``state.f_int`` (what :func:`step` uses) unless ``out`` is given.
    """
    f = state.f_int if out is None else out
    element_type(model.mesh).internal_forces(state.x, model.mesh.elements, state.sig, f)
    return f


def stable_dt(mesh: Mesh, materials, x: np.ndarray | None = None, area0: np.ndarray | None = None,
              compressed: bool = True) -> float:
    """The explicit stability limit min_e h_e/c_p,e (h_e: smallest altitude of the triangle; of a
    quad 0.95 A/longest diagonal, ``quad.quad_critical_dt``).

    ``compressed``: take every foam element crushed uniaxially to ε_D + 0.05 (its thickness and
    wave speed both drop: dt × √(1 − ε)), so the limit holds through the whole crush; False: the
    limit of configuration ``x`` as it is.
    """
    mtab = materials if isinstance(materials, np.ndarray) else M.table(list(materials))
    xx = mesh.x if x is None else x
    a0 = mesh.point_areas() if area0 is None else area0
    fs = C.crush_strain(mtab) if compressed else 0.0
    return float(element_type(mesh).critical_dt(np.ascontiguousarray(xx), mesh.elements, mesh.mat,
                                                mtab, a0, fs))


def step(model: FEModel, state: FEState, dt: float, f_ext: np.ndarray | None = None,
         n: int = 1) -> None:
    """Advance ``n`` steps of ``dt`` with the external nodal forces ``f_ext`` (Nn, 2) held fixed.

    ``f_ext`` are the forces at the step's start time (disc contacts, pressure): they enter
    v^{n+1/2} = v^{n−1/2} + dt (f_ext − f_int)/m. Raises :class:`BlowUpError` on NaN or an
    inverted element (J ≤ 0), naming the element, its position and the time.
    """
    if f_ext is None:
        f_ext = _zeros_like_cache(state)
    rc = advance(state_arrays(state), model_arrays(model), f_ext, float(dt), int(n))
    done = int(round(state.acc[A_STEPS])) - state.n_steps
    state.n_steps += done
    state.t += done * dt
    if rc != 0:
        raise fe_blowup(model.mesh, state.x, model.mtab, int(state.acc[A_BAD]), state.t, dt)


_ZEROS: dict = {}


def _zeros_like_cache(state: FEState) -> np.ndarray:
    key = state.x.shape
    z = _ZEROS.get(key)
    if z is None:
        z = np.zeros(key)
        _ZEROS[key] = z
    return z


def kinetic_energy(state: FEState) -> float:
    return 0.5 * float(np.sum(state.m[:, None] * state.v**2))


def elastic_energy(model: FEModel, state: FEState) -> float:
    mesh = model.mesh
    return float(element_type(mesh).elastic_energy(state.x, state.v, 0.0, mesh.elements, mesh.mat,
                                                   model.mtab, state.sig, state.hist,
                                                   state.area0))


def momentum(state: FEState) -> np.ndarray:
    """Structure momentum (x_1, x_2) per metre depth."""
    return (state.m[:, None] * state.v).sum(axis=0)


def energies(model: FEModel, state: FEState, dt: float | None = None) -> dict:
    """The energy balance at t_n, the start of the last step taken (t_n = t − dt).

    Kinetic ½ v^{n−1/2}·M v^{n+1/2} and elastic ½ Σ A σ:L:σ of σ^n are the leapfrog's conserved
    energy (exact for a linear elastic mesh); the works are trapezoidal sums of Δu·(f_k + f_{k+1})/2
    up to t_n, the dissipations those of the steps before t_n. Then
    kinetic + elastic + plastic + viscous + contact_loss = external_work (+ the error of the
    nonlinear terms). Before the first step everything is 0.
    """
    a = state.acc
    if state.n_steps == 0:
        z = dict.fromkeys(("kinetic", "elastic", "plastic", "viscous", "contact_loss",
                           "external_work", "internal_work"), 0.0)
        z["t"] = state.t
        return z
    return {
        "t": state.t - (dt if dt is not None else 0.0),
        "kinetic": float(a[A_KE_N]),
        "elastic": float(a[A_EEL_N]),
        "plastic": float(a[A_D_PLASTIC] - a[A_L_DPL]),
        "viscous": float(a[A_D_VISCOUS] - a[A_L_DVI]),
        "contact_loss": float(a[A_D_CONTACT] - a[A_T_DCON]),
        "external_work": float(a[A_W_EXT] - a[A_T_WEXT] + a[A_W_DRIVE] - a[A_T_WDRV]),
        "internal_work": float(a[A_W_INT] - a[A_T_WINT]),
    }
