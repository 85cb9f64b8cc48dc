"""The clamped (or simply supported) beam of finite span: monolithic or sandwich (issue 14).

Plane strain (unit depth in x_3). The beam's back (distal) face is at x_2 = 0 and its front
(struck) face on top; the slug, of width W = ``sand.width``, travels in −x_2, centred at
``sand.offset`` from mid-span, its front ``sand.standoff`` above the front face at t = 0. The
coordinates are the slug's: x_1 = 0 at its left edge, so the supports are at
x_1 = −(span − W)/2 − offset and span − (span − W)/2 − offset. Nothing lies under the beam: it
is held at its two end faces only. The slug flies free (no lateral walls, ``confine = false``):
it spreads over the beam and the discs that miss it fly on past it; ``confine = true`` puts
frictionless walls at the slug's edges (the plates' column, for the rigid-target limit).

* **Monolithic**: ``face_thickness`` only (one steel layer).
* **Sandwich**: back face ``back_face_thickness`` (default: ``face_thickness``), the foam core
  ``core_thickness`` (its ρ_c, σ_c by ``core_density``/``core_strength`` or a library
  ``core_material``; the law of Eqs 3.7–3.12), the front face ``face_thickness``.
* **Faces**: elastic steel, or J2 plasticity with linear hardening where ``face_yield`` is given
  (``face_hardening_modulus``; Cowper–Symonds with ``face_cs_D`` and ``face_cs_q``),
  :mod:`sandslug.fe.constitutive.j2`.
* **Supports** (per-dof masks, :class:`sandslug.fe.supports.Supports`): ``"clamped"`` holds u_1 and
  u_2 of every node of both end faces; ``"simple"`` holds u_2 of every node of the end faces and
  u_1 of the node at the beam's mid-thickness there (a pin on the neutral axis of a symmetric
  section: the end section rotates freely and the ends do not draw in — Jones' axially
  restrained simple support). The reactions of the held dofs are the momentum into the
  supports: I_t.
* **Elements**: the SRI quadrilateral (``element = "quad"``, :mod:`sandslug.fe.quad`), which
  bends without locking; ``"cst"`` (the plates' crossed triangles) is kept for comparison.

``run.load = "impulse"``: no sand; the beam (or, ``impulse_on = "front_face"``, its front face) is
given the uniform velocity ``initial_velocity`` (m/s, in the slug's direction −x_2) at t = 0 and
runs for ``run.t_end`` seconds (default: 3 of its elastic fundamental periods beyond the plastic
response time).
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import field_validator, model_validator

from .. import params as P
from ..errors import SandslugError
from ..fe import materials as M
from ..fe import solver as S
from ..fe.mesh import Layer, structured_mesh
from ..fe.supports import Supports
from ..lumped import beams as B
from .base import Scales, at_least_one, fill_from_library, finite, non_negative, positive
from .core import FoamCore
from .structure import CORE, STEEL, StructureTarget

FOAM = 1  # material id of the core
# the early end (:class:`Settled`): the one-period means of w_mid over the last SETTLE_PERIODS
# periods of f_1 lie within SETTLE_BAND of their mean, and the plastic (and viscous) work rose by
# at most PLASTIC_STOPPED of itself over them
SETTLE_PERIODS = 4
SETTLE_BAND = 0.002
PLASTIC_STOPPED = 0.001
LATE = 0.5  # the ringing is read from t_min + LATE (t - t_min) on (the latter half)
FACE_ASPECT = 5.0  # the default element length / face row thickness (SRI quads bend exactly)
MIN_COLUMNS = 40  # at least this many elements along the span


class BeamTarget(FoamCore, StructureTarget):
    """``kind = "beam"``: a beam of ``span`` on two supports (module docstring)."""

    kind: Literal["beam"] = "beam"
    has_regimes: ClassVar[bool] = False  # held at its ends: Fig. 5's regimes do not apply
    attachment: Literal["supported"] = "supported"  # held at its ends, not on a foundation
    span: float = 0.2  # ℓ = 2L, m
    support: Literal["clamped", "simple"] = "clamped"
    face_thickness: float = 5e-3  # h (the front face, or the monolithic beam), m
    back_face_thickness: Optional[float] = None  # m; None: = face_thickness (sandwich)
    core_thickness: Optional[float] = None  # c, m; None: monolithic
    # the core (a sandwich): its density, strength, library name and law, FoamCore
    # the faces' metal plasticity (None: elastic)
    face_yield: Optional[float] = None  # σ_y, Pa
    face_hardening_modulus: float = 0.0  # H, Pa
    face_cs_D: float = 0.0  # Cowper–Symonds D, 1/s (0: rate independent)
    face_cs_q: float = 0.0  # Cowper–Symonds q
    # the impulse load (run.load = "impulse")
    initial_velocity: Optional[float] = None  # V_0, m/s, in −x_2
    impulse_on: Literal["beam", "front_face"] = "beam"
    confine: bool = False  # lateral walls at the slug's edges (disc_lateral)
    # mesh
    element: Literal["quad", "cst"] = "quad"
    face_layers: Optional[int] = None  # rows through each face; None: 6 monolithic, 4 sandwich
    core_layers: int = 20

    @field_validator("span", "face_thickness", "back_face_thickness", "core_thickness",
                     "face_yield")
    @classmethod
    def _pos_beam(cls, v):
        return positive(v)

    @field_validator("face_hardening_modulus", "face_cs_D", "face_cs_q")
    @classmethod
    def _nonneg_beam(cls, v):
        return non_negative(v)

    @field_validator("initial_velocity")
    @classmethod
    def _v(cls, v):
        return finite(v, "m/s")

    @field_validator("face_layers", "core_layers")
    @classmethod
    def _layers(cls, v):
        return None if v is None else at_least_one(v)

    @model_validator(mode="after")
    def _consistent(self):
        fill_from_library(self)  # a core_material fills what is not given
        core_keys = [k for k in ("core_density", "core_strength", "core_material",
                                 "back_face_thickness") if getattr(self, k) is not None]
        if self.core_thickness is None and core_keys:
            raise ValueError(f"{', '.join(core_keys)} given for a monolithic beam: give "
                             "core_thickness too (a sandwich), or leave them out")
        if self.core_thickness is not None:
            missing = [k for k in ("core_density", "core_strength") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"a sandwich beam needs core_density and core_strength (or a "
                                 f"core_material); missing {', '.join(missing)}")
        if self.impulse_on == "front_face" and self.core_thickness is None:
            raise ValueError("impulse_on = 'front_face' needs a sandwich (core_thickness)")
        if self.face_yield is not None and self.face_hardening_modulus >= self.modulus:
            raise ValueError(f"face_hardening_modulus = {self.face_hardening_modulus!r} must be "
                             f"< modulus = {self.modulus!r}")
        return self

    # --- geometry -----------------------------------------------------------------------
    @property
    def sandwich(self) -> bool:
        return self.core_thickness is not None

    @property
    def back_face(self) -> float:
        return self.back_face_thickness if self.back_face_thickness is not None else self.face_thickness

    @property
    def thickness(self) -> float:
        """The beam's whole depth (m)."""
        if not self.sandwich:
            return self.face_thickness
        return self.back_face + self.core_thickness + self.face_thickness

    def layers(self, sand) -> list[Layer]:
        """From x_2 = 0 up: the back face, the core, the front face (or the one steel layer)."""
        if not self.sandwich:
            return [Layer(self.face_thickness, self.face_rows, STEEL, "beam")]
        return [Layer(self.back_face, self.face_rows, STEEL, "back_face"),
                Layer(self.core_thickness, self.core_layers, FOAM, CORE),
                Layer(self.face_thickness, self.face_rows, STEEL, "front_face")]

    @property
    def face_rows(self) -> int:
        """Rows through a face: ``face_layers``, or 6 for a monolithic beam (the SRI quad's own
        bending stores 0.35 of the exact energy in its element, so n rows ring 0.33/n² low:
        −0.9 % at 6, docs/theory/fe.md) and 4 for a sandwich's faces, which bend the beam by
        their membrane forces."""
        if self.face_layers is not None:
            return self.face_layers
        return 4 if self.sandwich else 6

    def default_lateral_size(self, sand) -> float:
        """FACE_ASPECT × the thinnest face row (SRI quads are exact in bending however long),
        at most span/MIN_COLUMNS; the CST (which locks) gets square face elements."""
        row = min(ly.thickness / ly.rows for ly in self.layers(sand) if ly.material == STEEL)
        aspect = FACE_ASPECT if self.element == "quad" else 1.0
        return min(self.span / MIN_COLUMNS, aspect * row)

    def build_model(self, sand, attachment: str | None = None,
                    lateral_size: float | None = None):
        ls = lateral_size if lateral_size is not None else (
            self.lateral_size if self.lateral_size is not None else self.default_lateral_size(sand))
        mesh = structured_mesh(self.span, self.layers(sand), ls, element=self.element)
        mesh.x[:, 0] -= self.slug_left(sand)  # the slug's frame: x_1 = 0 at its left edge
        return S.FEModel(mesh, self.materials(sand), self.supports(mesh))

    def slug_left(self, sand) -> float:
        """x_1 of the slug's left edge from the left support (m)."""
        return 0.5 * (self.span - sand.width) + (sand.offset or 0.0)

    def supports(self, mesh, attachment: str | None = None) -> Supports:
        """Clamped: u_1, u_2 of both end faces held; simple: u_2 of the end faces, u_1 at their
        mid-thickness node (module docstring)."""
        s = Supports.free(mesh.n_nodes)
        s.attachment = self.support
        ends = np.concatenate([mesh.left_nodes, mesh.right_nodes])
        if self.support == "clamped":
            s.hold(ends, (0, 1))
        else:
            s.hold(ends, 1)
            for side in (mesh.left_nodes, mesh.right_nodes):
                y = mesh.x[side, 1]
                s.hold([side[int(np.argmin(np.abs(y - 0.5 * mesh.height)))]], 0)
        return s

    def materials(self, sand) -> list[M.Material]:
        """The faces' steel (elastic, or J2 with ``face_yield``) and the core's foam."""
        if self.face_yield is None:
            steel = M.elastic(self.density, self.modulus, self.poisson)
        else:
            steel = M.j2(self.density, self.modulus, self.poisson, self.face_yield,
                         self.face_hardening_modulus, self.face_cs_D, self.face_cs_q)
        if not self.sandwich:
            return [steel]
        foam = M.foam(density=self.core_density, modulus=self.core_modulus,
                      poisson=self.core_poisson, sigma_c=self.core_strength, eps_D=self.eps_D,
                      E_t=self.hardening_modulus_value(), eta=self.core_viscosity_for(sand),
                      hardening=self.hardening_law, compaction=self.core_compaction)
        return [steel, foam]

    def load_speed(self, sand) -> float:
        """The speed that loads the core: the slug's v_0, or |V_0| of an impulse."""
        if self.initial_velocity is not None:
            return abs(self.initial_velocity)
        return sand.velocity

    def core_viscosity_for(self, sand) -> float:
        """η: given, or ρ_c v l/ε_D with the shock width l = c/10 (Eq. 3.12)."""
        if self.core_viscosity is not None:
            return self.core_viscosity
        return (self.core_density * self.load_speed(sand) * P.SHOCK_WIDTH_FRACTION
                * self.core_thickness / self.eps_D)

    def core_elements(self, mesh):
        """The core's rows of the per-point arrays (a quad's four Gauss points each)."""
        return np.flatnonzero(mesh.point_mat == FOAM) if self.sandwich else None

    # --- the slug over the beam -----------------------------------------------------------
    def loaded_width(self, sand, mesh) -> float:
        """The width pressures and I_t are per: the slug's W (I_t/I_0: the fraction of the
        slug's momentum the supports received)."""
        return sand.width

    def slug_origin(self, sand, mesh) -> tuple[float, float]:
        """(x_1 of the slug's left edge, x_2 of its front) at t = 0: the mesh is in the slug's
        frame (:meth:`build_model`), the front ``sand.standoff`` above the beam."""
        return 0.0, mesh.height + (sand.standoff or 0.0)

    def disc_lateral(self, sand) -> str:
        """``confine = false`` (default): no lateral walls — the slug flies free, as in the
        experiments, spreads over the beam and the discs that miss it (or slide off its ends)
        fly on past it. ``confine = true``: frictionless walls at the slug's edges (x_1 = 0, W),
        infinite in x_2, so over the beam they hold a column as the plates' walls do (the
        rigid-target limit of a stiff beam)."""
        return "walls" if self.confine else "open"

    def span_range(self, mesh) -> tuple[float, float] | None:
        """The beam's x_1 range (support to support) in the slug's frame."""
        return float(mesh.x[:, 0].min()), float(mesh.x[:, 0].max())

    def impulse_nodes(self, mesh) -> np.ndarray:
        """The nodes an impulse sets moving: all, or the front face's (with its interface)."""
        if self.impulse_on == "beam":
            return np.arange(mesh.n_nodes)
        y_face = self.back_face + self.core_thickness
        return np.flatnonzero(mesh.x[:, 1] >= y_face * (1.0 - 1e-12))

    def probes(self, mesh) -> dict:
        """Mid-span deflections (positive away from the slug, −Δx_2): ``w_mid`` of the back face
        (the node on x_2 = 0 nearest mid-span), ``w_front`` of the front face."""
        mid = 0.5 * (mesh.x[:, 0].min() + mesh.x[:, 0].max())
        bot = mesh.bottom_nodes[int(np.argmin(np.abs(mesh.x[mesh.bottom_nodes, 0] - mid)))]
        top = mesh.top_nodes[int(np.argmin(np.abs(mesh.x[mesh.top_nodes, 0] - mid)))]
        return {"w_mid": int(bot), "w_front": int(top)}

    def probe_values(self, mesh, x: np.ndarray) -> dict:
        """``w_mid``, ``w_front`` (:meth:`probes`) and, for a sandwich, ``core_crush_mid`` =
        w_front − w_mid."""
        out = super().probe_values(mesh, x)
        if self.sandwich:
            out["core_crush_mid"] = out["w_front"] - out["w_mid"]
        return out

    def core_compression(self, mesh, x: np.ndarray) -> float:
        """ε_c of a sandwich: the core's crush at mid-span over its thickness,
        (w_front − w_mid)/c (:meth:`probe_values`); 0 for a monolithic beam."""
        if not self.sandwich:
            return 0.0
        return self.probe_values(mesh, x)["core_crush_mid"] / self.core_thickness

    # --- scales, answers, checks, times ---------------------------------------------------
    def areal_mass(self, sand) -> float:
        """ρ h (+ ρ_c c + ρ h_b for a sandwich), kg/m²."""
        m = self.density * self.face_thickness
        if self.sandwich:
            m += self.core_density * self.core_thickness + self.density * self.back_face
        return m

    def stroke(self, sand, eps_c: float) -> float | None:
        return eps_c * self.core_thickness if self.sandwich else None

    def scales(self, sand) -> Scales:
        """The slug's (p_0, I_0, H/v_0); for an impulse, I_0 = the beam's initial momentum per
        unit area of span, the time unit its elastic period T_1 and p_0 = I_0/T_1."""
        eps_D = self.eps_D if self.sandwich else None
        if self.initial_velocity is not None:
            I0 = self.impulse_mass() * abs(self.initial_velocity)
            T1 = 1.0 / self.frequency()
            return Scales(I0 / T1, I0, T1, eps_D)
        return Scales(sand.p0, sand.I0, sand.time_unit, eps_D)

    def impulse_velocity(self) -> float | None:
        """``initial_velocity`` (m/s, in −x_2)."""
        return self.initial_velocity

    def impulse_mass(self) -> float:
        """Mass per unit area that the impulse sets moving (kg/m²)."""
        if self.impulse_on == "front_face":
            return self.density * self.face_thickness
        return self.areal_mass(None)

    def frequency(self) -> float:
        """The fundamental frequency f_1 (Hz): Euler–Bernoulli's (β_1ℓ)²/(2πℓ²) √(E'I/m)
        (:func:`sandslug.lumped.beams.beam_eigenvalue`); a sandwich: its faces' bending stiffness
        about the centroid, the mass of all of it, and the core's shear flexibility (an estimate
        for the end time, not a validation)."""
        bl = B.beam_eigenvalue(1, self.support)
        m = self.areal_mass(None)
        f_b = bl * bl / (2.0 * math.pi * self.span ** 2) * math.sqrt(self.bending_stiffness() / m)
        if not self.sandwich:
            return f_b
        # the core's shear: a shear beam of stiffness S = G_c d²/c rings at f_s = √(S/m)/(2ℓ);
        # both flexibilities together (Dunkerley), 1/f² = 1/f_b² + 1/f_s² (Allen, Analysis and
        # Design of Structural Sandwich Panels, 1969, ch. 2: deflection = bending + shear)
        G_c = self.core_modulus / (2.0 * (1.0 + self.core_poisson))
        d = self.core_thickness + 0.5 * (self.face_thickness + self.back_face)
        f_s = math.sqrt(G_c * d * d / self.core_thickness / m) / (2.0 * self.span)
        return 1.0 / math.sqrt(1.0 / f_b ** 2 + 1.0 / f_s ** 2)

    def bending_stiffness(self) -> float:
        """E' I per unit depth (N m): E' = E/(1 − ν²); a sandwich's faces about its centroid."""
        Ep = self.modulus / (1.0 - self.poisson ** 2)
        if not self.sandwich:
            return Ep * self.face_thickness ** 3 / 12.0
        hf, hb, c = self.face_thickness, self.back_face, self.core_thickness
        yb, yf = 0.5 * hb, hb + c + 0.5 * hf
        yc = (hb * yb + hf * yf) / (hb + hf)
        return Ep * (hf ** 3 / 12 + hf * (yf - yc) ** 2 + hb ** 3 / 12 + hb * (yb - yc) ** 2)

    def fundamental_period(self, sand, transit: float) -> float:
        return max(4.0 * transit, 1.0 / self.frequency())

    def response_time(self, sand, load: str) -> float:
        """The rigid-plastic response time (s) of the faces' yield σ_0 = 2σ_y/√3 under the load's
        impulse: a monolithic beam, Jones' bending and stretching estimate (``T_jones`` of
        :func:`sandslug.lumped.beams.impulsive_beam`) at V_0 = the impulse over the beam's mass;
        a sandwich, stage II then III of :func:`~sandslug.lumped.beams.sandwich_beam`. 0 for an
        elastic beam."""
        if self.face_yield is None:
            return 0.0
        I = self.impulse_per_area(sand, load)
        if I <= 0.0:
            return 0.0
        s0 = B.plane_strain_flow_stress(self.face_yield)
        L = 0.5 * self.span
        if not self.sandwich:
            V0 = I / self.areal_mass(None)
            return B.impulsive_beam(self.density, V0, L, self.face_thickness, s0,
                                    self.support).T_jones
        sw = B.sandwich_beam(I, L, self.face_thickness, self.core_thickness, self.density, s0,
                             self.core_density, self.core_strength, self.eps_D, self.back_face,
                             self.support)
        return sw.stage2.T_II + sw.T_III

    def impulse_per_area(self, sand, load: str) -> float:
        """The load's momentum per unit area of span (Pa s): the impulse's m V_0, or the slug's
        I_0 W spread over the span."""
        if load == "impulse":
            return self.impulse_mass() * abs(self.initial_velocity or 0.0)
        return sand.I0 * sand.width / self.span

    def default_t_end(self, sand, load: str) -> float:
        """``impulse``: the plastic response time then 4 elastic periods (at least 6 periods);
        ``sand``: the slug's arrival ((H + stand-off)/v_0 × (1 + ε_s)), the response time, then
        4 elastic periods."""
        T1 = 1.0 / self.frequency()
        if load == "impulse":
            return max(6.0 * T1, 1.5 * self.response_time(sand, load) + 4.0 * T1)
        arrive = (sand.height * (1.0 + sand.eps_s) + (sand.standoff or 0.0)) / sand.velocity
        return arrive + 1.5 * self.response_time(sand, load) + 4.0 * T1

    def settle_rule(self, sand, load: str):
        """The beam's early end: a :class:`Settled` (a plastic beam; an elastic one rings for
        ever about 0, so it runs to its end: None)."""
        if self.face_yield is None:
            return None
        t_min = self.default_t_end(sand, load) - 4.0 / self.frequency()  # arrival + response
        return Settled(1.0 / self.frequency(), t_min)  # (default_t_end: t_min + 4 / f_1)

    def checks(self, sand) -> list[str]:
        """A slug wider than the span, or off it, is refused; a coarse core warned."""
        w = []
        off = sand.offset or 0.0
        if sand.width + 2.0 * abs(off) > self.span:
            raise SandslugError(f"sand.width = {sand.width:g} m with sand.offset = {off:g} m "
                                f"does not fit on the span {self.span:g} m: need "
                                "width + 2|offset| <= span", "sand.width")
        if self.sandwich:
            l_shock = (self.core_viscosity_for(sand) * self.eps_D
                       / (self.core_density * self.load_speed(sand)))
            h_el = self.core_thickness / self.core_layers
            if l_shock < 2.0 * h_el:
                w.append(f"the core's mesh (c/{self.core_layers} = {h_el:.3g} m) is too coarse "
                         f"for its shock width l = {l_shock:.3g} m (Eq. 3.12): use core_layers "
                         f">= {math.ceil(2.0 * self.core_thickness / l_shock)}")
        return w

    def label(self) -> str:
        what = "sandwich" if self.sandwich else "monolithic"
        return f"{self.support} {what} beam, span {self.span * 1e3:g} mm"


class Settled:
    """Whether a plastic beam's answer has settled (the plates' early end, for beams): after
    ``t_min`` (the slug's arrival and the rigid-plastic response time), the beam rings about its
    permanent deflection; over the last :data:`SETTLE_PERIODS` periods of that ringing (measured:
    upward crossings of ``w_mid`` through its mean over the latter half of the record since
    ``t_min``; a plastically stretched beam rings well above the elastic f_1), the mean of
    ``w_mid`` over each period lies within :data:`SETTLE_BAND` of their mean, and the plastic
    and viscous work rose by at most :data:`PLASTIC_STOPPED` of itself. Fed one history row at a
    time (:meth:`add`). ``period`` (1/f_1) is kept for the message."""

    def __init__(self, period: float, t_min: float):
        self.period, self.t_min = period, t_min
        self.t: list[float] = []
        self.w: list[float] = []
        self.work: list[float] = []

    def add(self, row: dict) -> None:
        self.t.append(row["t"])
        self.w.append(row.get("w_mid", 0.0))
        self.work.append(row.get("fe_plastic", 0.0) + row.get("fe_viscous", 0.0))

    def done(self) -> bool:
        t = self.t[-1] if self.t else 0.0
        if t <= self.t_min:
            return False
        ts, ws, work = np.asarray(self.t), np.asarray(self.w), np.asarray(self.work)
        late = ts >= self.t_min + LATE * (t - self.t_min)
        if late.sum() < 8 * SETTLE_PERIODS:
            return False
        tl, wl = ts[late], ws[late]
        y = wl - float(np.mean(wl))
        s = np.signbit(y)
        up = np.nonzero(s[:-1] & ~s[1:])[0]
        if len(up) < SETTLE_PERIODS + 1:
            return False
        means = []
        for i0, i1 in zip(up[-SETTLE_PERIODS - 1:-1], up[-SETTLE_PERIODS:]):
            seg = slice(i0, i1 + 1)
            means.append(float(np.trapezoid(wl[seg], tl[seg]) / (tl[i1] - tl[i0])))
        mean = float(np.mean(means))
        if mean <= 0.0 or max(means) - min(means) > SETTLE_BAND * abs(mean):
            return False
        w_then = float(np.interp(tl[up[-SETTLE_PERIODS - 1]], ts, work))
        return work[-1] > 0.0 and work[-1] - w_then <= PLASTIC_STOPPED * work[-1]
