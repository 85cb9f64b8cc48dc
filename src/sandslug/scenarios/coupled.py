"""The coupled discrete-particle / finite-element simulation (paper §3.1, 3.3–3.5).

The discs of :mod:`sandslug.dem` strike the FE structure of :mod:`sandslug.fe` (an elastic block or
a buffer plate resting on, or bonded to, the rigid foundation at x_2 = 0); the slug's front touches
the structure's top surface at t = 0. One explicit step for both, dt = min(dt_fraction t_e,
fe_safety × FE stability limit) (or ``run.dt``, refused above the FE limit):

1. discs: half kick and drift (velocity Verlet), v^{n+½}, x^{n+1};
2. structure: central difference with the contact forces f_ext^n, v^{n+½}, x^{n+1}, f_int^{n+1};
3. forces at n+1: disc–disc and disc–wall, then disc–surface (:mod:`sandslug.coupling`) from the
   half-step velocities of both (consistent: both schemes have v^{n+½} there), which also gives
   f_ext^{n+1} on the surface nodes, equal and opposite;
4. discs: second half kick.

Up to CHECK_EVERY such steps run in one compiled kernel, :func:`sandslug.coupling.coupled_steps`.

Momentum bookkeeping (the master check, ``momentum_balance_error``): discs + structure + the
impulse received by the foundation and the side walls equals the slug's initial momentum. The
structure's momentum at t_n is Σ m v^{n−½} + ½ dt Σ f_ext^n (its velocities live at half steps).

When the sand has left the structure for good (no disc touches it, every disc is above it and
moving away faster than any surface node), the discs no longer affect the structure: it goes on
alone at its own stable step, and after each chunk of its steps the discs fly on by a DEM run of
their own over the same time (they touch only each other and the walls: their collisions can
still send a disc back). Should the structure's surface gain on a disc (an unattached plate
rebounding off the foundation after a slap oscillates about its mean velocity; the face of an
attached thick block rings), the coupled steps resume (:meth:`CoupledStepper._recouple`). An
unattached structure that has lifted off the foundation and moves away from it for good has
nothing more to do: the run stops early — with the sand gone, or still riding on it where the
sand provably cannot bring it back (:meth:`CoupledStepper.finished`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..checks import check_fe_dt
from ..fe.blowup import fe_blowup
from .. import coupling as C
from .sand import contact_model, slug_for
from .rigid import default_dt
from ..dem.blowup import check_discs
from ..dem.state import DemSystem, check_checkpoint_layout
from ..errors import BlowUpError, SandslugError
from ..fe import solver as S
from ..targets import require_structure
from .model import build_model, end_time
from .pulse import core_rows, fe_frame
from ..result import Frame, Progress, SimResult
from ..spec import Spec

CHECK_EVERY = 100  # steps between checks of detachment and of the FE stability limit
DT_HYSTERESIS = 0.05  # change dt only when the limit moved by more than this fraction


# the stepper's own counters a checkpoint carries (the discs', structure's and surface contact's
# arrays go by their structures' fields)
_SCALARS = ("t", "n_steps", "detached", "t_detached", "max_mom_err", "damping_work", "dt",
            "dt_first", "dt_min", "dt_kick")


def default_t_end(spec: Spec) -> float:
    """Long enough for the loading, the core's crush, the sand's rebound, then ≥ 10 periods of
    the structure's fundamental oscillation (4 transits, fixed–free) for I_t^avg
    (:meth:`sandslug.targets.structure.StructureTarget.default_t_end`)."""
    return spec.target.default_t_end(spec.sand, "sand")


class CoupledStepper:
    """Discs + FE structure, advanced together (see the module docstring)."""

    def __init__(self, spec: Spec):
        require_structure(spec.target, "a coupled run", "kind")
        self.spec = spec
        sand = spec.sand
        self.model = build_model(spec)
        self.fe = S.init_state(self.model)
        mesh = self.model.mesh
        target = spec.target
        self.target = target
        self.W = target.loaded_width(sand, mesh)  # pressures and I_t per unit area of it
        self.top = np.ascontiguousarray(mesh.top_nodes, dtype=np.int64)
        x_left, y_front = target.slug_origin(sand, mesh)
        slug = slug_for(sand, y0=y_front)  # the front touches the surface at t = 0 (a plate)
        slug.x[:, 0] += x_left
        self.span = target.span_range(mesh)  # a beam: discs beside it are not lost
        self.t_arrive = (y_front - mesh.height) / sand.velocity  # a stand-off's flight
        self.rho_bar_achieved = slug.rho_bar
        self.dt_dem, self.t_e = default_dt(spec)
        self.fe_safety = spec.run.fe_safety
        # the limit of the mesh as it is; it is re-evaluated every CHECK_EVERY steps as the core
        # crushes (an element crushed by ε has its limit × ~√(1 − ε))
        self.dt_fe_stable = S.stable_dt(mesh, self.model.mtab, compressed=False)
        self.fixed_dt = spec.run.dt is not None
        if self.fixed_dt:
            check_fe_dt(spec.run.dt, self.dt_fe_stable)
            self.dt = float(spec.run.dt)
        else:
            self.dt = min(self.dt_dem, self.fe_safety * self.dt_fe_stable)
        self.dt_min = self.dt
        self.dt_first = self.dt
        self.dt_kick = self.dt
        self.dem = DemSystem(x=slug.x, v=slug.v, r=slug.r, m=slug.m, model=contact_model(sand),
                             dt=self.dt, width=sand.width, lateral=target.disc_lateral(sand),
                             has_target=False)
        self.xs_hist = np.zeros(self.dem.n)
        self.f_ext = np.zeros((mesh.n_nodes, 2))
        self.cout = np.zeros(C.N_OUT)  # the surface contact's accumulators, slots C.OUT_*
        self.t = 0.0
        self.n_steps = 0
        self.detached = False
        self.t_detached = math.nan
        self.P0 = float(self.dem.momentum()[1])
        self.E0 = float(sum(self.dem.kinetic_energy()))
        self.transit = target.transit_time(sand)
        self.unattached = spec.target.attachment == "unattached"
        self.foam = spec.target.core_elements(mesh)
        self.rows = None  # the core's rows from the face (a plate): its face and rear rows' crush
        if self.foam is not None and len(self.foam):
            self.rows = core_rows(mesh, self.foam)
            self.row_area = np.bincount(self.rows, weights=self.fe.area0[self.foam])
        self.settle = target.settle_rule(sand, "sand")  # a beam's early end, or None
        self._couple()
        self._last = {"t": 0.0, "It": 0.0}
        self.max_mom_err = 0.0
        self.damping_work = 0.0

    # ------------------------------------------------------------------ one coupled step
    def _surface(self) -> C.Surface:
        """The disc–structure contact's arrays, packed for the kernels (no copies)."""
        return C.Surface(self.top, self.xs_hist, self.f_ext, self.cout)

    def _couple(self) -> None:
        """Disc–surface forces at the current state into dem.f/tq and f_ext (zeroed first)."""
        self.f_ext[:] = 0.0
        d = self.dem
        C.surface_forces(d.discs, d.law, self._surface(), self.fe.x, self.fe.v, float(self.dt))

    def _kernel(self, n: int) -> None:
        d, fe = self.dem, self.fe
        p, nreb, done, rc, damp = C.coupled_steps(
            int(n), float(self.dt), float(self.dt_first), d.discs, d.pairs, d.walls, d.law,
            d.box, self._surface(), S.state_arrays(fe), S.model_arrays(self.model))
        d.pairs = p
        self.dt_first = self.dt
        self.dt_kick = self.dt  # the discs' last half kick used this dt
        d.n_rebuilds += nreb
        d.n_steps += done
        d.t += done * self.dt
        fe.n_steps += done
        fe.t += done * self.dt
        self.damping_work += damp
        self.n_steps += done
        self.t += done * self.dt
        if rc != 0:
            self._fe_blowup()

    def _fe_blowup(self):
        raise fe_blowup(self.model.mesh, self.fe.x, self.model.mtab, int(self.fe.acc[S.A_BAD]),
                        self.t, self.dt)

    def _adapt_dt(self, limit_to: float) -> None:
        """dt = min(limit_to, fe_safety × the FE limit of the current mesh), with hysteresis."""
        if self.fixed_dt:
            return
        lim = float(S.critical_dt(S.state_arrays(self.fe), S.model_arrays(self.model), 0.0))
        if lim <= 0.0:
            self._fe_blowup()
        new = min(limit_to, self.fe_safety * lim)
        # change when the target moved by more than the hysteresis, and always when the current
        # step has come within 10 % of the limit itself
        if abs(new / self.dt - 1.0) > DT_HYSTERESIS or self.dt > 0.9 * lim:
            self.dt_first = 0.5 * (self.dt + new)
            self.dt = new
            self.dem.dt = new
            self.dt_min = min(self.dt_min, new)

    def advance(self, n_max: int, t_stop: float) -> None:
        while n_max > 0 and self.t < t_stop:
            n = min(n_max, int(math.ceil((t_stop - self.t) / self.dt - 1e-9)),
                    CHECK_EVERY - self.n_steps % CHECK_EVERY)
            n = max(n, 1)
            if self.detached:
                S.step(self.model, self.fe, self.dt, None, n)
                self.n_steps += n
                self.t += n * self.dt
                self._fly(n * self.dt)
                if self._sand_returns():
                    self._recouple()
            else:
                self._kernel(n)
            n_max -= n
            if self.n_steps % CHECK_EVERY == 0:
                if not self.detached and self._sand_gone():
                    self.detached = True
                    self.t_detached = self.t
                self._adapt_dt(np.inf if self.detached else self.dt_dem)

    def _fly(self, span: float) -> None:
        """The discs over ``span`` seconds by a DEM run of their own, at most the discs' dt per
        step (the structure stepped alone over it: they touch only each other and the walls, so
        momentum stays exact; a disc that their collisions send back is seen by the next
        :meth:`_sand_returns`, not carried through the structure)."""
        d = self.dem
        n = max(1, int(math.ceil(span / self.dt_dem - 1e-9)))
        d.dt = span / n
        d.advance(n)

    def _sand_returns(self) -> bool:
        """Whether the structure may reach the sand it left (the discs where they are now, flying
        on at their velocities): within two chunks, to half a radius
        (:func:`C.structure_catches_up`)."""
        d, fe = self.dem, self.fe
        return C.structure_catches_up(
            d.x[:, 1], d.v[:, 1], d.r, fe.x[self.top, 1].max(),
            fe.v[self.top, 1].max(), 2.0 * CHECK_EVERY * self.dt, 0.5 * float(d.r.min()))

    def _recouple(self) -> None:
        """Back to the coupled steps: the discs, flown on with the structure (:meth:`_fly`), are
        where the structure's surface may reach them; the contact forces are evaluated and dt is
        the coupled one."""
        d = self.dem
        self.detached = False
        self.t_detached = math.nan
        f0, tq0 = d.f.copy(), d.tq.copy()
        self._couple()
        # the half kick of the surface forces that a coupled step ends with (usually none: the
        # sand is taken back before it touches), over half the structure's last step, which
        # its next step's impulse ½(dt_old + dt) f_ext completes: momentum stays exact
        h = 0.5 * self.dt
        d.v += h * (d.f - f0) / d.m[:, None]
        d.w += h * (d.tq - tq0) / d.inertia
        self.dt_kick = self.dt
        self.dt_first = self.dt  # the structure stepped alone at dt (a change below resets it)
        self._adapt_dt(self.dt_dem)
        d.dt = self.dt

    def _sand_gone(self) -> bool:
        sand = self.spec.sand
        if (self.cout[C.OUT_CONTACTS] > 0
                or self.t < sand.eps_s * sand.time_unit + self.t_arrive):
            return False
        d, fe = self.dem, self.fe
        ys = fe.x[self.top, 1].max()
        vs = fe.v[self.top, 1].max()
        over = self._over_structure()
        if np.any(d.x[over, 1] - d.r[over] <= ys):
            return False
        # every disc over it moving away faster than the fastest surface node, with a margin
        return bool(np.all(d.v[over, 1] > vs + 1.0))

    def _over_structure(self) -> np.ndarray:
        """The discs that may still touch the structure: all of them, or (a beam) those whose
        centre lies above its span, within a radius (beside it they fly past)."""
        d = self.dem
        if self.span is None:
            return np.ones(d.n, dtype=bool)
        a, b = self.span
        return (d.x[:, 0] >= a - d.r) & (d.x[:, 0] <= b + d.r)

    # ------------------------------------------------------------------ driver protocol
    def structure_momentum(self) -> float:
        """Σ m v^{n−½} + ½ dt Σ f_ext^n: the structure's x_2 momentum at t_n (dt: that of the
        discs' last half kick, which may differ from the next step's after a change of dt)."""
        p = float(np.dot(self.fe.m, self.fe.v[:, 1]))
        if not self.detached:
            p += 0.5 * self.dt_kick * float(self.f_ext[:, 1].sum())
        return p

    def sample(self) -> dict:
        d, fe, W = self.dem, self.fe, self.W
        I_t = fe.acc[S.A_J_FOUND] / W
        dtw = self.t - self._last["t"]
        p_t = (I_t - self._last["It"]) / dtw if dtw > 0 else 0.0
        self._last = {"t": self.t, "It": I_t}
        P_d = float(d.momentum()[1])
        P_s = self.structure_momentum()
        J_w = float(d.J[:, 1].sum())
        J_f = float(fe.acc[S.A_J_FOUND])
        err = abs(P_d + J_w + P_s - J_f - self.P0) / abs(self.P0)
        self.max_mom_err = max(self.max_mom_err, err)
        e_kin, e_el, en = self._energies()
        # everything the slug's kinetic energy has become; the rest was dissipated in the
        # contacts (disc–disc and disc–wall dashpots and friction, the plate contact's)
        known = (e_kin + e_el + en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
                 + en["contact_loss"])
        row = {
            "t": self.t,
            "p_f": -self.cout[C.OUT_F2] / W if not self.detached else 0.0,  # Eq. (3.15)
            "p_t": p_t,
            "I_t": I_t,  # Eq. (3.16)
            "eps_c": self.target.core_compression(self.model.mesh, fe.x),
            "eps_c_plastic": self.permanent_compression(),
            "momentum_discs": -P_d / W,
            "momentum_structure": -P_s / W,
            "impulse_side_walls": J_w / W,
            "momentum_error": err,
            "n_contacts": self.cout[C.OUT_CONTACTS] if not self.detached else 0.0,
            "disc_kinetic": e_kin / W,
            "disc_elastic": e_el / W,
            "fe_kinetic": en["kinetic"] / W,
            "fe_elastic": en["elastic"] / W,
            "fe_plastic": en["plastic"] / W,
            "fe_viscous": en["viscous"] / W,
            "fe_landing_loss": en["contact_loss"] / W,
            "plate_contact_damping": self.damping_work / W,
            "contact_dissipation": (self.E0 - known) / W,
            "face_velocity": float(fe.v[self.top, 1].mean()),
            "lifted_off": float(self.unattached and fe.x[self.model.mesh.bottom_nodes, 1].min() > 0),
            **self.target.probe_values(self.model.mesh, fe.x),
        }
        if self.rows is not None:  # where a plastic shock starts (§2.1.1), where it ends (event i)
            rc = self.row_compression()
            row["eps_c_face"], row["eps_c_rear"] = float(rc[0]), float(rc[-1])
        if self.settle is not None:
            self.settle.add(row)
        return row

    def _energies(self) -> tuple[float, float, dict]:
        """(the discs' kinetic energy, translational and rotational; the elastic energy of their
        contacts, the surface contact's springs included; the structure's :func:`S.energies`)."""
        d = self.dem
        et, er = d.kinetic_energy()
        el_n, el_t = d.elastic_energy()
        el_s = self.cout[C.OUT_SPRING_ENERGY] if not self.detached else 0.0
        return et + er, el_n + el_t + el_s, S.energies(self.model, self.fe)

    def permanent_compression(self) -> float:
        """The core's permanent compression Δc/c: the area-weighted mean over the core of the
        nominal strain 1 − exp(ε^p_22) (the kernel's strains are logarithmic)."""
        if self.foam is None or len(self.foam) == 0:
            return 0.0
        a = self.fe.area0[self.foam]
        nominal = -np.expm1(self.fe.epsp[self.foam, 1])
        return float((nominal * a).sum() / a.sum())

    def row_compression(self) -> np.ndarray:
        """The core's permanent compression row by row from the face: the area-weighted mean
        over each row of the nominal strain 1 − exp(ε^p_22)."""
        a = self.fe.area0[self.foam]
        nominal = -np.expm1(self.fe.epsp[self.foam, 1])
        return np.bincount(self.rows, weights=nominal * a) / self.row_area

    def finished(self) -> bool:
        """Whether nothing more can happen to I_t: an unattached structure that has lifted off
        the foundation and moves away from it for good (module docstring; docs/theory/coupled.md,
        "When a run stops early"): its lowest node higher than twice its vibration amplitude
        over a period, and its mean velocity away from the foundation positive now and for ever
        after — with the sand gone (it no longer acts), or still on or near it when the
        sand cannot take enough from it (:meth:`_least_velocity`). A beam: its answer has
        settled (``target.settle_rule``)."""
        if self.settle is not None:
            return self.settle.done()
        if not self.unattached:
            return False
        fe = self.fe
        bot = self.model.mesh.bottom_nodes
        V = float(np.dot(fe.m, fe.v[:, 1]) / fe.m.sum())
        if V <= 0.0:
            return False
        v_amp = float(np.abs(fe.v[bot, 1] - V).max())
        if not fe.x[bot, 1].min() > 2.0 * v_amp * 4.0 * self.transit + 1e-12:
            return False
        return self.detached or self._least_velocity() > 0.0

    def _least_velocity(self) -> float:
        """The least velocity the structure can have from now on with the sand still on or near
        it (:func:`C.least_velocity`: the structure and every disc exchange x_2 momentum only with
        each other once the structure has left the foundation; −inf where something else could
        act on them in x_2: lateral walls with friction, or a beam's span with discs beside it)."""
        sand = self.spec.sand
        if self.span is not None or (self.target.disc_lateral(sand) == "walls"
                                     and sand.lateral_friction > 0.0):
            return -math.inf
        d, fe = self.dem, self.fe
        e_kin, e_el, en = self._energies()
        E = e_kin + e_el + en["kinetic"] + en["elastic"]
        return C.least_velocity(float(fe.m.sum()), self.structure_momentum(), float(d.m.sum()),
                                float(d.momentum()[1]), float(E))

    def check(self) -> None:
        """BlowUpError on a non-finite disc, or a disc whose centre is two radii below the
        structure's lowest surface node or outside a lateral wall (:func:`check_discs`)."""
        ymin = self.fe.x[self.top, 1].min()
        floor = ymin - 2.0 * self.dem.r
        if self.span is not None:  # a beam: below it beside its span is not through it
            floor = np.where(self._over_structure(), floor, -np.inf)
        check_discs(self.dem, self.t, floor, "the structure")

    def frame(self) -> Frame:
        d, fe = self.dem, self.fe
        fr = fe_frame(self.model, fe)
        fr.t, fr.disc_x, fr.disc_v, fr.disc_r = self.t, d.x.copy(), d.v.copy(), d.r.copy()
        return fr

    def info(self) -> dict:
        return {
            "engine": "coupled",
            "n_particles": int(self.dem.n),
            "n_elements": int(self.model.mesh.n_elements),
            "n_nodes": int(self.model.mesh.n_nodes),
            "n_steps": int(self.n_steps),
            "dt": float(self.dt),
            "dt_min": float(self.dt_min),
            "dt_final": float(self.dt),
            "dt_dem": float(self.dt_dem),
            "dt_fe_stable": float(self.dt_fe_stable),
            "t_e": float(self.t_e),
            "t_detached": float(self.t_detached),
            "lateral_size": float(self.W / self.model.mesh.n_columns),
            "rho_bar_achieved": float(self.rho_bar_achieved),
            "momentum_balance_error": float(self.max_mom_err),
            "attachment": self.spec.target.attachment,
            "slug_kinetic_energy_J_per_m": float(self.E0),
        }

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        """The discs' structures (DemSystem.state, keys dem_*), the structure's FEArrays fields
        (fe_*), the surface contact's (surface_*) and the counters, by name."""
        st = self.dem.state(prefix="dem_")
        fs = S.state_arrays(self.fe)
        st.update({f"fe_{k}": a for k, a in zip(fs._fields, fs)})
        st.update({f"surface_{k}": a for k, a in zip(C.Surface._fields, self._surface())})
        st.update({k: np.asarray(getattr(self, k)) for k in _SCALARS})
        st.update(fe_t=np.float64(self.fe.t), fe_n_steps=np.int64(self.fe.n_steps),
                  last_t=np.float64(self._last["t"]), last_It=np.float64(self._last["It"]))
        return st

    def restore(self, st: dict) -> None:
        """Continue from :meth:`state`: the discs' arrays are replaced, the structure's and the
        surface contact's (fixed shapes) are copied into place."""
        check_checkpoint_layout(st)
        self.dem.restore(st, prefix="dem_")
        _copy_fields(S.state_arrays(self.fe), st, "fe_")
        _copy_fields(self._surface(), st, "surface_")
        for k in _SCALARS:
            setattr(self, k, type(getattr(self, k))(np.asarray(st[k])))
        self.fe.t, self.fe.n_steps = float(st["fe_t"]), int(st["fe_n_steps"])
        self._last = {"t": float(st["last_t"]), "It": float(st["last_It"])}
        self.dem.dt = self.dt


def _copy_fields(struct, st: dict, prefix: str) -> None:
    """Copy the checkpoint's ``{prefix}{field}`` arrays into the arrays of ``struct`` (a
    NamedTuple of arrays of fixed shapes); SandslugError if one is missing or of another shape."""
    for k, a in zip(struct._fields, struct):
        if not isinstance(a, np.ndarray):
            continue
        src = st.get(prefix + k)
        if src is None or np.shape(src) != a.shape:
            got = "missing" if src is None else f"of shape {np.shape(src)}"
            raise SandslugError(f"checkpoint array {prefix + k} is {got}, this run needs "
                                f"{a.shape}: the checkpoint is of another run", "checkpoint")
        np.copyto(a, src)


def run_coupled(spec: Spec, progress: Progress = None, out: Path | None = None,
                frame_sink=None, resume: dict | None = None) -> SimResult:
    """Run the coupled scenario of ``spec`` (checkpoints under ``out/checkpoints`` if asked)."""
    from ..driver import run_spec_stepper

    st = CoupledStepper(spec)
    t_end = end_time(spec, "sand")
    sample_dt = spec.run.sample_interval(t_end, st.dt, adaptive=True)
    res = run_spec_stepper(st, spec, t_end, sample_dt, progress, out, frame_sink, resume)
    res.info["t_end"] = t_end
    res.info["momentum_balance_error"] = float(np.max(res.history["momentum_error"]))
    return res
