"""What the FE targets share: the steel's fields, the mesh, the supports and the end times.

A kind with an FE structure subclasses :class:`StructureTarget` and gives :meth:`layers` (the
stack from the foundation up) and, where it has more than the steel, :meth:`materials`; the mesh
(:func:`sandslug.fe.mesh.structured_mesh`), the supports and the model follow from here.
"""

from __future__ import annotations

from typing import ClassVar, Literal, NamedTuple, Optional

import numpy as np

from pydantic import field_validator

from ..fe import materials as M
from ..fe import solver as S
from ..fe.mesh import Layer, structured_mesh
from ..fe.supports import make_supports
from .. import params as P
from .base import Target, poisson_ratio, positive

STEEL = 0  # material id of the steel (block, face sheet): the first of materials()
CORE = "core"  # the role (fe.mesh.Layer.role) of a crushable core's layer
DEFAULT_LATERAL_DIAMETERS = 5.0
# periods of an attached structure's fundamental (fixed–free, 4 transits) oscillation that a pulse
# run's default end leaves after the load, so that I_t^avg finds its 10 whole periods (§3.3)
PULSE_PERIODS = 12


class MeshEstimate(NamedTuple):
    """A structure's mesh size, known without meshing it (sandslug.plausible reads it)."""

    n_elements: int
    key: str  # the spec key that sets the element size
    size: float  # that element size, m
    layout: str  # e.g. "120 columns x 12 rows"
    dt_fe: float  # half the smallest element's P-wave transit time, s (the explicit step's scale)
    element_cost: float = 1.0  # an element-step's cost in CST-steps (plausible.WORK_RATE)


class StructureTarget(Target):
    """An elastic-steel structure on the rigid foundation x_2 = 0 (meshed, supported)."""

    has_structure: ClassVar[bool] = True

    attachment: Literal["attached", "unattached"] = "unattached"
    # the steel (the block, or the plate's face sheet)
    density: float = P.RHO_STEEL
    modulus: float = P.E_STEEL
    poisson: float = P.NU_STEEL
    lateral_size: Optional[float] = None  # m; None: 5 D, or the thinnest row if coarser, ≤ W

    @field_validator("density", "modulus", "lateral_size")
    @classmethod
    def _pos(cls, v):
        return positive(v)

    @field_validator("poisson")
    @classmethod
    def _nu(cls, v):
        return poisson_ratio(v)

    def label(self) -> str:
        return f"{self.kind}, {self.attachment}"

    # --- structure ---------------------------------------------------------------------------
    def layers(self, sand) -> list[Layer]:
        """The stack from the foundation up (thickness, rows, material id)."""
        raise NotImplementedError

    def materials(self, sand) -> list[M.Material]:
        """The materials, indexed by the layers' material ids."""
        return [M.elastic(self.density, self.modulus, self.poisson)]

    def transit_time(self, sand) -> float:
        """Time for a P wave to cross the structure's thickness (sum over :meth:`layers`)."""
        mats = self.materials(sand)
        return sum(ly.thickness / M.p_wave_speed(mats[ly.material].row)
                   for ly in self.layers(sand))

    def supports(self, mesh, attachment: str | None = None):
        """u_1 = 0 on the sides; the foundation attached or unattached (§3.2)."""
        return make_supports(mesh, attachment or self.attachment)

    def default_lateral_size(self, sand) -> float:
        """The lateral element size when ``lateral_size`` is None: the same for pulses and
        coupled runs.

        The problem is quasi-1D (u_1 = 0 on both sides, a laterally uniform slug), so the
        elements need not resolve single discs: 5 D (1 mm for D = 200 µm), or the thinnest
        layer's row thickness if coarser (square elements there, so thick blocks stay cheap), at
        most W. Halving it moves ε_c, p_t and I_t by < 1 % (tests/test_fe_core.py,
        docs/validation.md).
        """
        thinnest = min(ly.thickness / ly.rows for ly in self.layers(sand))
        return min(sand.width, max(DEFAULT_LATERAL_DIAMETERS * sand.diameter, thinnest))

    def mesh_estimate(self, sand) -> MeshEstimate:
        """The mesh's element count and smallest transit time from one column of it (the same
        layers and rows), so a unit slip in the element size is refused before meshing."""
        one = self.build_model(sand, lateral_size=1e30)
        ls = self.lateral_size if self.lateral_size is not None else self.default_lateral_size(sand)
        cols = max(1, int(round(one.mesh.width / ls)))
        rows = sum(ly.rows for ly in one.mesh.layers)
        h = min(min(ly.thickness / ly.rows, ls) / M.p_wave_speed(one.mtab[ly.material])
                for ly in one.mesh.layers)
        key = ("target.lateral_size" if self.lateral_size is not None
               else "the target's thicknesses and rows")
        return MeshEstimate(one.mesh.n_elements * cols, key, ls,
                            f"{cols:,} columns x {rows:,} rows", 0.5 * h)

    def build_model(self, sand, attachment: str | None = None,
                    lateral_size: float | None = None) -> S.FEModel:
        """The FE model: mesh of :meth:`layers` over the slug's width W, materials, supports."""
        ls = lateral_size if lateral_size is not None else (
            self.lateral_size if self.lateral_size is not None else self.default_lateral_size(sand))
        mesh = structured_mesh(sand.width, self.layers(sand), ls)
        return S.FEModel(mesh, self.materials(sand), self.supports(mesh, attachment))

    # --- the slug over the structure (a beam's differ: targets/beam.py) --------------------
    def loaded_width(self, sand, mesh) -> float:
        """The width (m) pressures and momenta are per unit area of: the mesh's, W."""
        return mesh.width

    def slug_origin(self, sand, mesh) -> tuple[float, float]:
        """(x_1 of the slug's left edge, x_2 of its front) at t = 0: on the top surface."""
        return 0.0, mesh.height

    def disc_lateral(self, sand) -> str:
        """The discs' lateral boundary: ``sand.lateral`` (walls or periodic on x_1 = 0, W)."""
        return sand.lateral

    def span_range(self, mesh) -> tuple[float, float] | None:
        """The x_1 range over which a disc below the structure has gone through it (None: all
        of them: the structure fills the width)."""
        return None

    def probes(self, mesh) -> dict:
        """Displacement probes sampled into the history (name → node); none here."""
        return {}

    def probe_values(self, mesh, x: np.ndarray) -> dict:
        """The history's values of :meth:`probes` at node positions ``x``: w = −Δx_2 of each
        probe's node from the undeformed ``mesh.x`` (m, positive away from the slug)."""
        return {name: float(mesh.x[n, 1] - x[n, 1]) for name, n in self.probes(mesh).items()}

    # --- the core --------------------------------------------------------------------------
    def core_compression(self, mesh, x: np.ndarray) -> float:
        """ε_c = Δc/c of the layer whose role is :data:`CORE` (``fe.mesh.Layer.role``), from the
        mean heights of the nodes under and over it at positions ``x``; 0 without a core."""
        bounds = mesh.layer_bounds(CORE)
        if bounds is None:
            return 0.0
        bot, top = bounds
        c0 = mesh.x[top, 1].mean() - mesh.x[bot, 1].mean()
        c = x[top, 1].mean() - x[bot, 1].mean()
        return float(1.0 - c / c0)

    # --- end times ---------------------------------------------------------------------------
    def default_t_end(self, sand, load: str) -> float:
        """``load = "pulse"``: the pulse, then several elastic transits of the structure (and the
        kind's own :meth:`pulse_t_min`), at least 3 pulses; for an attached structure, which keeps
        oscillating on its support, at least the load (the pulse, or the core's crush
        :meth:`pulse_t_min` without transits) then :data:`PULSE_PERIODS` periods of its
        fundamental oscillation (4 transits, fixed–free). ``"sand"``: the loading (2 ε_s H/v_0
        or the kind's :meth:`load_time`), then ≥ 10 periods of the structure's fundamental
        oscillation (4 transits, fixed–free) for I_t^avg."""
        transit = self.transit_time(sand)
        if load == "pulse":
            tau = sand.pulse_duration
            t_end = max(tau + 6.0 * 2.0 * transit, self.pulse_t_min(sand, transit))
            t_end = max(t_end, 3.0 * tau)
            if self.attachment == "attached":
                t_load = max(tau, self.pulse_t_min(sand, 0.0))
                t_end = max(t_end, t_load + PULSE_PERIODS * 4.0 * transit)
            return t_end
        t_load = max(2.0 * sand.eps_s * sand.time_unit, self.load_time(sand))
        return t_load + 12.0 * self.fundamental_period(sand, transit)

    def fundamental_period(self, sand, transit: float) -> float:
        """An upper estimate of the structure's fundamental period (s): 4 elastic transits of its
        thickness (fixed–free); kinds with a soft layer under a heavy one say more."""
        return 4.0 * transit

    def pulse_t_min(self, sand, transit: float) -> float:
        """The shortest end time of a pulse run this kind needs beyond the transits (s)."""
        return 0.0

    def load_time(self, sand) -> float:
        """The time the sand takes to load this kind (s), where it knows one (0: 2 ε_s H/v_0)."""
        return 0.0
