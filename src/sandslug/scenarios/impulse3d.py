"""The impulse load on a 3D plate (``run.load = "impulse"``, target kinds of
``targets/plate3d.py``): no sand; the plate (or its front face) starts with the uniform
velocity ``target.initial_velocity`` in −x_3 and deforms on its supports.

The history, as the 2D beam's (:mod:`.impulse`), per unit plan area of the whole plate (the
model's values × ``Mesh3D.factor`` / the plan area): ``I_t`` the supports' x_3 impulse (the clamp
or the foundation), ``p_t`` its rate, ``p_f`` = 0, ``P_s`` the plate's momentum in −x_3,
``w_mid``/``w_front`` the deflections of the back and front faces on the axis (m, positive in
−x_3), ``w_max_plate`` the largest deflection of the back face anywhere, ``core_crush_mid`` and
``eps_c`` (sandwich), the energies of :func:`sandslug.fe.solver3d.energies` and
``momentum_error`` = |P_s + I_t − P_0|/P_0. summary.json adds the totals in N s and J, the
profile w(r) of the back face at the end (``w_profile_r``, ``w_profile_w``; also
``profile.csv``/``profile.png`` in the run folder), Jones' bounds for a plastic circular plate,
and the hourglass energy (none: the element has no zero-energy mode but the rigid ones).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SpecError
from ..fe import solver3d as S3
from ..result import Frame, Progress, SimResult

_COLS = ("kinetic", "elastic", "plastic", "viscous", "contact_loss", "external_work",
         "internal_work")
PROFILE_BINS = 24


def section_frame(model: S3.FE3Model, x: np.ndarray, cell: dict, t: float) -> Frame:
    """The picture's frame: the hex faces on the plane x_2 = 0 (a symmetry plane, or the mesh
    line through the axis), as 2D quads in (x_1, x_3), each with its hex's cell data."""
    mesh = model.mesh
    from ..fe.hex import FACES

    faces = mesh.hexes[:, FACES].reshape(-1, 4)
    owner = np.repeat(np.arange(mesh.n_elements), 6)
    on = np.all(np.abs(mesh.x[faces, 1]) < 1e-9 * mesh.size, axis=1)
    f, o = faces[on], owner[on]
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    f, o = f[first], o[first]
    used, inv = np.unique(f, return_inverse=True)
    quads = inv.reshape(-1, 4)
    p = x[used][:, [0, 2]]
    a, b, c, d = (p[quads[:, i]] for i in range(4))
    area = (c[:, 0] - a[:, 0]) * (d[:, 1] - b[:, 1]) - (d[:, 0] - b[:, 0]) * (c[:, 1] - a[:, 1])
    quads[area < 0] = quads[area < 0][:, ::-1]
    return Frame(t=t, nodes=p, quads=quads, cell_data={k: np.asarray(v)[o] for k, v in cell.items()})


def deflection_profile(model: S3.FE3Model, x0: np.ndarray, x: np.ndarray,
                       bins: int = PROFILE_BINS) -> tuple[np.ndarray, np.ndarray]:
    """(r, w) of the back face: w = −Δx_3 of its nodes, averaged in equal bins of the initial
    radius (of max(|x_1|, |x_2|) for a square plate)."""
    mesh = model.mesh
    b = mesh.bottom
    r = (np.hypot(x0[b, 0], x0[b, 1]) if mesh.shape == "circular"
         else np.maximum(np.abs(x0[b, 0]), np.abs(x0[b, 1])))
    w = x0[b, 2] - x[b, 2]
    edges = np.linspace(0.0, r.max() * (1 + 1e-12), bins + 1)
    k = np.clip(np.digitize(r, edges) - 1, 0, bins - 1)
    n = np.bincount(k, minlength=bins)
    keep = n > 0
    rm = np.bincount(k, weights=r, minlength=bins)[keep] / n[keep]
    wm = np.bincount(k, weights=w, minlength=bins)[keep] / n[keep]
    return rm, wm


class Impulse3DStepper:
    """The plate alone from its initial velocity, as a :class:`sandslug.driver.Stepper`."""

    def __init__(self, spec, model: S3.FE3Model):
        t = spec.target
        if t.initial_velocity is None:
            raise SpecError("[run].load = 'impulse' needs target.initial_velocity (m/s)",
                            "target.initial_velocity")
        self.target, self.model = t, model
        self.fe = S3.init_state(model)
        self.lim = S3.stable_dt(model, self.fe)
        if spec.run.dt is not None:
            from ..checks import check_fe_dt

            check_fe_dt(spec.run.dt, self.lim)
            self.dt = float(spec.run.dt)
        else:
            self.dt = spec.run.fe_safety * self.lim
        mesh = model.mesh
        self.scale = mesh.factor / t.plan_area  # model → whole plate per unit plan area
        self.fe.v[t.impulse_nodes(mesh), 2] = -float(t.initial_velocity)
        self.fe.v[model.supports.fixed != 0] = 0.0
        self.P0 = float(-np.dot(self.fe.m, self.fe.v[:, 2]))
        self.E0 = S3.kinetic_energy(self.fe)
        self.probes = t.probes(mesh)
        self.last = np.array([0.0, 0.0])
        self.max_err = 0.0

    @property
    def t(self) -> float:
        return self.fe.t

    @property
    def n_steps(self) -> int:
        return self.fe.n_steps

    def advance(self, n_max: int, t_stop: float) -> None:
        n = max(1, min(n_max, int(math.ceil((t_stop - self.fe.t) / self.dt - 1e-9))))
        S3.step(self.model, self.fe, self.dt, None, n)

    def sample(self) -> dict:
        st, c = self.fe, self.scale
        J = float(st.acc[S3.A_J + 2])
        P_s = float(-np.dot(st.m, st.v[:, 2]))
        err = abs(P_s + J - self.P0) / max(abs(self.P0), 1e-300)
        self.max_err = max(self.max_err, err)
        dtw = st.t - self.last[0]
        w = st.x0[:, 2] - st.x[:, 2]
        row = {"t": st.t, "p_f": 0.0, "p_t": (J * c - self.last[1]) / dtw if dtw > 0 else 0.0,
               "I_t": J * c, "P_s": P_s * c, "eps_c": 0.0, "momentum_error": err,
               "w_max_plate": float(w[self.model.mesh.bottom].max())}
        for name, n in self.probes.items():
            row[name] = float(w[n])
        if self.target.sandwich:
            row["core_crush_mid"] = row["w_front"] - row["w_mid"]
            row["eps_c"] = row["core_crush_mid"] / self.target.core_thickness
        en = S3.energies(st)
        row.update({k: en[k] * c for k in _COLS})
        self.last[:] = [st.t, J * c]
        return row

    def check(self) -> None:
        pass

    def finished(self) -> bool:
        return False

    def frame(self) -> Frame:
        st, mesh = self.fe, self.model.mesh
        eq = st.eps_p_eq.reshape(-1, 8).mean(axis=1)
        s = st.sig.reshape(-1, 8, 6).mean(axis=1)
        cell = {"eps_p": eq, "sigma_33": s[:, 2], "sigma_11": s[:, 0], "sigma_22": s[:, 1],
                "eps_p_33": st.hist[:, 2].reshape(-1, 8).mean(axis=1)}
        fr = Frame(t=st.t, nodes=st.x.copy(), node_v=st.v.copy(), hexes=mesh.hexes.copy(),
                   cell_data=cell, reference=mesh.x,
                   cell_material=np.asarray(mesh.mat, dtype=np.int32))
        fr.picture = section_frame(self.model, st.x, {"eps_p": eq}, st.t)
        return fr

    def state(self) -> dict:
        st = S3.checkpoint_arrays(self.fe)
        st["scalars"] = np.array([self.fe.t, self.fe.n_steps, self.max_err])
        st["last"] = self.last
        return st

    def restore(self, st: dict) -> None:
        S3.restore_arrays(self.fe, st)
        self.fe.t, self.fe.n_steps = float(st["scalars"][0]), int(st["scalars"][1])
        self.max_err = float(st["scalars"][2])
        self.last = np.array(st["last"])

    def info(self) -> dict:
        return {"dt": float(self.dt), "n_steps": int(self.fe.n_steps)}


def write_profile(out, r: np.ndarray, w: np.ndarray, title: str) -> None:
    """``profile.csv`` (r, w in m) and ``profile.png`` of the final deflection profile."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import savefig, write_text

    out = Path(out)
    write_text(out / "profile.csv", "r_m,w_m\n" + "".join(f"{a:.9e},{b:.9e}\n" for a, b in zip(r, w)))
    fig, ax = plt.subplots(figsize=(5.5, 3.4), layout="constrained")
    ax.plot(r * 1e3, w * 1e3, "o-", ms=3)
    ax.set_xlabel(r"$r$ (mm)")
    ax.set_ylabel(r"$w$ (mm), back face, at the end")
    ax.invert_yaxis()
    ax.set_title(title, fontsize=9)
    savefig(fig, out / "profile.png", dpi=110)
    plt.close(fig)


def run_impulse_3d(spec, progress: Progress = None, out=None, frame_sink=None,
                   resume: dict | None = None) -> SimResult:
    """The ``load = "impulse"`` scenario of a 3D plate (module docstring)."""
    from ..driver import run_spec_stepper
    from .model import end_time

    t = spec.target
    model = t.build_model(spec.sand)
    st = Impulse3DStepper(spec, model)
    t_end = end_time(spec, "impulse")
    res = run_spec_stepper(st, spec, t_end, spec.run.sample_interval(t_end, st.dt), progress,
                           out, frame_sink, resume)
    h = {k: np.asarray(v, dtype=float) for k, v in res.history.items()}
    c = st.scale
    bal = h["kinetic"] + h["elastic"] + h["plastic"] + h["viscous"] + h["contact_loss"]
    E0 = st.E0 * c
    en_err = float(np.max(np.abs(bal[1:] - E0)) / E0) if len(bal) > 1 else 0.0
    r, w = deflection_profile(model, st.fe.x0, st.fe.x)
    area = t.plan_area
    info = {
        "engine": "fe3d-impulse", "n_particles": 0, "n_elements": int(model.mesh.n_elements),
        "n_nodes": int(model.mesh.n_nodes), "n_steps": int(st.fe.n_steps), "dt": st.dt,
        "dt_fe_stable": st.lim, "plan_size": float(t.plan_size or t.default_plan_size()),
        "symmetry": model.mesh.symmetry, "t_end": float(t_end),
        "momentum_balance_error": float(np.max(h["momentum_error"])),
        "energy_balance_error": en_err,
        "initial_momentum": st.P0 * model.mesh.factor, "initial_kinetic_energy": st.E0 * model.mesh.factor,
        "I_t_final_total": float(h["I_t"][-1] * area), "plate_area": area,
        "hourglass_energy_fraction": 0.0,
        "w_profile_r": [float(v) for v in r], "w_profile_w": [float(v) for v in w],
        "frequency_plate_theory": t.frequency(),
    }
    j = t.jones()
    if j is not None:
        info.update({"jones_lambda": j.lam, "jones_W_circ": j.W_circ, "jones_W_insc": j.W_insc,
                     "jones_T": j.T})
    if out is not None:
        write_profile(out, r, w, f"{spec.name}: {t.label()}")
    return SimResult(history=h, info=info, frames=res.frames, stopped_early=res.stopped_early)
