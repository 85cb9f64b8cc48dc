"""The impulse load (``run.load = "impulse"``): no discs; the structure starts with a uniform
velocity ``target.initial_velocity`` (in −x_2) on the beam or on its front face, and rings or
deforms plastically on its supports (issue 14: the ``beam-impulse`` preset).

The history (SI; per unit area of span for momenta, pressures and energies: divide the model's
per-metre-of-depth values by the span ℓ):

* ``I_t`` the impulse the supports have given the beam, +x_2 (the momentum they took from it),
  ``p_t`` its rate, ``p_f`` = 0 (no load on the face), ``P_s`` the beam's momentum in −x_2;
* ``w_mid``, ``w_front`` the mid-span deflections of the back and front faces (m, positive in
  −x_2, away from the load), ``core_crush_mid`` = w_front − w_mid and ``eps_c`` = it over c for a
  sandwich (the target's ``probe_values`` and ``core_compression``);
* the energies of :func:`sandslug.fe.solver.energies`; ``momentum_error``: |P_s + I_t − P_0|/P_0.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SpecError
from ..fe import solver as S
from ..result import Progress, SimResult
from ..targets import require_structure
from .model import build_model, end_time
from .pulse import _COLS, FEStepper, fe_run_info, resolve_dt


class ImpulseStepper(FEStepper):
    """The structure alone from its initial velocity, as a :class:`sandslug.driver.Stepper`."""

    EXTRA = ("max_err", "last_t", "last_I_t")  # and the last sample's time and I_t

    def __init__(self, spec, model: S.FEModel):
        t = require_structure(spec.target, "[run].load = 'impulse'", "load")
        v0 = t.impulse_velocity()
        if v0 is None:
            raise SpecError("[run].load = 'impulse' needs target.initial_velocity (m/s)",
                            "target.initial_velocity")
        self.target = t
        self.model = model
        self.fe = S.init_state(model)
        self.dt, self.lim = resolve_dt(spec, model)
        mesh = model.mesh
        self.L = mesh.width
        moving = t.impulse_nodes(mesh)
        self.fe.v[moving, 1] = -float(v0)
        held = model.supports.fixed
        self.fe.v[held != 0] = 0.0
        self.P0 = float(-np.dot(self.fe.m, self.fe.v[:, 1]))
        self.E0 = S.kinetic_energy(self.fe)
        self.last_t, self.last_I_t = 0.0, 0.0
        self.max_err = 0.0

    def advance(self, n_max: int, t_stop: float) -> None:
        n = max(1, min(n_max, int(math.ceil((t_stop - self.fe.t) / self.dt - 1e-9))))
        S.step(self.model, self.fe, self.dt, None, n)

    def sample(self) -> dict:
        st, L = self.fe, self.L
        J = float(st.acc[S.A_J_FOUND])  # the supports' x_2 impulse on the beam
        P_s = float(-np.dot(st.m, st.v[:, 1]))
        err = abs(P_s + J - self.P0) / max(abs(self.P0), 1e-300)
        self.max_err = max(self.max_err, err)
        dtw = st.t - self.last_t
        mesh = self.model.mesh
        row = {"t": st.t, "p_f": 0.0, "p_t": (J / L - self.last_I_t) / dtw if dtw > 0 else 0.0,
               "I_t": J / L, "P_s": P_s / L,
               "eps_c": self.target.core_compression(mesh, st.x), "momentum_error": err}
        row.update(self.target.probe_values(mesh, st.x))
        en = S.energies(self.model, st)
        row.update({k: en[k] / L for k in _COLS})
        self.last_t, self.last_I_t = st.t, J / L
        return row


def run_impulse(spec, progress: Progress = None, out=None, frame_sink=None,
                resume: dict | None = None) -> SimResult:
    """The ``load = "impulse"`` scenario of ``spec`` (see the module docstring)."""
    from ..driver import run_spec_stepper

    if spec.target.dimension == 3:
        from .impulse3d import run_impulse_3d

        return run_impulse_3d(spec, progress, out, frame_sink, resume)
    model = build_model(spec)
    st = ImpulseStepper(spec, model)
    t_end = end_time(spec, "impulse")
    res = run_spec_stepper(st, spec, t_end, spec.run.sample_interval(t_end, st.dt), progress,
                           out, frame_sink, resume)
    h = {k: np.asarray(v, dtype=float) for k, v in res.history.items()}
    L = st.L
    bal = h["kinetic"] + h["elastic"] + h["plastic"] + h["viscous"] + h["contact_loss"]
    # the energies are those at the start of the last step (solver.energies): none before it
    en_err = float(np.max(np.abs(bal[1:] - st.E0 / L)) / (st.E0 / L)) if len(bal) > 1 else 0.0
    info = fe_run_info(
        model, st, "fe-impulse", t_end=float(t_end),
        momentum_balance_error=float(np.max(h["momentum_error"])),
        energy_balance_error=en_err, initial_momentum_per_m=st.P0,
        initial_kinetic_energy_per_m=st.E0)
    return SimResult(history=h, info=info, frames=res.frames, stopped_early=res.stopped_early)
