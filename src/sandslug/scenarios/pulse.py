"""The sand-free validation runner (``run.load = "pulse"``) and what the FE-only steppers share.

:func:`~sandslug.scenarios.model.build_model` (:mod:`sandslug.targets`: each target kind owns its
mesh, materials and supports) turns a spec's ``[target]`` into an :class:`FEModel`.
:func:`run_pulse` loads the top face with the rigid-face slug pressure p_0 = ρ̄ρ_s v_0²/ε_s for
t = ε_s H/v_0 (docs/paper-notes.md C4) — the load the sand would exert on a rigid stationary
face — and records the contract of ``result.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ..result import Frame, Progress, SimResult
from ..fe import materials as M
from ..fe import solver as S
from ..fe.mesh import Mesh
from ..checks import check_fe_dt
from ..errors import SandslugError
from ..targets import require_structure
from .model import build_model, end_time


def pressure_weights(mesh: Mesh, profile=None) -> np.ndarray:
    """Nodal forces (Nn, 2) of a pressure on the top surface acting in −x_2, per unit p_0.

    ``profile``: None (uniform, Σ = −W) or a function of x_1 giving p(x_1)/p_0, integrated with the
    linear shape functions by two-point Gauss quadrature per segment (consistent nodal forces)."""
    f = np.zeros((mesh.n_nodes, 2))
    a, b = mesh.top_segments[:, 0], mesh.top_segments[:, 1]
    xa, xb = mesh.x[a, 0], mesh.x[b, 0]
    dx = xb - xa
    if profile is None:
        np.add.at(f[:, 1], a, -0.5 * dx)
        np.add.at(f[:, 1], b, -0.5 * dx)
        return f
    for g in (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0)):
        p = np.asarray(profile(xa + g * dx), dtype=float) * np.ones_like(dx)
        np.add.at(f[:, 1], a, -0.5 * dx * p * (1.0 - g))
        np.add.at(f[:, 1], b, -0.5 * dx * p * g)
    return f


def core_rows(mesh: Mesh, core: np.ndarray) -> np.ndarray:
    """The row of each core element (``core``: their rows of the per-point arrays), counted from
    the core's top: 0 is the row under the (front) face sheet. A structured mesh's elements go row
    by row from x_2 = 0, 4 rows of the per-point arrays per quad (4 triangles, or a
    quadrilateral's 4 Gauss points: :func:`sandslug.fe.mesh.structured_mesh`), whichever layer
    the core is."""
    row = np.asarray(core) // (4 * mesh.n_columns)
    return (row.max() - row).astype(np.int64)


def resolve_dt(spec, model: S.FEModel) -> tuple[float, float]:
    """(dt, dt_fe_stable): ``run.dt`` if given (≤ the limit, else SandslugError), else
    ``fe_safety`` × the limit."""
    lim = S.stable_dt(model.mesh, model.mtab)
    if spec.run.dt is not None:
        check_fe_dt(spec.run.dt, lim)
        return float(spec.run.dt), lim
    return spec.run.fe_safety * lim, lim


def run_pulse(spec, progress: Progress = None) -> SimResult:
    """The ``load = "pulse"`` scenario: p_0 on the top face for ε_s H/v_0, no discs."""
    require_structure(spec.target, "a pulse load")
    model = build_model(spec)
    return run_pulse_model(spec, model, progress=progress)


_COLS = ("kinetic", "elastic", "plastic", "viscous", "contact_loss", "external_work",
         "internal_work")


def fe_frame(model: S.FEModel, state: S.FEState) -> Frame:
    """A snapshot of the structure: σ_22, σ_11, σ_12, ε^p_22 per element (a quadrilateral's
    are the means over its four Gauss points), with the model's undeformed nodes and material
    ids (for the frames' displacements and ``material``)."""
    mesh = model.mesh
    ep = state.epsp  # ε̄^p = √(2/3 ε^p:ε^p) (γ_12 = 2 ε_12): the metal's equivalent plastic strain
    eq = np.sqrt(2.0 / 3.0 * (ep[:, 0] ** 2 + ep[:, 1] ** 2 + ep[:, 2] ** 2 + 0.5 * ep[:, 3] ** 2))
    crush = (model.mtab[mesh.point_mat, M.KIND] == M.FOAM).astype(float)  # 1: the foam core
    data = {"sigma_22": state.sig[:, 1], "sigma_11": state.sig[:, 0],
            "sigma_12": state.sig[:, 3], "eps_p_22": state.epsp[:, 1], "eps_p_eq": eq,
            "crushable": crush}
    ref = {"reference": mesh.x, "cell_material": np.asarray(mesh.mat, dtype=np.int32)}
    if mesh.quad.shape[0]:
        return Frame(t=state.t, nodes=state.x.copy(), node_v=state.v.copy(),
                     quads=mesh.quad.copy(),
                     cell_data={k: v.reshape(-1, 4).mean(axis=1) for k, v in data.items()}, **ref)
    return Frame(t=state.t, nodes=state.x.copy(), node_v=state.v.copy(),
                 triangles=mesh.tri.copy(), cell_data={k: v.copy() for k, v in data.items()},
                 **ref)


def fe_run_info(model, stepper, engine: str, **extra) -> dict:
    """summary.json's run facts of an FE-only run (pulse, impulse): the engine, the mesh, the
    steps and their dt, plus ``extra`` (the balances and the load's own numbers)."""
    return {
        "engine": engine,
        "n_particles": 0,
        "n_elements": int(model.mesh.n_elements),
        "n_nodes": int(model.mesh.n_nodes),
        "n_steps": int(stepper.fe.n_steps),
        "dt": float(stepper.dt),
        "dt_fe_stable": float(stepper.lim),
        "lateral_size": float(model.mesh.width / model.mesh.n_columns),
        **extra,
    }


class FEStepper:
    """What the FE-only steppers (the pulse, the impulse) share as a
    :class:`sandslug.driver.Stepper`: the time and steps of ``self.fe``, no blow-up check of
    their own (``S.step`` raises), never finished early, the structure's frames, and checkpoints
    of the FE arrays, the time and steps and the float attributes named in ``EXTRA`` (what the
    last sample was taken against), each by its name."""

    EXTRA: tuple = ()

    @property
    def t(self) -> float:
        return self.fe.t

    @property
    def n_steps(self) -> int:
        return self.fe.n_steps

    def check(self) -> None:  # S.step raises BlowUpError itself
        pass

    def finished(self) -> bool:
        return False

    def frame(self) -> Frame:
        return fe_frame(self.model, self.fe)

    def state(self) -> dict:
        st = S.checkpoint_arrays(self.fe)
        st.update(fe_t=np.float64(self.fe.t), fe_n_steps=np.int64(self.fe.n_steps))
        st.update({k: np.float64(getattr(self, k)) for k in self.EXTRA})
        return st

    def restore(self, st: dict) -> None:
        S.restore_arrays(self.fe, st)
        missing = [k for k in ("fe_t", "fe_n_steps", *self.EXTRA) if k not in st]
        if missing:
            raise SandslugError(f"the checkpoint has no {', '.join(missing)} (written by another "
                                "version or for another run): start the run afresh", "checkpoint")
        self.fe.t, self.fe.n_steps = float(st["fe_t"]), int(st["fe_n_steps"])
        for k in self.EXTRA:
            setattr(self, k, float(st[k]))

    def info(self) -> dict:
        return {"dt": float(self.dt), "n_steps": int(self.fe.n_steps)}


SHRINK_AT = 0.8  # of the present stable step: the pulse's step shrinks beyond it


class PulseStepper(FEStepper):
    """The pulse load on an FE structure as a :class:`sandslug.driver.Stepper`.

    p_0 on the top face for the steps [n dt, (n + 1) dt] inside the pulse, the fraction of the
    step that is inside it for the step that straddles its end, then nothing.

    The step is ``run.fe_safety`` × the stable step of the core crushed to ε_D + 0.05; where the
    structure as it is at a sample has brought the step within :data:`SHRINK_AT` of its stable
    step (a fully compacted core stiffens: E_c/J), the step shrinks to ``fe_safety`` × that from
    there on, the load then applied by time (the impulse
    p_0 τ exactly as before). A given ``run.dt`` is kept; the summary's ``dt_fe_stable_min_seen``
    says what the run met.
    """

    # the last sample's time, applied and transmitted impulses; the least stable dt seen; the
    # step now and whether it has shrunk (1.0) since the start
    EXTRA = ("last_t", "last_I_f", "last_I_t", "dt_stable_min", "dt", "adapted")

    def __init__(self, spec, model: S.FEModel, profile=None):
        sand = spec.sand
        self.target = spec.target
        self.model = model
        self.fe = S.init_state(model)
        self.dt, self.lim = resolve_dt(spec, model)
        self.fe_safety = spec.run.fe_safety
        self.fixed_dt = spec.run.dt is not None
        self.adapted = 0.0
        self.W = model.mesh.width
        self.tau = sand.pulse_duration
        self.f_on = sand.p0 * pressure_weights(model.mesh, profile)
        self.n_full = int(math.floor(self.tau / self.dt))
        self.f_frac = (self.tau / self.dt - self.n_full) * self.f_on
        self.f_off = np.zeros_like(self.f_on)
        self.last_t, self.last_I_f, self.last_I_t, self.dt_stable_min = 0.0, 0.0, 0.0, math.inf

    def advance(self, n_max: int, t_stop: float) -> None:
        n = max(1, min(n_max, int(math.ceil((t_stop - self.fe.t) / self.dt - 1e-9))))
        while n > 0:
            k = self.fe.n_steps
            if self.adapted:  # the step has changed: the pulse by time
                left = self.tau - self.fe.t
                full = int(math.floor(left / self.dt)) if left > 0.0 else 0
                if full > 0:
                    m, f = min(n, full), self.f_on
                elif left > 0.0:
                    m, f = 1, (left / self.dt) * self.f_on
                else:
                    m, f = n, self.f_off
            elif k < self.n_full:
                m, f = min(n, self.n_full - k), self.f_on
            elif k == self.n_full:
                m, f = 1, self.f_frac
            else:
                m, f = n, self.f_off
            S.step(self.model, self.fe, self.dt, f, m)
            n -= m

    def sample(self) -> dict:
        st, W, a = self.fe, self.W, self.fe.acc
        I_t = a[S.A_J_FOUND] / W
        I_f = -a[S.A_J_EXT] / W
        dtw = st.t - self.last_t
        row = {"t": st.t,
               "p_f": (I_f - self.last_I_f) / dtw if dtw > 0 else 0.0,
               "p_t": (I_t - self.last_I_t) / dtw if dtw > 0 else 0.0,
               "I_t": I_t, "I_f": I_f,
               "eps_c": self.target.core_compression(self.model.mesh, st.x),
               "P_s": -S.momentum(st)[1] / W}
        en = S.energies(self.model, st)
        row.update({k: en[k] / W for k in _COLS})
        # the stability limit of the present configuration (the crushed core's elements shrink)
        lim_now = S.stable_dt(self.model.mesh, self.model.mtab, x=st.x, area0=st.area0,
                              compressed=False)
        self.last_t, self.last_I_f, self.last_I_t = st.t, I_f, I_t
        self.dt_stable_min = min(self.dt_stable_min, lim_now)
        if not self.fixed_dt and self.dt > SHRINK_AT * lim_now:
            self.dt = self.fe_safety * lim_now
            self.adapted = 1.0
        return row



def run_pulse_model(spec, model: S.FEModel, progress: Progress = None,
                    t_end: float | None = None, profile=None, out=None, frame_sink=None,
                    resume: dict | None = None) -> SimResult:
    """:func:`run_pulse` on a given model; ``t_end`` overrides the spec's; ``profile(x_1)``: a
    lateral shape of the pressure, p = p_0 profile(x_1) (validation; None: uniform). Runs
    through the shared time loop (checkpoints, signals, ``resume``)."""
    from ..driver import run_spec_stepper

    sand = spec.sand
    st = PulseStepper(spec, model, profile)
    if t_end is None:
        t_end = end_time(spec, "pulse")
    res = run_spec_stepper(st, spec, t_end, spec.run.sample_interval(t_end, st.dt), progress,
                           out, frame_sink, resume)
    h = {k: np.asarray(v, dtype=float) for k, v in res.history.items()}
    I0 = sand.I0
    mom_err = float(np.max(np.abs(h["P_s"] + h["I_t"] - h["I_f"])) / I0)
    bal = h["kinetic"] + h["elastic"] + h["plastic"] + h["viscous"] + h["contact_loss"]
    wmax = max(float(np.max(np.abs(h["external_work"]))), 1e-300)
    en_err = float(np.max(np.abs(bal - h["external_work"])) / wmax)
    info = fe_run_info(
        model, st, "fe-pulse",
        dt_fe_stable_min_seen=float(st.dt_stable_min),  # min over samples, deformed meshes
        momentum_balance_error=mom_err, energy_balance_error=en_err,
        pulse_duration=float(st.tau), p0=float(sand.p0), I0=float(I0))
    return SimResult(history=h, info=info, frames=res.frames)
