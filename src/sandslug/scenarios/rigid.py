"""The slug against a rigid stationary target (Pingle et al.; paper §3.3's reference case).

The target face is x_2 = 0, the slug fills x_1 ∈ [0, W], x_2 ∈ [0, H] at t = 0 and moves in −x_2;
lateral walls at x_1 = 0, W (or periodic x_1). p_f is Eq. (3.15), the sand's force on the face per
unit width; for a rigid target p_t = p_f and I_t = ∫ p_t dt (Eq. 3.16).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import BlowUpError, SpecError
from ..result import Frame, Progress, SimResult
from ..spec import Spec, with_overrides
from ..dem.arrays import LEFT, RIGHT, TARGET
from ..dem.blowup import check_discs, check_overlap
from ..dem.laws.hooke import collision_time
from .sand import contact_model, slug_for
from ..dem.collisions import binary_collision, effective_restitution  # noqa: F401
from ..dem.state import DemSystem
from ..targets.rigid import T_END_BAR_DEFAULT  # noqa: F401  (the LAMMPS export's end time)
from .model import end_time



def default_dt(spec: Spec) -> tuple[float, float]:
    """(dt, t_e): t_e of the disc–disc contact (Eq. 3.4 for m_eff = m_p/2), dt = dt_fraction t_e."""
    sand = spec.sand
    t_e = collision_time(sand.normal_stiffness(), sand.restitution, sand.particle_mass / 2.0)
    dt = spec.run.dt if spec.run.dt is not None else spec.run.dt_fraction * t_e
    return dt, t_e


MAX_OVERLAP = 1.0  # overlap / radius beyond which discs are passing through each other


def _check(s: DemSystem) -> float:
    """Raise BlowUpError on a non-finite state, a lost disc (its centre a radius behind the target
    face, or outside a lateral wall) or discs passing through each other (overlap > one radius);
    return the largest overlap / radius."""
    check_discs(s, s.t, s.target_y - s.r, "the target")
    return check_overlap(s, s.t, MAX_OVERLAP)


def build_rigid_system(spec: Spec) -> tuple[DemSystem, float, float, float]:
    """The slug and walls of the rigid-target problem: (system, dt, t_e, achieved ρ̄)."""
    sand = spec.sand
    slug = slug_for(sand, y0=0.0)
    dt, t_e = default_dt(spec)
    sys_ = DemSystem(x=slug.x, v=slug.v, r=slug.r, m=slug.m, model=contact_model(sand),
                     dt=dt, width=sand.width, lateral=sand.lateral, has_target=True, target_y=0.0)
    return sys_, dt, t_e, slug.rho_bar


class RigidStepper:
    """The rigid-target problem as a :class:`sandslug.driver.Stepper` (fused kernel chunks)."""

    def __init__(self, spec: Spec):
        self.spec = spec
        sand = spec.sand
        self.s, self.dt, self.t_e, self.rho_bar = build_rigid_system(spec)
        self.W = sand.width
        self.P0 = self.s.momentum().copy()
        self.scale = float(np.abs(self.P0).max() or 1.0)
        self.t_load = sand.pulse_duration
        self.max_err = 0.0
        self.q = 0.0

    @property
    def t(self) -> float:
        return self.s.t

    @property
    def n_steps(self) -> int:
        return self.s.n_steps

    def advance(self, n_max: int, t_stop: float) -> None:
        n = min(n_max, int(math.ceil((t_stop - self.s.t) / self.dt - 1e-9)))
        self.s.advance(max(n, 1))

    def check(self) -> None:
        self.q = _check(self.s)

    def sample(self) -> dict:
        s, W = self.s, self.W
        P = s.momentum()
        err = float(np.abs(P + s.J.sum(axis=0) - self.P0).max() / self.scale)
        self.max_err = max(self.max_err, err)
        et, er = s.kinetic_energy()
        en, es = s.elastic_energy()
        return {
            "t": s.t,
            "p_f_inst": -s.fwall[TARGET, 1] / W,  # Eq. (3.15)
            "I_t": -s.J[TARGET, 1] / W,  # Eq. (3.16), p_t = p_f
            "kinetic_energy": et, "rotational_energy": er, "elastic_energy": en + es,
            "momentum_x": P[0], "momentum_y": P[1],
            "J_target_x": s.J[TARGET, 0], "J_target_y": s.J[TARGET, 1],
            "J_left_x": s.J[LEFT, 0], "J_right_x": s.J[RIGHT, 0],
            "J_lateral_y": s.J[LEFT, 1] + s.J[RIGHT, 1],  # friction of the side walls
            "n_target_contacts": s.n_target_contacts, "n_pair_contacts": s.n_pair_contacts,
            "momentum_error": err, "max_overlap_over_r": self.q,
        }

    def finished(self) -> bool:
        s = self.s
        return bool(s.t > self.t_load and s.n_target_contacts == 0 and np.all(s.v[:, 1] > 0.0)
                    and np.all(s.x[:, 1] > s.r))

    def frame(self) -> Frame:
        s = self.s
        return Frame(t=s.t, disc_x=s.x.copy(), disc_v=s.v.copy(), disc_r=s.r.copy())

    def state(self) -> dict:
        """The disc system's structures and counters (DemSystem.state) and this run's own."""
        st = self.s.state()
        st.update(max_err=np.float64(self.max_err), q=np.float64(self.q))
        return st

    def restore(self, st: dict) -> None:
        self.s.restore(st)  # refuses a checkpoint of another layout first
        self.max_err, self.q = float(st["max_err"]), float(st["q"])

    def info(self) -> dict:
        s = self.s
        return dict(
            engine="dem", scenario="rigid", n_particles=s.n, n_elements=0, n_steps=s.n_steps,
            dt=self.dt, t_e=self.t_e, t_e_wall=s.model.t_e(float(s.m[0])),
            gamma_n_pair=s.model.gamma_n(float(s.m[0]) / 2.0),
            gamma_n_wall=s.model.gamma_n(float(s.m[0])), kn=s.model.kn, ks=s.model.ks,
            momentum_balance_error=self.max_err, rho_bar_achieved=self.rho_bar,
            I0_discs=float(-self.P0[1] / self.W), n_rebuilds=s.n_rebuilds)


def _finish_history(cols: dict, time_unit: float) -> dict:
    """Derived columns: p_f over each sample interval (the impulse received divided by the
    interval, so that Σ p_f Δt reproduces I_t; the instantaneous Eq. 3.15 is p_f_inst)."""
    hist = {k: np.asarray(v, dtype=np.int64 if k.startswith("n_") else float)
            for k, v in cols.items()}
    t = hist["t"]
    p_f = np.zeros_like(t)
    if t.size > 1:
        p_f[1:] = np.diff(hist["I_t"]) / np.diff(t)
    hist["p_f"] = p_f
    hist["p_t"] = p_f.copy()
    hist["eps_c"] = np.zeros_like(t)
    hist["t_bar"] = t / time_unit
    return hist


def run_rigid_target(spec: Spec, progress: Progress = None, frames: int | None = None,
                     out=None, frame_sink=None, resume: dict | None = None) -> SimResult:
    """Simulate the slug of ``spec.sand`` against a rigid stationary target.

    Runs to t = t_end_bar H/v_0 (``spec.run.t_end_bar``, default 1.6) at dt = dt_fraction × t_e
    (or ``spec.run.dt``), sampling the history about 2000 times (or every ``run.sample_every``
    steps: :meth:`sandslug.spec.RunSpec.sample_steps`), through the shared time loop
    (:func:`sandslug.driver.drive`: checkpoints under ``out/checkpoints`` with ``run.checkpoint_every``, SIGINT/SIGTERM, ``resume``). Stops early
    once every disc has left the target and moves away from it after the loading time ε_s H/v_0.
    Raises :class:`BlowUpError` on NaN or a disc leaving the domain.
    """
    from ..driver import run_spec_stepper

    if spec.sand.dimension == 3:  # spheres: the 3D sibling
        from .rigid3d import run_rigid3d

        return run_rigid3d(spec, progress, frames, out, frame_sink, resume)
    if math.isfinite(spec.target.face_radius()):
        raise SpecError(f"[target].kind = {spec.target.kind!r} is a 3D target: give "
                        "sand.dimension = 3", "target.kind")
    wall0 = time.perf_counter()
    sand = spec.sand
    st = RigidStepper(spec)
    t_end = end_time(spec, "sand")
    every = spec.run.sample_steps(t_end, st.dt)
    if frames is not None:
        spec = with_overrides(spec, {"run": {"frames": frames}})
    try:
        res = run_spec_stepper(st, spec, t_end, every * st.dt, progress, out, frame_sink, resume)
    except BlowUpError as err:  # keep what the run produced up to here, with derived columns
        if getattr(err, "history", None):
            err.history = _finish_history(err.history, sand.time_unit)
        raise
    res.history = _finish_history(res.history, sand.time_unit)
    info = res.info
    info.update(t_end=t_end, sample_every=every, stopped_early=res.stopped_early,
                max_overlap_over_D=float(np.max(res.history["max_overlap_over_r"])) / 2.0,
                wall_time_s=time.perf_counter() - wall0)
    s = st.s
    e_mean, e_min, e_max = effective_restitution(s.model, float(s.m[0]), st.dt)
    info["effective_restitution_default_dt"] = e_mean
    info["effective_restitution_range"] = [e_min, e_max]
    info["effective_restitution_wall_default_dt"] = effective_restitution(
        s.model, float(s.m[0]), st.dt, wall=True)[0]
    return res
