"""A 3D slug of spheres against a rigid target: an infinite face or a finite disc (x_3 = 0).

The slug (:func:`sandslug.scenarios.sand.slug3_for`) fills a cylinder about the x_3 axis (a
quarter of it by default, mirror planes x_1 = 0 and x_2 = 0) or a laterally periodic box, its
front at x_3 = ``sand.standoff`` (default 0), moving in −x_3. Every extensive output is of the
whole slug (the model's × 4 for a quarter, × 2 for a half): the force on the target F(t) (N),
its impulse (N s); p_f (Pa) is F over the slug's footprint A (its cross-section) and I_t = ∫p_f dt,
so I_t/I_0 with I_0 = ρ̄ρ_s H v_0 is the fraction of the slug's momentum the target took. The
pressure footprint p(r, t): the target's normal force on the spheres whose centres lie in each
ring r ∈ [r_k, r_{k+1}) about the axis (the box's centre), over the ring's area.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..dem.state3d import Plane, SphereSystem
from ..errors import BlowUpError, Interrupted, SpecError
from ..result import Frame, Progress, SimResult
from ..spec import Spec, with_overrides
from .sand import contact_model, slug3_for
from .model import end_time

FACTOR = {"full": 1.0, "half": 2.0, "quarter": 4.0}
N_RINGS = 24
MAX_OVERLAP = 1.0
# the engine's arrays per sphere: ~33 doubles of state and boundaries and ~8 records of 13
# words each, doubled while a rebuild holds the old and the new list (an estimate)
BYTES_PER_SPHERE = 2400


def sphere_count(sand) -> int:
    """The model's sphere count, ρ̄ V / (π D³/6) of the model's share V of the slug, without
    packing it (:func:`sandslug.plausible.particle_count` reads it before a run allocates)."""
    vol = footprint_area(sand) * sand.height / FACTOR[sand.model_symmetry]
    return int(round(sand.rho_bar * vol / (math.pi * sand.diameter**3 / 6.0)))


def check_size(sand) -> int:
    """The model's sphere count, refused (one line) before any allocation where its arrays
    would not fit in the memory this machine has."""
    import os

    n = sphere_count(sand)
    try:
        avail = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return n
    if n * BYTES_PER_SPHERE > 0.8 * avail:
        raise SpecError(f"the slug has {n} spheres (about {n * BYTES_PER_SPHERE / 2**30:.1f} GiB "
                        f"of arrays), more than this machine's {avail / 2**30:.1f} GiB allow: "
                        "make sand.width or sand.height smaller, or use a symmetry plane",
                        "sand.width")
    return n


def threads_for(spec: Spec) -> int:
    """``run.threads`` (None: every core numba sees), set for this process."""
    import numba

    n = spec.run.threads or numba.config.NUMBA_NUM_THREADS
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n


def default_dt3(spec: Spec, model) -> tuple[float, float]:
    """(dt, t_e): t_e of the sphere–sphere contact at the impact speed v_0 (Eq. 3.4 for Hooke,
    Hertz's t_c for Hertz–Mindlin), dt = dt_fraction t_e (or ``run.dt``)."""
    sand = spec.sand
    t_e = model.collision_time(sand.particle_mass / 2.0, sand.diameter / 4.0, sand.velocity)
    return (spec.run.dt if spec.run.dt is not None else spec.run.dt_fraction * t_e), t_e


def footprint_area(sand) -> float:
    """The slug's cross-section (whole slug), m²."""
    if sand.shape == "box":
        return sand.width * (sand.depth or sand.width)
    return math.pi * (0.5 * sand.width) ** 2


def build_system(spec: Spec):
    """(system, dt, t_e, slug) of the rigid 3D problem."""
    sand, target = spec.sand, spec.target
    check_size(sand)
    model = contact_model(sand)
    z0 = sand.standoff or 0.0
    slug = slug3_for(sand, z0=z0)
    dt, t_e = default_dt3(spec, model)
    mu_w = sand.friction if sand.wall_friction is None else sand.wall_friction
    box = sand.shape == "box"
    ly = sand.depth or sand.width
    centre = (0.5 * sand.width, 0.5 * ly, 0.0) if box else (0.0, 0.0, 0.0)
    radius = target.face_radius()
    sym = sand.model_symmetry
    s = SphereSystem(x=slug.x, v=slug.v, r=slug.r, m=slug.m, model=model, dt=dt,
                     planes=[Plane((0.0, 0.0, 1.0), 0.0, mu_w, radius, centre)],
                     periodic_x=box, periodic_y=box, lx=sand.width if box else 0.0,
                     ly=ly if box else 0.0, mirror_x=sym == "quarter",
                     mirror_y=sym in ("half", "quarter"), skin=0.5 * sand.diameter)
    return s, dt, t_e, slug


class Rigid3DStepper:
    """The rigid 3D problem as a :class:`sandslug.driver.Stepper`."""

    def __init__(self, spec: Spec):
        sand = spec.sand
        if sand.dimension != 3:
            raise SpecError("the 3D rigid scenario takes sand.dimension = 3", "sand.dimension")
        self.threads = threads_for(spec)
        self.spec = spec
        self.s, self.dt, self.t_e, self.slug = build_system(spec)
        self.sym = sand.model_symmetry
        self.k = FACTOR[self.sym]
        self.A = footprint_area(sand)
        self.P0 = self.s.momentum().copy()
        self.scale = float(np.abs(self.P0).max() or 1.0)
        self.t_load = sand.pulse_duration
        self.max_err = 0.0
        self.q = 0.0
        box = sand.shape == "box"
        ly = sand.depth or sand.width
        self.axis = (0.5 * sand.width, 0.5 * ly) if box else (0.0, 0.0)
        r_out = 0.5 * min(sand.width, ly) if box else 0.75 * sand.width
        self.ring_edges = np.linspace(0.0, r_out, N_RINGS + 1)
        ring = math.pi * np.diff(self.ring_edges**2)
        self.ring_area = ring / self.k  # the model's part of each ring
        self.footprint: list[np.ndarray] = []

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
        s = self.s
        bad = ~np.isfinite(s.x).all(axis=1) | ~np.isfinite(s.v).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise BlowUpError(f"sphere {i} has a non-finite state at t = {s.t:.6g} s")
        radius = s.pl_radius[0]
        rho = np.hypot(s.x[:, 0] - s.pl_centre[0, 0], s.x[:, 1] - s.pl_centre[0, 1])
        through = (s.x[:, 2] < -s.r) & (rho <= radius)
        if through.any():
            i = int(np.flatnonzero(through)[0])
            raise BlowUpError(f"sphere {i} went through the target (x = {s.x[i].tolist()} m) at "
                              f"t = {s.t:.6g} s: the contact is too soft for this impact")
        self.q, i, j = s.max_overlap()
        if self.q > MAX_OVERLAP:
            raise BlowUpError(f"sphere {i} overlaps {'the target' if j < 0 else f'sphere {j}'} "
                              f"by {self.q:.2f} radii at t = {s.t:.6g} s: the contact is too "
                              "soft for this impact")

    def _rings(self) -> np.ndarray:
        s = self.s
        return ring_pressure(s.x, s.fb[:, 0, 2], self.axis, self.ring_edges, self.ring_area)

    def sample(self) -> dict:
        s, k, A = self.s, self.k, self.A
        P = s.momentum()
        err = float(np.abs(P + s.J.sum(axis=0) - self.P0).max() / self.scale)
        self.max_err = max(self.max_err, err)
        et, er = s.kinetic_energy()
        en, es = s.elastic_energy()
        F = -k * s.fwall[0, 2]
        I = -k * s.J[0, 2]
        self.footprint.append(self._rings())
        return {
            "t": s.t, "F_target": F, "I_target": I, "p_f_inst": F / A, "I_t": I / A,
            "kinetic_energy": k * et, "rotational_energy": k * er, "elastic_energy": k * (en + es),
            "momentum_z": k * P[2], "J_target_z": k * s.J[0, 2],
            "J_target_lateral": k * float(np.hypot(s.J[0, 0], s.J[0, 1])),
            "n_target_contacts": s.n_target_contacts, "n_pair_contacts": s.n_pair_contacts,
            "momentum_error": err, "max_overlap_over_r": self.q,
        }

    def finished(self) -> bool:
        s = self.s
        return bool(s.t > self.t_load and s.n_target_contacts == 0 and np.all(s.v[:, 2] > 0.0)
                    and np.all(s.x[:, 2] > s.r))

    def frame(self) -> Frame:
        s = self.s
        return Frame(t=s.t, disc_x=s.x.copy(), disc_v=s.v.copy(), disc_r=s.r.copy())

    def state(self) -> dict:
        st = self.s.state()
        st.update(max_err=np.float64(self.max_err), q=np.float64(self.q),
                  footprint=np.array(self.footprint).reshape(-1, N_RINGS))
        return st

    def restore(self, st: dict) -> None:
        self.s.restore(st)
        self.max_err, self.q = float(st["max_err"]), float(st["q"])
        self.footprint = list(np.asarray(st["footprint"]))

    def info(self) -> dict:
        s, sand = self.s, self.spec.sand
        m = float(s.m.mean())
        return dict(
            engine="dem3d", scenario="rigid3d", dimension=3, symmetry=self.sym,
            n_particles=s.n, n_particles_full_slug=int(round(self.k * s.n)), n_elements=0,
            n_steps=s.n_steps, dt=self.dt, t_e=self.t_e, contact_law=sand.contact_law,
            kn=getattr(s.model, "kn", float("nan")), ks=getattr(s.model, "ks", float("nan")),
            gamma_n_pair=s.model.gamma_n(m / 2.0), gamma_n_wall=s.model.gamma_n(m),
            momentum_balance_error=self.max_err, rho_bar_achieved=self.slug.rho_bar,
            eps_s=sand.eps_s, rho_c=sand.rho_max, footprint_area=self.A,
            I0_spheres=float(-self.k * self.P0[2] / self.A), n_rebuilds=s.n_rebuilds,
            packing_sweeps=self.slug.sweeps, threads=self.threads,
            target_radius=float(s.pl_radius[0]) if np.isfinite(s.pl_radius[0]) else None)


def ring_pressure(x, fz, axis, edges, area) -> np.ndarray:
    """The footprint's row: the normal push fz (N, +x_3) on the spheres whose centres x lie in
    each ring [edges_k, edges_k+1) about ``axis`` (x_1, x_2), over the ring's ``area``, Pa."""
    rho = np.hypot(x[:, 0] - axis[0], x[:, 1] - axis[1])
    k = np.searchsorted(edges, rho, side="right") - 1
    ok = (k >= 0) & (k < N_RINGS) & (fz != 0.0)
    return np.bincount(k[ok], weights=fz[ok], minlength=N_RINGS)[:N_RINGS] / area


def footprint_field(edges, rows, what: str) -> dict:
    """history.nc's 2D variable ``p_footprint(t, r)`` from the sampled ring rows; ``what``
    names the face that pushes (the target, the plate)."""
    mid = 0.5 * (edges[1:] + edges[:-1])
    return dict(
        dims=("t", "r"), coords={"r": (mid, "m", "ring centre: distance from the slug's axis")},
        data=np.array(rows).reshape(-1, N_RINGS), units="Pa",
        long_name=f"pressure footprint p(r, t): {what}'s normal force on the spheres of each "
                  "ring over the ring's area")


def _finish(cols: dict, time_unit: float) -> dict:
    """p_f over each sample interval (ΔI_t/Δt, so Σ p_f Δt = I_t), p_t = p_f, ε_c = 0, t̄."""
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


def run_rigid3d(spec: Spec, progress: Progress = None, frames: int | None = None, out=None,
                frame_sink=None, resume: dict | None = None) -> SimResult:
    """Simulate the 3D slug of ``spec.sand`` against its rigid target (the shared time loop,
    :func:`sandslug.driver.run_spec_stepper`); the footprint p(r, t) goes into
    ``result.fields["p_footprint"]`` (a 2D variable of history.nc)."""
    from ..driver import run_spec_stepper

    wall0 = time.perf_counter()
    st = Rigid3DStepper(spec)
    t_end = end_time(spec, "sand")
    every = spec.run.sample_steps(t_end, st.dt)
    if frames is not None:
        spec = with_overrides(spec, {"run": {"frames": frames}})
    try:
        res = run_spec_stepper(st, spec, t_end, every * st.dt, progress, out, frame_sink, resume)
    except (BlowUpError, Interrupted) as err:  # what it produced, with its derived columns
        if getattr(err, "history", None):
            err.history = _finish(err.history, spec.sand.time_unit)
        raise
    res.history = _finish(res.history, spec.sand.time_unit)
    res.fields["p_footprint"] = footprint_field(st.ring_edges, st.footprint, "the target")
    res.info.update(t_end=t_end, sample_every=every, stopped_early=res.stopped_early,
                    F_max=float(np.max(res.history["F_target"])),
                    I_target_final=float(res.history["I_target"][-1]),
                    max_overlap_over_D=float(np.max(res.history["max_overlap_over_r"])) / 2.0,
                    wall_time_s=time.perf_counter() - wall0)
    return res
