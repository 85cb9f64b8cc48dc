"""A 3D slug of spheres on a 3D plate (issue 23): the clamped plate or the buffer plate on its
foundation (``targets/plate3d.py``), struck on its front face x_3 = T by the slug of
``[sand]`` (``sand.dimension = 3``), whose front touches the face at t = 0 (or
``sand.standoff`` above it).

One FE step Δ (central difference, :mod:`sandslug.fe.solver3d`, ``run.fe_safety`` × its stable
limit, re-read every CHECK_EVERY steps as the mesh deforms) holds k sphere steps dt = Δ/k ≤ ``run.dt_fraction`` t_e (:mod:`sandslug.coupling3d`:
the sand against the surface moving linearly over Δ; the next FE step applies its impulse,
centred on the FE's time, :meth:`Coupled3DStepper._fe_step`): momentum is exact, and the master
check ``momentum_balance_error`` is |sand + structure − the supports' and mirror planes'
impulse + the impulse not yet applied − P_0| over |P_0| (every component).

Only the spheres that can touch something are stepped (:meth:`Coupled3DStepper._regroup`,
every REGROUP_EVERY checks once the slug's rear has arrived): those touching the face or
another sphere, within reach of the face (not above its highest node by the skin plus what its
fastest node gains on them over 2 intervals, nor beyond its edge moving outward) or of their
mirror image, and every sphere that, flying on, could come within the skin of another over
that time (:func:`sandslug.coupling3d.stepped_set`). The others touch nothing: they fly on
ballistically, x = x_0 + (t − t_0) v, exactly as their unforced Verlet steps would, and join
the stepped ones at the first check that finds them within reach. Momentum stays exact (a
sphere that joins or leaves carries no force). What this approximates: the reach is judged
from the velocities at the check (the skin and the factor 2 on the interval cover what forces
change in it); a sphere the plate or another catches faster than that would be taken back late
(``free_sphere_overlaps_max`` in summary.json counts the free spheres found overlapping at
the samples). Sand at rest on the face (near the clamped rim) stays stepped: it touches it.
With no sphere stepped the sand is *released* (``sand_released``): the plate steps alone.

The history, as the 2D runs', per unit area of the slug's footprint A (its cross-section): p_f
the sand's force on the plate over A, I_f its impulse, I_t the supports' x_3 impulse (the clamp
or the foundation) — so I_t/I_0 is the fraction of the slug's momentum that reached them —
and p_t its rate, the energies (fe_*, disc_kinetic); the whole slug and plate (the model's × 4
for a quarter) in F_target (N), I_target (N s, the sand's impulse on the plate) and
I_supports (N s). The deflections
w_mid, w_front, w_max_plate (m) and the core's crush as :mod:`.impulse3d` gives them; the
footprint p(r, t) of the sand on the face as :mod:`.rigid3d`'s.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import coupling3d as C3
from ..dem.state3d import SphereSystem
from ..errors import BlowUpError, Interrupted, SpecError
from ..fe import solver3d as S3
from ..result import Frame, Progress, SimResult
from ..spec import Spec
from .impulse3d import deflection_profile, section_frame, write_profile
from .model import end_time
from .rigid3d import (FACTOR, N_RINGS, check_size, default_dt3, footprint_area,
                      footprint_field, ring_pressure, threads_for)
from .sand import contact_model, slug3_for

# the structure's energies (solver3d.energies) → history columns, per unit area of A
_COLS = {"kinetic": "fe_kinetic", "elastic": "fe_elastic", "plastic": "fe_plastic",
         "viscous": "fe_viscous", "contact_loss": "fe_landing_loss"}
CHECK_EVERY = 10  # FE steps between the checks of which spheres are stepped
REGROUP_EVERY = 4  # checks between the choices of the spheres stepped (after the slug's arrival)
REGROUP_MIN = 64  # spheres that leave the stepped set together (or a tenth of it, or all)
MAX_OVERLAP = 1.0  # radii


class Coupled3DStepper:
    """Spheres + hex plate, advanced together (module docstring)."""

    def __init__(self, spec: Spec, slug=None):
        """``slug``: the spheres (a :class:`sandslug.dem.packing3d.Slug3`), instead of the
        packing of ``spec.sand`` (tests: one sphere on the face)."""
        sand, target = spec.sand, spec.target
        if sand.dimension != 3:
            raise SpecError(f"a {target.kind} target is struck by 3D sand: give "
                            "sand.dimension = 3", "sand.dimension")
        if target.initial_velocity:
            raise SpecError(f"target.initial_velocity = {target.initial_velocity:g} m/s is the "
                            "impulse load's: with run.load = \"sand\" leave it out",
                            "target.initial_velocity")
        if sand.shape != "cylinder":
            raise SpecError(f"sand.shape = {sand.shape!r}: a 3D plate is struck by a cylindrical "
                            "slug (shape = \"cylinder\")", "sand.shape")
        self.threads = threads_for(spec)
        self.spec, self.target = spec, target
        self.model = target.build_model(sand)
        mesh = self.model.mesh
        self.sym = sand.model_symmetry
        if self.sym != mesh.symmetry:
            raise SpecError(f"sand.symmetry = {self.sym!r} and target.symmetry = "
                            f"{mesh.symmetry!r} must be the same model", "sand.symmetry")
        self.k = FACTOR[self.sym]
        self.fe = S3.init_state(self.model)
        check_size(sand)
        self.cm = contact_model(sand)
        own = slug is None
        if own:
            slug = slug3_for(sand, z0=mesh.height + (sand.standoff or 0.0))
        self.slug = slug
        dt_s, self.t_e = default_dt3(spec, self.cm)
        self.lim = S3.stable_dt(self.model, self.fe, compressed=False)
        big = spec.run.fe_safety * self.lim
        if spec.run.dt is not None and spec.run.dt > big:
            raise SpecError(f"run.dt = {spec.run.dt:.4g} s exceeds the plate's stable step "
                            f"{spec.run.fe_safety:g} x {self.lim:.4g} s", "run.dt")
        self.fe_safety = spec.run.fe_safety
        self.lim_min = self.lim
        self.dt = min(dt_s, big)
        self.sub = max(1, int(math.floor(big / self.dt * (1 + 1e-12))))
        self.Dt = self.sub * self.dt
        self.mu = sand.friction if sand.wall_friction is None else sand.wall_friction
        self.skin = 0.5 * sand.diameter
        # every sphere's state (X, V, W: the free spheres' at t_free; the stepped ones' live in
        # self.s, the SphereSystem of the spheres ``ids``)
        n = len(slug.r)
        self.X, self.V = np.array(slug.x, float), np.array(slug.v, float)
        self.W, self.R, self.M = np.zeros((n, 3)), np.array(slug.r, float), np.array(slug.m, float)
        self.ids = np.arange(n)
        self.t_free = 0.0
        self.s = self._system(self.X, self.V, self.W)
        self.J_free = np.zeros_like(self.s.J)  # the mirror planes' impulse of past systems
        self.quads = C3.surface_quads(mesh)
        self.surface_nodes = np.unique(self.quads)
        margin = 2.0 * float(slug.r.max()) + 0.5 * sand.diameter
        self.surf = C3.new_surface(self.quads, n, mesh.n_nodes, self.fe.x, margin)
        self.x_grid = self.fe.x.copy()
        self.J_node = np.zeros((mesh.n_nodes, 3))
        self.J_lag = np.zeros((mesh.n_nodes, 3))
        self.f_ext = np.zeros((mesh.n_nodes, 3))
        self.xs = self.fe.x.copy()
        self.x_old = self.fe.x.copy()
        C3.surface_forces3(self.s.spheres, self.s.law_w, self.mu, self.surf, self.fe.x,
                           self.fe.v, 0.0)
        self.f_prev = self.surf.f_node.copy()
        self.A = footprint_area(sand)
        self.P0 = self.s.momentum().copy()
        self.scale = float(np.abs(self.P0).max() or 1.0)
        self.probes = target.probes(mesh)
        self.released = False
        self.t_released = math.nan
        self.n_release = 0
        self.n_regroup = 0
        self.n_dem = 0  # the sand's steps (of dt)
        self.sphere_steps = 0  # sphere-steps taken (spheres stepped × steps)
        self.n_rebuilds = 0
        self.free_overlaps = 0  # most pairs of free spheres overlapping at a sample
        self.max_err = 0.0
        self.q = 0.0
        self.n_fe = 0
        self.ring_edges = np.linspace(0.0, min(0.75 * sand.width, mesh.size), N_RINGS + 1)
        self.ring_area = math.pi * np.diff(self.ring_edges**2) / self.k
        self.footprint: list[np.ndarray] = []
        self.rim = mesh.size if mesh.shape == "circular" else 0.5 * mesh.size
        # the slug's rear has arrived (at v_0 onto its compacted front): before it nothing leaves
        self.t_arrive = ((sand.height * (1.0 + sand.eps_s) + (sand.standoff or 0.0))
                         / sand.velocity) if own else 0.0

    def _system(self, x, v, w) -> SphereSystem:
        ids = self.ids
        return SphereSystem(x=x[ids], v=v[ids], r=self.R[ids], m=self.M[ids], w=w[ids],
                            model=self.cm, dt=self.dt, planes=[],
                            mirror_x=self.sym == "quarter", mirror_y=self.sym in ("half", "quarter"),
                            skin=self.skin)

    # ------------------------------------------------------------------ time
    @property
    def t(self) -> float:
        return self.fe.t

    @property
    def n_steps(self) -> int:
        return self.n_fe

    @property
    def n_stepped(self) -> int:
        """The spheres stepped now (the others fly on ballistically)."""
        return 0 if self.released else len(self.ids)

    @property
    def n_surface_contacts(self) -> int:
        return 0 if self.released else int(self.surf.out[C3.OUT_CONTACTS])

    def _fe_step(self) -> None:
        """One FE step from t_n with f_ext Δ = A = J + ½Δ (F(t_n) − F(t_{n−1})), J the sand's
        impulse on the nodes over the last Δ, F the nodes' force at the FE times: A ≈ Δ F(t_n)
        to second order (the central difference's f_ext^n), and ΣA = ΣJ − ½Δ F(t_n) + ½Δ F(0),
        the difference kept in J_lag (the momentum check counts it)."""
        C3.fe_load(self.J_node, self.surf.f_node, self.f_prev, self.J_lag, self.Dt, self.f_ext)
        S3.step(self.model, self.fe, self.Dt, self.f_ext, 1)

    def _coupled(self) -> None:
        s, fe = self.s, self.fe
        self.x_old[:] = fe.x
        self._fe_step()
        # the face grid lists each face with a margin of r_max + D/2 beyond the largest radius:
        # rebuilt once the face has moved in plane by half of that (the contacts found are the
        # same: the nearest face within reach is listed either way)
        if C3.plan_drift(fe.x, self.x_grid, self.surface_nodes) > 0.5 * (
                self.surf.grid[5] - float(s.r.max())):
            self.surf = C3.regrid(self.surf, fe.x)
            self.x_grid[:] = fe.x
        p, nreb, npc = C3.sand_substeps(
            int(self.sub), float(self.dt), s.spheres, s.pairs, s.walls, s.plane_arrays, s.law,
            s.law_w, float(self.mu), s.box, self.surf, self.x_old, fe.x, fe.v, self.J_node,
            self.xs)
        s.pairs = p
        s.n_rebuilds += nreb
        s.n_pair_contacts = int(npc)
        self.sphere_steps += self.sub * s.n

    def advance(self, n_max: int, t_stop: float) -> None:
        n = max(1, min(n_max, int(math.ceil((t_stop - self.fe.t) / self.Dt - 1e-9))))
        for _ in range(n):
            if self.released:
                self._fe_step()  # the sand flies on (positions brought up at the checks)
            else:
                self._coupled()
            self.n_fe += 1
            self.n_dem += self.sub
            if self.n_fe % CHECK_EVERY == 0:
                self._adapt()
                if self.n_fe % (CHECK_EVERY * REGROUP_EVERY) == 0 and self.t >= self.t_arrive:
                    self._regroup()

    def _adapt(self) -> None:
        """The plate's stable step of the mesh as it now is (a crushed core's hexes are
        thinner): where ``run.fe_safety`` × it has fallen below Δ, Δ shrinks (fewer sphere steps
        in it, or a shorter sphere step when one is left); it does not grow back."""
        lim = S3.stable_dt(self.model, self.fe, compressed=False)
        self.lim_min = min(self.lim_min, lim)
        big = self.fe_safety * lim
        if self.Dt <= big:
            return
        self.dt = min(self.dt, big)
        self.sub = max(1, int(math.floor(big / self.dt * (1 + 1e-12))))
        self.Dt = self.sub * self.dt
        self.s.dt = self.dt

    # ------------------------------------------------------------------ which spheres are stepped
    def spheres_now(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, v, ω) of every sphere at t (the free ones flown on to t)."""
        x = self.X + (self.fe.t - self.t_free) * self.V
        v, w = self.V.copy(), self.W.copy()
        if not self.released:
            x[self.ids], v[self.ids], w[self.ids] = self.s.x, self.s.v, self.s.w
        return x, v, w

    def _regroup(self) -> None:
        """Which spheres are stepped over the next checks (module docstring): the anchors —
        touching the face or another sphere, within reach of the face (not above it by the
        skin plus what the face's fastest node gains on them over 2 checks, nor beyond its edge
        moving outward) or of their own mirror image — and every sphere that could reach a
        stepped one (:func:`sandslug.coupling3d.stepped_set`). Spheres join at once; they leave
        in batches (at least REGROUP_MIN, or a tenth of those stepped, or all)."""
        s = self.s
        x, v, w = self.spheres_now()
        r, T, skin = self.R, 2.0 * CHECK_EVERY * REGROUP_EVERY * self.Dt, self.skin
        anchor = np.zeros(len(r), bool)
        if not self.released:
            anchor[self.ids[self.surf.face >= 0]] = True
            p = s.pairs
            t = p.touch > 0
            anchor[self.ids[p.pi[t]]] = True
            anchor[self.ids[p.pj[t]]] = True
        z, vz = self._surface_z()
        above = x[:, 2] - r > z + skin + T * np.maximum(0.0, vz - v[:, 2])
        rho = self._plan_radius(x)
        vr = (x[:, 0] * v[:, 0] + x[:, 1] * v[:, 1]) / np.maximum(rho, 1e-300)
        beyond = (rho - r > self.rim + skin) & (vr >= 0.0)
        anchor |= ~(above | beyond)
        mx, my = self.sym == "quarter", self.sym in ("half", "quarter")
        for on, c in ((mx, 0), (my, 1)):
            if on:
                anchor |= x[:, c] - r <= 0.5 * skin + T * np.maximum(0.0, -v[:, c])
        act = C3.stepped_set(x, v, r, anchor, skin, T, mx, my)
        was = np.zeros(len(r), bool)
        if not self.released:
            was[self.ids] = True
        joins = bool(np.any(act & ~was))
        leaves = int(np.count_nonzero(was & ~act))
        if not joins and (leaves == 0 or (act.any() and leaves < max(REGROUP_MIN,
                                                                   0.1 * was.sum()))):
            return
        self._rebuild(act, x, v, w)

    def _rebuild(self, act: np.ndarray, x, v, w) -> None:
        """The SphereSystem of the spheres ``act``; the others fly on from their state now.
        What the stepped ones carry (forces, springs, the face contacts) is copied, not
        recomputed: a sphere that joins or leaves touches nothing, so nothing changes."""
        old, was_released = self.s, self.released
        old_ids = self.ids
        self.X, self.V, self.W = x, v, w
        self.t_free = self.fe.t
        if not was_released:
            self.J_free += old.J
            self.n_rebuilds += old.n_rebuilds
        self.n_regroup += 1
        if not act.any():
            self.released, self.t_released = True, self.fe.t
            self.n_release += 1
            return
        self.ids = np.flatnonzero(act)
        self.released = False
        s = self.s = self._system(x, v, w)
        s.J[:] = 0.0
        n = len(self.ids)
        rows = np.full(n, -1, np.int64)  # each new sphere's row in the old system
        if not was_released:
            pos = np.full(len(act), -1, np.int64)
            pos[old_ids] = np.arange(len(old_ids))
            rows = pos[self.ids]
            keep = act[old_ids]
            new_index = np.full(len(old_ids), -1, np.int64)
            new_index[keep] = np.flatnonzero(rows >= 0)
            s.pairs = C3.rebuild3(s.spheres, C3.subset_pairs(old.pairs, keep, new_index, n),
                                  s.box)
            k = rows >= 0
            s.f[:], s.tq[:], s.fb[:], s.ttouch[:] = 0.0, 0.0, 0.0, 0
            s.f[k], s.tq[k] = old.f[rows[k]], old.tq[rows[k]]
            s.fb[k], s.ttouch[k] = old.fb[rows[k]], old.ttouch[rows[k]]
            s.fwall[:] = old.fwall
            s.n_pair_contacts = old.n_pair_contacts
            self.surf = C3.subset_surface(self.surf, rows, n)
        else:  # the sand comes back: the face's forces on it (none, as it touches nothing yet)
            self.t_released = math.nan
            self.surf = C3.subset_surface(self.surf, rows, n)
            self.surf = C3.regrid(self.surf, self.fe.x)
            self.x_grid[:] = self.fe.x
            C3.surface_forces3(s.spheres, s.law_w, self.mu, self.surf, self.fe.x, self.fe.v, 0.0)

    def _surface_z(self) -> tuple[float, float]:
        top = self.model.mesh.top
        return float(self.fe.x[top, 2].max()), float(max(0.0, self.fe.v[top, 2].max()))

    def _plan_radius(self, x) -> np.ndarray:
        if self.model.mesh.shape == "circular":
            return np.hypot(x[:, 0], x[:, 1])
        return np.maximum(np.abs(x[:, 0]), np.abs(x[:, 1]))

    # ------------------------------------------------------------------ checks and samples
    def check(self) -> None:
        x, v, _ = self.spheres_now()
        bad = ~np.isfinite(x).all(axis=1) | ~np.isfinite(v).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise BlowUpError(f"sphere {i} has a non-finite state at t = {self.t:.6g} s")
        if self.released:
            return
        s = self.s
        self.q, i, j = s.max_overlap()
        i = int(self.ids[i]) if i >= 0 else i
        geo = self.surf.geo
        hit = self.surf.face >= 0
        if hit.any():
            qs = geo[hit, 3] / s.r[hit]
            if qs.max() > self.q:
                self.q, i, j = (float(qs.max()), int(self.ids[np.flatnonzero(hit)[np.argmax(qs)]]),
                                -1)
        if self.q > MAX_OVERLAP:
            what = "the plate" if j < 0 else f"sphere {int(self.ids[j])}"
            raise BlowUpError(f"sphere {i} overlaps {what} by {self.q:.2f} radii at t = "
                              f"{self.t:.6g} s: the contact is too soft for this impact (a "
                              "smaller run.dt_fraction, or a stiffer sand.stiffness)")

    def _rings(self) -> np.ndarray:
        if self.released:
            return np.zeros(N_RINGS)
        s = self.s
        return ring_pressure(s.x, self.surf.fs[:, 2], (0.0, 0.0), self.ring_edges,
                             self.ring_area)

    def sand_momentum(self) -> np.ndarray:
        """The sand's momentum and the mirror planes' impulse (the model's)."""
        P = self.J_free.sum(axis=0)
        free = np.ones(len(self.R), bool)
        if not self.released:
            free[self.ids] = False
            P = P + self.s.momentum() + self.s.J.sum(axis=0)
        return P + (self.M[free, None] * self.V[free]).sum(axis=0)

    def momentum_error(self) -> float:
        fe = self.fe
        P = (self.sand_momentum() + S3.momentum(fe) - fe.acc[S3.A_J:S3.A_J + 3]
             + self.J_node.sum(axis=0) + self.J_lag.sum(axis=0))
        return float(np.abs(P - self.P0).max() / self.scale)

    def _free_overlaps(self) -> int:
        """Pairs of free spheres that overlap now (their collisions are not resolved)."""
        from scipy.spatial import cKDTree

        free = np.ones(len(self.R), bool)
        if not self.released:
            free[self.ids] = False
        if free.sum() < 2:
            return 0
        x = self.X[free] + (self.fe.t - self.t_free) * self.V[free]
        r = self.R[free]
        pairs = cKDTree(x).query_pairs(2.0 * float(r.max()), output_type="ndarray")
        if len(pairs) == 0:
            return 0
        d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
        return int(np.count_nonzero(d < r[pairs[:, 0]] + r[pairs[:, 1]]))

    def sample(self) -> dict:
        fe, k, A = self.fe, self.k, self.A
        err = self.momentum_error()
        self.max_err = max(self.max_err, err)
        self.free_overlaps = max(self.free_overlaps, self._free_overlaps())
        I_sand = -k * (float(fe.acc[S3.A_JE + 2]) + float(self.J_node[:, 2].sum())
                       + float(self.J_lag[:, 2].sum()))
        F = 0.0 if self.released else -k * float(self.surf.out[C3.OUT_F + 2])
        J = k * float(fe.acc[S3.A_J + 2])
        w = fe.x0[:, 2] - fe.x[:, 2]
        mesh = self.model.mesh
        _, v, om = self.spheres_now()
        inertia = 0.4 * self.M * self.R**2
        e_kin = 0.5 * float(np.sum(self.M * np.einsum("ij,ij->i", v, v))
                            + np.sum(inertia * np.einsum("ij,ij->i", om, om)))
        en = S3.energies(fe)
        row = {"t": fe.t, "F_target": F, "I_target": I_sand, "p_f_inst": F / A,
               "I_f": I_sand / A, "I_t": J / A, "I_supports": J, "eps_c": 0.0,
               "momentum_error": err, "w_max_plate": float(w[mesh.bottom].max()),
               "momentum_structure": -k * float(S3.momentum(fe)[2]) / A,
               "disc_kinetic": k * e_kin / A,
               "n_target_contacts": self.n_surface_contacts,
               "n_pair_contacts": 0 if self.released else int(self.s.n_pair_contacts),
               "n_spheres_stepped": self.n_stepped,
               "max_overlap_over_r": self.q, "sand_released": float(self.released)}
        for name, n in self.probes.items():
            row[name] = float(w[n])
        if self.target.sandwich:
            row["core_crush_mid"] = row["w_front"] - row["w_mid"]
            row["eps_c"] = row["core_crush_mid"] / self.target.core_thickness
        for c, col in _COLS.items():
            row[col] = en[c] * k / A
        self.footprint.append(self._rings())
        return row

    def finished(self) -> bool:
        return False

    def frame(self) -> Frame:
        fe, mesh = self.fe, self.model.mesh
        x, v, _ = self.spheres_now()
        eq = fe.eps_p_eq.reshape(-1, 8).mean(axis=1)
        cell = {"eps_p": eq, "sigma_33": fe.sig.reshape(-1, 8, 6).mean(axis=1)[:, 2]}
        fr = Frame(t=fe.t, disc_x=x, disc_v=v, disc_r=self.R.copy(),
                   nodes=fe.x.copy(), node_v=fe.v.copy(), hexes=mesh.hexes.copy(),
                   cell_data=cell, reference=mesh.x,
                   cell_material=np.asarray(mesh.mat, dtype=np.int32))
        pic = section_frame(self.model, fe.x, {"eps_p": eq}, fe.t)
        near = np.abs(x[:, 1]) < 2.0 * self.R  # the spheres at the section x_2 = 0
        pic.disc_x, pic.disc_v, pic.disc_r = x[near], v[near], self.R[near]
        fr.picture = pic
        return fr

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        st = self.s.state(prefix="s_")
        st.update({f"fe_{k}": a for k, a in S3.checkpoint_arrays(self.fe).items()})
        st.update({f"surf_{k}": a for k, a in zip(self.surf._fields, self.surf)})
        st.update(J_node=self.J_node.copy(), J_lag=self.J_lag.copy(), f_prev=self.f_prev.copy(),
                  X=self.X.copy(), V=self.V.copy(), W=self.W.copy(), ids=self.ids.copy(),
                  J_free=self.J_free.copy(), x_grid=self.x_grid.copy(),
                  footprint=np.array(self.footprint).reshape(-1, N_RINGS),
                  scalars=np.array([self.fe.t, self.fe.n_steps, self.n_fe, self.max_err, self.q,
                                    float(self.released), self.t_released, self.n_release,
                                    self.dt, self.sub, self.lim_min, self.t_free, self.n_dem,
                                    self.sphere_steps, self.n_rebuilds, self.n_regroup,
                                    self.free_overlaps]))
        return st

    def restore(self, st: dict) -> None:
        self.X, self.V, self.W = (np.array(st[k]) for k in ("X", "V", "W"))
        self.ids = np.array(st["ids"])
        self.s = SphereSystem(x=np.array(st["s_spheres_x"]), v=np.array(st["s_spheres_v"]),
                              r=np.array(st["s_spheres_r"]), m=np.array(st["s_spheres_m"]),
                              model=self.cm, dt=self.dt, planes=[], mirror_x=self.s.mirror_x,
                              mirror_y=self.s.mirror_y, skin=self.skin)
        self.s.restore(st, prefix="s_")
        S3.restore_arrays(self.fe, {k[3:]: v for k, v in st.items() if k.startswith("fe_")})
        self.surf = C3.Surface3(*(np.array(st[f"surf_{k}"]) for k in C3.Surface3._fields))
        self.J_node = np.array(st["J_node"])
        self.J_lag, self.f_prev = np.array(st["J_lag"]), np.array(st["f_prev"])
        self.J_free, self.x_grid = np.array(st["J_free"]), np.array(st["x_grid"])
        self.footprint = list(np.asarray(st["footprint"]))
        sc = np.asarray(st["scalars"])
        self.fe.t, self.fe.n_steps, self.n_fe = float(sc[0]), int(sc[1]), int(sc[2])
        self.max_err, self.q, self.released = float(sc[3]), float(sc[4]), bool(sc[5])
        self.t_released, self.n_release = float(sc[6]), int(sc[7])
        self.dt, self.sub, self.lim_min = float(sc[8]), int(sc[9]), float(sc[10])
        self.t_free, self.n_dem, self.sphere_steps = float(sc[11]), int(sc[12]), int(sc[13])
        self.n_rebuilds, self.n_regroup, self.free_overlaps = int(sc[14]), int(sc[15]), int(sc[16])
        self.Dt = self.sub * self.dt
        self.s.dt = self.dt

    def info(self) -> dict:
        sand, mesh = self.spec.sand, self.model.mesh
        n = len(self.R)
        rebuilds = self.n_rebuilds + (0 if self.released else self.s.n_rebuilds)
        return dict(
            engine="dem3d-fe3d", scenario="coupled3d", dimension=3, symmetry=self.sym,
            n_particles=n, n_particles_full_slug=int(round(self.k * n)),
            n_elements=int(mesh.n_elements), n_nodes=int(mesh.n_nodes),
            n_surface_faces=int(len(self.quads)), n_steps=int(self.n_dem), n_fe_steps=self.n_fe,
            sphere_steps=int(self.sphere_steps),
            sphere_steps_fraction=float(self.sphere_steps / max(1, self.n_dem * n)),
            sand_regroups=self.n_regroup, free_sphere_overlaps_max=self.free_overlaps,
            dt=self.dt, dt_fe=self.Dt, dt_fe_stable=self.lim, dt_fe_stable_min_seen=self.lim_min,
            substeps=self.sub, t_e=self.t_e,
            contact_law=sand.contact_law, momentum_balance_error=self.max_err,
            rho_bar_achieved=self.slug.rho_bar, eps_s=sand.eps_s, rho_c=sand.rho_max,
            footprint_area=self.A, I0_spheres=float(-self.k * self.P0[2] / self.A),
            n_rebuilds=rebuilds, threads=self.threads,
            sand_released_t=None if math.isnan(self.t_released) else self.t_released,
            sand_releases=self.n_release, plate_area=self.target.plan_area,
            plan_size=float(self.target.plan_size or self.target.default_plan_size()))


def _finish(cols: dict, time_unit: float) -> dict:
    """p_f = ΔI_f/Δt and p_t = ΔI_t/Δt over each sample interval, t̄."""
    h = {k: np.asarray(v, dtype=np.int64 if k.startswith("n_") else float)
         for k, v in cols.items()}
    t = h["t"]
    for p, i in (("p_f", "I_f"), ("p_t", "I_t")):
        h[p] = np.zeros_like(t)
        if t.size > 1:
            h[p][1:] = np.diff(h[i]) / np.diff(t)
    h["t_bar"] = t / time_unit
    return h


def run_coupled3d(spec: Spec, progress: Progress = None, out=None, frame_sink=None,
                  resume: dict | None = None) -> SimResult:
    """The 3D slug on the 3D plate of ``spec`` (module docstring), through the shared time loop
    (:func:`sandslug.driver.run_spec_stepper`)."""
    from ..driver import run_spec_stepper

    wall0 = time.perf_counter()
    st = Coupled3DStepper(spec)
    t_end = end_time(spec, "sand")
    try:
        res = run_spec_stepper(st, spec, t_end, spec.run.sample_interval(t_end, st.Dt), progress,
                               out, frame_sink, resume)
    except (BlowUpError, Interrupted) as err:  # what it produced, with its derived columns
        if getattr(err, "history", None):
            err.history = _finish(err.history, spec.sand.time_unit)
        raise
    res.history = _finish(res.history, spec.sand.time_unit)
    res.fields["p_footprint"] = footprint_field(st.ring_edges, st.footprint, "the plate")
    r, w = deflection_profile(st.model, st.fe.x0, st.fe.x)
    h = res.history
    res.info.update(
        t_end=float(t_end), stopped_early=res.stopped_early,
        I_t_final_total=float(h["I_supports"][-1]), I_sand_total=float(h["I_target"][-1]),
        slug_momentum_total=float(-st.k * st.P0[2]),
        w_profile_r=[float(v) for v in r], w_profile_w=[float(v) for v in w],
        frequency_plate_theory=st.target.frequency(),
        max_overlap_over_D=float(np.max(h["max_overlap_over_r"])) / 2.0,
        wall_time_s=time.perf_counter() - wall0)
    if out is not None:
        write_profile(out, r, w, f"{spec.name}: {st.target.label()}")
    return res
