"""The slug against a rigid stationary target (Pingle et al.; paper §3.3's reference case).

The target face is x_2 = 0, the slug fills x_1 ∈ [0, W], x_2 ∈ [0, H] at t = 0 and moves in −x_2;
lateral walls at x_1 = 0, W (or periodic x_1). p_f is Eq. (3.15), the sand's force on the face per
unit width; for a rigid target p_t = p_f and I_t = ∫ p_t dt (Eq. 3.16).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import BlowUpError
from ..result import Frame, Progress, SimResult
from ..spec import Spec, collision_time
from .contact import LEFT, RIGHT, TARGET
from .packing import make_slug
from .state import ContactModel, DemSystem

DEFAULT_SAMPLES = 2000
T_END_BAR_DEFAULT = 1.6


def default_dt(spec: Spec) -> tuple[float, float]:
    """(dt, t_e): t_e of the disc–disc contact (Eq. 3.4 for m_eff = m_p/2), dt = dt_fraction t_e."""
    sand = spec.sand
    t_e = collision_time(sand.normal_stiffness(), sand.restitution, sand.particle_mass / 2.0)
    dt = spec.run.dt if spec.run.dt is not None else spec.run.dt_fraction * t_e
    return dt, t_e


def binary_collision(model: ContactModel, m: float, dt: float, wall: bool = False,
                     phase: float = 0.5, v0: float = 1.0, radius: float = 1e-4,
                     tangential: float = 0.0, spin: float = 0.0) -> dict:
    """One binary collision, disc–disc (head-on, equal masses m) or disc–target wall.

    The contact starts a fraction ``phase`` of a step after t = 0 (the first force evaluation in
    contact comes (1 − phase) dt after it starts). ``tangential`` adds a relative tangential
    velocity (x_1) to the approach speed v0 (x_2). Returns the restitution
    e = −(relative normal velocity after)/(before), the contact time from the zero crossings of the
    overlap (linear interpolation between steps), the final system and the sampled overlap.
    """
    if wall:
        x = np.array([[0.0, radius + phase * dt * v0]])
        v = np.array([[tangential, -v0]])
        s = DemSystem(x=x, v=v, r=np.full(1, radius), m=np.full(1, m), model=model, dt=dt,
                      lateral="open", has_target=True, w=np.full(1, spin))
        te = model.t_e(m)
    else:
        x = np.array([[0.0, 0.0], [0.0, 2 * radius + phase * dt * v0]])
        v = np.array([[-0.5 * tangential, 0.5 * v0], [0.5 * tangential, -0.5 * v0]])
        s = DemSystem(x=x, v=v, r=np.full(2, radius), m=np.full(2, m), model=model, dt=dt,
                      lateral="open", has_target=False, w=np.full(2, spin))
        te = model.t_e(m / 2)

    def overlap():
        if wall:
            return radius - s.x[0, 1]
        return 2 * radius - float(np.hypot(*(s.x[1] - s.x[0])))

    t = [0.0]
    d = [overlap()]
    nmax = int(3 * te / dt) + 10
    for _ in range(nmax):
        s.advance(1)
        t.append(s.t)
        d.append(overlap())
        if d[-1] < 0 < d[-2]:
            break
    t = np.array(t)
    d = np.array(d)
    k1 = int(np.flatnonzero((d[:-1] <= 0) & (d[1:] > 0))[0])
    k2 = int(np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))[-1])
    t_in = t[k1] + (t[k1 + 1] - t[k1]) * (-d[k1]) / (d[k1 + 1] - d[k1])
    t_out = t[k2] + (t[k2 + 1] - t[k2]) * d[k2] / (d[k2] - d[k2 + 1])
    if wall:
        vn_after = s.v[0, 1]
    else:
        n = (s.x[1] - s.x[0]) / np.hypot(*(s.x[1] - s.x[0]))
        vn_after = float((s.v[1] - s.v[0]) @ n)
    return dict(e=float(vn_after / v0), t_contact=float(t_out - t_in), t_e=te, system=s,
                t=t, overlap=d)


def effective_restitution(model: ContactModel, m: float, dt: float, wall: bool = False,
                          phases: int = 16) -> tuple[float, float, float]:
    """(mean, min, max) restitution of head-on binary collisions at this dt over contact phases.

    Velocity Verlet with the damping evaluated at half-step velocities (as LAMMPS) makes the
    restitution depend on where in a step the contact starts (paper-notes C13).
    """
    es = [binary_collision(model, m, dt, wall, phase=(k + 0.5) / phases)["e"]
          for k in range(phases)]
    return float(np.mean(es)), float(np.min(es)), float(np.max(es))


MAX_OVERLAP = 1.0  # overlap / radius beyond which discs are passing through each other


def _check(s: DemSystem, spec: Spec) -> float:
    """Raise BlowUpError on a non-finite state, a lost disc or discs passing through each other
    (overlap > one radius); return the largest overlap / radius."""
    W = spec.sand.width
    bad = ~np.isfinite(s.x).all(axis=1) | ~np.isfinite(s.v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise BlowUpError(f"disc {i} has a non-finite state (x = {s.x[i].tolist()}, "
                          f"v = {s.v[i].tolist()}) at t = {s.t:.6g} s")
    lost = s.x[:, 1] < -s.r
    if s.lateral == "walls":
        lost |= (s.x[:, 0] < -s.r) | (s.x[:, 0] > W + s.r)
    if lost.any():
        i = int(np.flatnonzero(lost)[0])
        raise BlowUpError(
            f"disc {i} left the domain through a wall (x = {s.x[i].tolist()} m) at "
            f"t = {s.t:.6g} s: the contact is too soft for this impact (check K_n / t_e and dt)")
    q, i, j = s.max_overlap()
    if q > MAX_OVERLAP:
        other = "the target" if j < 0 else f"disc {j}"
        raise BlowUpError(
            f"disc {i} (x = {s.x[i].tolist()} m) overlaps {other} by {q:.2f} radii at "
            f"t = {s.t:.6g} s: discs pass through each other; the contact is too soft for this "
            "impact (check K_n / t_e and dt)")
    return q


def build_rigid_system(spec: Spec) -> tuple[DemSystem, float, float, float]:
    """The slug and walls of the rigid-target problem: (system, dt, t_e, achieved ρ̄)."""
    sand = spec.sand
    slug = make_slug(sand, y0=0.0)
    dt, t_e = default_dt(spec)
    sys_ = DemSystem(x=slug.x, v=slug.v, r=slug.r, m=slug.m, model=ContactModel.from_sand(sand),
                     dt=dt, width=sand.width, lateral=sand.lateral, has_target=True, target_y=0.0)
    return sys_, dt, t_e, slug.rho_bar


def run_rigid_target(spec: Spec, progress: Progress = None, frames: int | None = None) -> SimResult:
    """Simulate the slug of ``spec.sand`` against a rigid stationary target.

    Runs to t = t_end_bar H/v_0 (``spec.run.t_end_bar``, default 1.6) at dt = dt_fraction × t_e
    (or ``spec.run.dt``), sampling the history about 2000 times (or every ``run.sample_every``
    steps). Stops early once every disc has left the target and moves away from it after the
    loading time ε_s H/v_0. Raises :class:`BlowUpError` on NaN or a disc leaving the domain.
    """
    wall0 = time.perf_counter()
    sand = spec.sand
    s, dt, t_e, rho_bar = build_rigid_system(spec)
    W, H, v0 = sand.width, sand.height, sand.velocity
    t_end_bar = spec.run.t_end_bar if spec.run.t_end_bar is not None else T_END_BAR_DEFAULT
    t_end = t_end_bar * H / v0
    n_total = int(math.ceil(t_end / dt - 1e-9))
    every = spec.run.sample_every or max(1, n_total // DEFAULT_SAMPLES)
    n_frames = spec.run.frames if frames is None else frames
    frame_every = max(1, n_total // n_frames) if n_frames else 0
    P0 = s.momentum().copy()
    I0_discs = float(-P0[1] / W)
    t_load = sand.eps_s * H / v0

    cols = {k: [] for k in (
        "t", "p_f_inst", "I_t", "kinetic_energy", "rotational_energy", "elastic_energy",
        "momentum_x", "momentum_y", "J_target_x", "J_target_y", "J_left_x", "J_right_x",
        "J_lateral_y",
        "n_target_contacts", "n_pair_contacts", "momentum_error", "max_overlap_over_r")}
    frames_out: list[Frame] = []
    scale = np.abs(P0).max() or 1.0
    max_err = 0.0

    def sample():
        nonlocal max_err
        P = s.momentum()
        Jt = s.J.sum(axis=0)
        err = float(np.abs(P + Jt - P0).max() / scale)
        max_err = max(max_err, err)
        et, er = s.kinetic_energy()
        en, es = s.elastic_energy()
        cols["t"].append(s.t)
        cols["p_f_inst"].append(-s.fwall[TARGET, 1] / W)  # Eq. (3.15)
        cols["I_t"].append(-s.J[TARGET, 1] / W)  # Eq. (3.16), p_t = p_f
        cols["kinetic_energy"].append(et)
        cols["rotational_energy"].append(er)
        cols["elastic_energy"].append(en + es)
        cols["momentum_x"].append(P[0])
        cols["momentum_y"].append(P[1])
        cols["J_target_x"].append(s.J[TARGET, 0])
        cols["J_target_y"].append(s.J[TARGET, 1])
        cols["J_left_x"].append(s.J[LEFT, 0])
        cols["J_right_x"].append(s.J[RIGHT, 0])
        cols["J_lateral_y"].append(s.J[LEFT, 1] + s.J[RIGHT, 1])  # friction of the side walls
        cols["n_target_contacts"].append(s.n_target_contacts)
        cols["n_pair_contacts"].append(s.n_pair_contacts)
        cols["momentum_error"].append(err)

    def frame():
        frames_out.append(Frame(t=s.t, disc_x=s.x.copy(), disc_v=s.v.copy(), disc_r=s.r.copy()))

    cols["max_overlap_over_r"].append(0.0)
    sample()
    if frame_every:
        frame()
    stopped_early = False
    while s.n_steps < n_total:
        k = min(every, n_total - s.n_steps)
        s.advance(k)
        try:
            cols["max_overlap_over_r"].append(_check(s, spec))
        except BlowUpError as err:  # keep what the run produced up to here
            n = len(cols["t"])
            err.history = {"t": cols["t"], "p_f": cols["p_f_inst"], "p_t": cols["p_f_inst"],
                           "I_t": cols["I_t"], "eps_c": [0.0] * n}
            raise
        sample()
        if frame_every and s.n_steps % frame_every < k:
            frame()
        if progress is not None:
            progress(s.t, t_end)
        if (s.t > t_load and s.n_target_contacts == 0 and np.all(s.v[:, 1] > 0.0)
                and np.all(s.x[:, 1] > s.r)):
            stopped_early = s.n_steps < n_total
            break

    hist = {k: np.asarray(v, dtype=np.int64 if k.startswith("n_") else float)
            for k, v in cols.items()}
    t = hist["t"]
    I_t = hist["I_t"]
    # p_f over each sample interval: the exact impulse received divided by the interval, so that
    # the trapezoid-free sum of p_f dt reproduces I_t (the instantaneous Eq. 3.15 is p_f_inst)
    p_f = np.zeros_like(t)
    if t.size > 1:
        p_f[1:] = np.diff(I_t) / np.diff(t)
    hist["p_f"] = p_f
    hist["p_t"] = p_f.copy()
    hist["eps_c"] = np.zeros_like(t)
    hist["t_bar"] = t * v0 / H
    info = dict(
        engine="dem", scenario="rigid", n_particles=s.n, n_elements=0, n_steps=s.n_steps,
        dt=dt, t_e=t_e, t_e_wall=s.model.t_e(float(s.m[0])), t_end=t_end,
        gamma_n_pair=s.model.gamma_n(float(s.m[0]) / 2.0),
        gamma_n_wall=s.model.gamma_n(float(s.m[0])),
        kn=s.model.kn, ks=s.model.ks,
        momentum_balance_error=max_err, rho_bar_achieved=rho_bar, I0_discs=I0_discs,
        n_rebuilds=s.n_rebuilds, sample_every=every, stopped_early=stopped_early,
        max_overlap_over_D=float(np.max(cols["max_overlap_over_r"])) / 2.0,
        wall_time_s=time.perf_counter() - wall0,
    )
    e_mean, e_min, e_max = effective_restitution(s.model, float(s.m[0]), dt)
    info["effective_restitution_default_dt"] = e_mean
    info["effective_restitution_range"] = [e_min, e_max]
    info["effective_restitution_wall_default_dt"] = effective_restitution(
        s.model, float(s.m[0]), dt, wall=True)[0]
    return SimResult(history=hist, info=info, frames=frames_out, stopped_early=stopped_early)
