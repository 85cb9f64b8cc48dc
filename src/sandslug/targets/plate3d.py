"""3D plates on hexahedra (issue 23): the clamped plate and the buffer plate on a foundation.

The plate lies in the x_1–x_2 plane, its back (distal) face at x_3 = 0, its front (struck) face
at x_3 = T; the load travels in −x_3. The mesh (:func:`sandslug.fe.mesh3d.plate_mesh`) is a
quarter (default), half or full model of the circular (radius R, an O-grid) or square (side a)
plate, in layers: one steel layer (monolithic) or back face / foam core / front face (sandwich).
The solver is :mod:`sandslug.fe.solver3d` (hexahedra with assumed-strain integration, hex.py).

* ``kind = "clamped-plate-3d"``: held at its edge, ``support = "clamped"`` (every dof of the rim's
  nodes) or ``"simple"`` (u_3 of the rim, the in-plane dofs of its mid-thickness nodes).
* ``kind = "buffer-plate-3d"``: the paper's buffer plate (face on a core) in 3D, on the rigid
  foundation x_3 = 0, ``attachment`` attached (u_3 = 0 there) or unattached (compression only);
  its rim free.

Faces: elastic steel, or J2 plasticity with linear hardening where ``face_yield`` is given
(``face_hardening_modulus``, Cowper–Symonds ``face_cs_D``, ``face_cs_q``); the core: the foam
over-stress law (its crush direction x_3) from ``core_density``/``core_strength`` or a library
``core_material``.

``run.load = "impulse"`` (:mod:`sandslug.scenarios.impulse3d`): the plate (or, ``impulse_on =
"front_face"``, its front face) starts with the uniform velocity ``initial_velocity`` (m/s, in
−x_3). Momenta, pressures and energies are per unit area of the plate's plan (πR² or a²), for
the whole plate (the quarter model's values × 4); summary.json adds the totals in N s.

``run.load = "sand"`` (:mod:`sandslug.scenarios.coupled3d`): a 3D slug of spheres
(``sand.dimension = 3``, a cylinder on the plate's axis, the same symmetry) strikes the front
face; pressures and momenta are then per unit area of the slug's footprint, as the 2D runs'.
``run.load = "pulse"`` is refused.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import field_validator, model_validator

from .. import params as P
from ..errors import SandslugError
from ..fe import materials as M
from ..fe import solver3d as S3
from ..fe.mesh import Layer
from ..fe.mesh3d import plate_mesh
from ..lumped import beams as B
from ..lumped import plates as LP
from .base import Scales, at_least_one, fill_from_library, finite, non_negative, positive
from .core import FoamCore
from .structure import STEEL, MeshEstimate, StructureTarget

FOAM = 1  # material id of the core
PLAN_PER_THICKNESS = 2.0  # default plan element size: this × the thinnest face row
MIN_PLAN_DIVISIONS = 12  # at least R/this (or a/2/this)
# periods of a ringing plate after the sand's load (default_t_end): 10 for I_t^avg (§3.3) after
# the load's tail (docs/validation_3d.md §6: spheres falling back on the ringing plate end it
# 3.4 periods after the impact with 1,389 spheres of 1.2 mm, 5.4 with clamped-circular-3d's)
RING_PERIODS = 16


# a hexahedron-step's cost in CST-steps for the run's estimate (benchmarks/fe3d.py after the
# SIMD block loop: 1.2-1.5 us a hex-step one thread; benchmarks/fe.py: 0.08 us a CST-step;
# loaded machine, 2026-12-22)
HEX_COST = 15.0


class Plate3D(FoamCore, StructureTarget):
    """What the 3D plate kinds share (module docstring)."""

    dimension: ClassVar[int] = 3
    has_regimes: ClassVar[bool] = False
    shape: Literal["circular", "square"] = "circular"
    radius: float = 0.1  # R (circular), m
    side: float = 0.2  # a (square), m
    symmetry: Literal["quarter", "half", "full"] = "quarter"
    face_thickness: float = 5e-3  # h (front face, or the monolithic plate), m
    back_face_thickness: Optional[float] = None  # m; None: = face_thickness
    core_thickness: Optional[float] = None  # c, m; None: monolithic
    face_yield: Optional[float] = None  # σ_y, Pa; None: elastic faces
    face_hardening_modulus: float = 0.0  # H, Pa
    face_cs_D: float = 0.0
    face_cs_q: float = 0.0
    initial_velocity: Optional[float] = None  # V_0, m/s, in −x_3
    impulse_on: Literal["plate", "front_face"] = "plate"
    face_layers: Optional[int] = None  # hexes through each face; None: 4 monolithic, 2 sandwich
    core_layers: int = 10
    plan_size: Optional[float] = None  # in-plane element size, m; None: default_plan_size

    @field_validator("radius", "side", "face_thickness", "back_face_thickness", "core_thickness",
                     "face_yield", "plan_size")
    @classmethod
    def _pos3(cls, v):
        return positive(v)

    @field_validator("face_hardening_modulus", "face_cs_D", "face_cs_q")
    @classmethod
    def _nonneg3(cls, v):
        return non_negative(v)

    @field_validator("initial_velocity")
    @classmethod
    def _v3(cls, v):
        return finite(v, "m/s")

    @field_validator("face_layers", "core_layers")
    @classmethod
    def _layers3(cls, v):
        return None if v is None else at_least_one(v)

    @model_validator(mode="after")
    def _consistent3(self):
        fill_from_library(self)
        if self.core_thickness is not None:
            missing = [k for k in ("core_density", "core_strength") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"a sandwich plate needs core_density and core_strength (or a "
                                 f"core_material); missing {', '.join(missing)}")
        elif any(getattr(self, k) is not None for k in ("core_density", "core_material")):
            raise ValueError("core_density/core_material given for a monolithic plate: give "
                             "core_thickness too (a sandwich), or leave them out")
        if self.impulse_on == "front_face" and self.core_thickness is None:
            raise ValueError("impulse_on = 'front_face' needs a sandwich (core_thickness)")
        if self.face_yield is not None and self.face_hardening_modulus >= self.modulus:
            raise ValueError(f"face_hardening_modulus = {self.face_hardening_modulus!r} must be "
                             f"< modulus = {self.modulus!r}")
        return self

    # --- geometry ---------------------------------------------------------------------------
    @property
    def sandwich(self) -> bool:
        return self.core_thickness is not None

    @property
    def back_face(self) -> float:
        b = self.back_face_thickness
        return b if b is not None else self.face_thickness

    @property
    def size(self) -> float:
        """R (circular) or a (square), m."""
        return self.radius if self.shape == "circular" else self.side

    @property
    def plan_area(self) -> float:
        """The whole plate's plan area (m²): πR² or a²."""
        return math.pi * self.radius ** 2 if self.shape == "circular" else self.side ** 2

    @property
    def thickness(self) -> float:
        if not self.sandwich:
            return self.face_thickness
        return self.back_face + self.core_thickness + self.face_thickness

    @property
    def face_rows(self) -> int:
        """Hexes through a face: ``face_layers``, or 4 (monolithic; docs/validation_3d.md: the
        frequency within 1 % of plate theory) or 2 (a sandwich's faces, which bend it by their
        membrane forces)."""
        if self.face_layers is not None:
            return self.face_layers
        return 2 if self.sandwich else 4

    def layers(self, sand=None) -> list[Layer]:
        if not self.sandwich:
            return [Layer(self.face_thickness, self.face_rows, STEEL)]
        return [Layer(self.back_face, self.face_rows, STEEL),
                Layer(self.core_thickness, self.core_layers, FOAM),
                Layer(self.face_thickness, self.face_rows, STEEL)]

    def default_plan_size(self) -> float:
        """PLAN_PER_THICKNESS × the thinnest face row (the assumed-strain hex bends without
        locking at that aspect), at most R/MIN_PLAN_DIVISIONS."""
        row = min(ly.thickness / ly.rows for ly in self.layers() if ly.material == STEEL)
        half = self.radius if self.shape == "circular" else 0.5 * self.side
        return min(half / MIN_PLAN_DIVISIONS, max(PLAN_PER_THICKNESS * row, self.thickness))

    def edge(self) -> str:
        return "free"

    def foundation(self, attachment: str | None) -> str | None:
        return None

    def build_model(self, sand=None, attachment: str | None = None,
                    lateral_size: float | None = None) -> S3.FE3Model:
        h = lateral_size or self.plan_size or self.default_plan_size()
        mesh = plate_mesh(self.shape, self.size, self.layers(), h, self.symmetry)
        sup = S3.plate_supports(mesh, self.edge(), self.foundation(attachment))
        return S3.FE3Model(mesh, self.materials(sand), sup)

    def mesh_estimate(self, sand=None) -> MeshEstimate:
        """Hexes ≈ (the model's plan area / plan_size²) × the rows through the thickness,
        without meshing (the butterfly mesh's count to within its corner blocks)."""
        h = self.plan_size or self.default_plan_size()
        share = {"full": 1.0, "half": 0.5, "quarter": 0.25}[self.symmetry]
        cells = max(1, int(round(share * self.plan_area / h**2)))
        lys = self.layers()
        rows = sum(ly.rows for ly in lys)
        mats = self.materials(sand)
        t = min(min(ly.thickness / ly.rows, h) / M.p_wave_speed(mats[ly.material].row)
                for ly in lys)
        key = "target.plan_size" if self.plan_size is not None else "the plate's thicknesses"
        return MeshEstimate(cells * rows, key, h, f"{cells:,} cells x {rows:,} rows", 0.5 * t,
                            HEX_COST)

    def supports(self, mesh, attachment: str | None = None):
        return S3.plate_supports(mesh, self.edge(), self.foundation(attachment))

    def materials(self, sand=None) -> list[M.Material]:
        if self.face_yield is None:
            steel = M.elastic(self.density, self.modulus, self.poisson)
        else:
            steel = M.j2(self.density, self.modulus, self.poisson, self.face_yield,
                         self.face_hardening_modulus, self.face_cs_D, self.face_cs_q)
        if not self.sandwich:
            return [steel]
        foam = M.foam(density=self.core_density, modulus=self.core_modulus,
                      poisson=self.core_poisson, sigma_c=self.core_strength, eps_D=self.eps_D,
                      E_t=self.hardening_modulus_value(), eta=self.core_viscosity_value(),
                      hardening=self.hardening_law, compaction=self.core_compaction)
        return [steel, foam]

    def core_viscosity_value(self) -> float:
        """η: given, or ρ_c |V_0| l/ε_D with the shock width l = c/10 (Eq. 3.12)."""
        if self.core_viscosity is not None:
            return self.core_viscosity
        v = abs(self.initial_velocity or 0.0) or 100.0
        return self.core_density * v * P.SHOCK_WIDTH_FRACTION * self.core_thickness / self.eps_D

    def core_elements(self, mesh):
        return np.flatnonzero(mesh.point_mat == FOAM) if self.sandwich else None

    def impulse_nodes(self, mesh) -> np.ndarray:
        if self.impulse_on == "plate":
            return np.arange(mesh.n_nodes)
        z_face = self.back_face + self.core_thickness
        return np.flatnonzero(mesh.x[:, 2] >= z_face * (1.0 - 1e-12))

    def probes(self, mesh) -> dict:
        """``w_mid``: the back face's node on the axis; ``w_front``: the front face's."""
        on_axis = np.flatnonzero(np.hypot(mesh.x[:, 0], mesh.x[:, 1]) < 1e-9 * mesh.size)
        z = mesh.x[on_axis, 2]
        return {"w_mid": int(on_axis[np.argmin(z)]), "w_front": int(on_axis[np.argmax(z)])}

    # --- scales, answers, times -------------------------------------------------------------
    def areal_mass(self, sand=None) -> float:
        m = self.density * self.face_thickness
        if self.sandwich:
            m += self.core_density * self.core_thickness + self.density * self.back_face
        return m

    def impulse_mass(self) -> float:
        if self.impulse_on == "front_face":
            return self.density * self.face_thickness
        return self.areal_mass()

    def stroke(self, sand, eps_c: float) -> float | None:
        return eps_c * self.core_thickness if self.sandwich else None

    def bending_stiffness(self) -> float:
        """D (N m): E H³/(12(1 − ν²)); a sandwich's faces about its centroid."""
        Ep = self.modulus / (1.0 - self.poisson ** 2)
        if not self.sandwich:
            return Ep * self.face_thickness ** 3 / 12.0
        hf, hb, c = self.face_thickness, self.back_face, self.core_thickness
        yb, yf = 0.5 * hb, hb + c + 0.5 * hf
        yc = (hb * yb + hf * yf) / (hb + hf)
        return Ep * (hf ** 3 / 12 + hf * (yf - yc) ** 2 + hb ** 3 / 12 + hb * (yb - yc) ** 2)

    def frequency(self) -> float:
        """The clamped Kirchhoff plate's f_1 (Hz) (:func:`sandslug.lumped.plates.clamped_frequency`;
        a sandwich: its faces' D and all of its mass, an estimate for the end time)."""
        return LP.clamped_frequency(self.shape, self.bending_stiffness(), self.areal_mass(),
                                    self.size)

    def scales(self, sand) -> Scales:
        """For an impulse: I_0 = the plate's initial momentum per unit plan area, the time unit
        its elastic period 1/f_1, p_0 = I_0 f_1."""
        eps_D = self.eps_D if self.sandwich else None
        if self.initial_velocity is None:
            return Scales(sand.p0, sand.I0, sand.time_unit, eps_D)
        I0 = self.impulse_mass() * abs(self.initial_velocity)
        T1 = 1.0 / self.frequency()
        return Scales(I0 / T1, I0, T1, eps_D)

    def jones(self) -> LP.ImpulsivePlate | None:
        """Jones' approximate method for the circular plate under the impulse (faces' σ_0 = σ_y);
        None for an elastic or square plate, or without an impulse."""
        if self.face_yield is None or self.shape != "circular" or not self.initial_velocity:
            return None
        s0 = self.face_yield
        V = self.impulse_mass() * abs(self.initial_velocity) / self.areal_mass()
        if not self.sandwich:
            return LP.monolithic(self.density, V, self.radius, self.face_thickness, s0)
        h = min(self.face_thickness, self.back_face)
        d = self.core_thickness + 0.5 * (self.face_thickness + self.back_face)
        return LP.impulsive_circular_plate(self.areal_mass(), V, self.radius, s0 * h * d,
                                           2.0 * s0 * h)

    def slug_jones(self, sand) -> LP.ImpulsivePlate | None:
        """Jones for the slug's whole momentum spread uniformly over the plate (the
        uniform-impulse limit of a slug as wide as the plate); None as :meth:`jones`."""
        if self.face_yield is None or self.shape != "circular" or self.sandwich:
            return None
        share = min(1.0, math.pi * (0.5 * sand.width) ** 2 / self.plan_area)
        V = sand.I0 * share / self.areal_mass()
        return LP.monolithic(self.density, V, self.radius, self.face_thickness, self.face_yield)

    def response_time(self, sand, load: str) -> float:
        """``impulse``: Jones' T; ``sand``: the slug's passage H/v_0 plus Jones' T of its
        momentum spread over the plate (:meth:`slug_jones`)."""
        if load == "sand":
            j = self.slug_jones(sand)
            return sand.height / sand.velocity + (0.0 if j is None else j.T)
        j = self.jones()
        return 0.0 if j is None else j.T

    def default_t_end(self, sand, load: str, model=None) -> float:
        """1.5 × the response time then 4 elastic periods (at least 6); struck by sand, a plate
        that rings about its final shape for ever (:meth:`rings`) then :data:`RING_PERIODS`
        periods instead: I_t^avg wants 10 whole periods of I_t's oscillation after the load
        (:func:`sandslug.diagnostics.I_t_avg`: after the last sample where |p_f| > 1 % p_0,
        which spheres still bouncing on the ringing plate push later)."""
        self.require_load(load)
        T1 = 1.0 / self.frequency()
        t_load = 1.5 * self.response_time(sand, load)
        if load == "sand" and self.rings():
            return t_load + RING_PERIODS * T1
        return max(6.0 * T1, t_load + 4.0 * T1)

    def rings(self) -> bool:
        """Whether the plate keeps oscillating on its supports (nothing lets it go)."""
        return True

    def require_load(self, load: str) -> None:
        if load not in ("impulse", "sand"):
            raise SandslugError(f"run.load = {load!r}: a {self.kind} target takes run.load = "
                                "\"impulse\" or \"sand\" (3D sand)", "run.load")

    def lumped(self, sand):
        return None

    def checks(self, sand) -> list[str]:
        return []

    def label(self) -> str:
        what = "sandwich" if self.sandwich else "monolithic"
        dim = f"R {self.radius * 1e3:g} mm" if self.shape == "circular" else \
            f"a {self.side * 1e3:g} mm"
        return f"{self.edge()} {self.shape} {what} plate, {dim} ({self.symmetry} model)"


class ClampedPlate3D(Plate3D):
    """``kind = "clamped-plate-3d"``: held at its rim (module docstring)."""

    kind: Literal["clamped-plate-3d"] = "clamped-plate-3d"
    attachment: Literal["supported"] = "supported"
    support: Literal["clamped", "simple"] = "clamped"

    def edge(self) -> str:
        return self.support


class BufferPlate3D(Plate3D):
    """``kind = "buffer-plate-3d"``: face on a core on the rigid foundation x_3 = 0."""

    kind: Literal["buffer-plate-3d"] = "buffer-plate-3d"
    attachment: Literal["attached", "unattached"] = "unattached"
    face_thickness: float = 1e-3
    core_thickness: Optional[float] = 10e-3
    core_material: Optional[str] = "alporas-230"
    impulse_on: Literal["plate", "front_face"] = "front_face"

    def foundation(self, attachment: str | None) -> str | None:
        return attachment or self.attachment

    def rings(self) -> bool:
        """Attached, it oscillates on the foundation; unattached, it lifts off (I_t plateaus)."""
        return self.attachment == "attached"

    def layers(self, sand=None) -> list[Layer]:
        """From x_3 = 0 up: the core (on the foundation), the face."""
        return [Layer(self.core_thickness, self.core_layers, FOAM),
                Layer(self.face_thickness, self.face_rows, STEEL)]

    def impulse_nodes(self, mesh) -> np.ndarray:
        if self.impulse_on == "plate":
            return np.arange(mesh.n_nodes)
        return np.flatnonzero(mesh.x[:, 2] >= self.core_thickness * (1.0 - 1e-12))

    def areal_mass(self, sand=None) -> float:
        return self.density * self.face_thickness + self.core_density * self.core_thickness

    def frequency(self) -> float:
        """The face's mass on the core's spring (fixed–free, an estimate for the end time)."""
        k = self.core_modulus / self.core_thickness
        return math.sqrt(k / (self.density * self.face_thickness)) / (2.0 * math.pi)

    def jones(self):
        return None

    def response_time(self, sand, load: str) -> float:
        """The core's crush under the face's momentum: I/σ_c (the face stopped by σ_c); under
        a slug, its passage H/v_0 and then I_0/σ_c."""
        if load == "sand":
            return sand.height / sand.velocity + sand.I0 / self.core_strength
        if not self.initial_velocity:
            return 0.0
        return self.impulse_mass() * abs(self.initial_velocity) / self.core_strength

    def label(self) -> str:
        return f"buffer plate, {self.attachment}, {self.shape} ({self.symmetry} model)"
