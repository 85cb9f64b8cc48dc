"""The foam-cored buffer plate: a steel face sheet on a crushable core (paper §2, §3.4).

The plate is given either by the paper's groups (``sigma_bar``, ``H_bar``, ``psi``, ``m_bar``; with
the sand's height, density and velocity they fix every dimension, see :meth:`PlateTarget.plate`)
or by its dimensional values (``core_thickness``, ``core_density``, ``core_strength``,
``face_thickness``), where ``core_material = "NAME"`` takes the core's ρ_c, σ_c, E_c, ν_c and ε_D
from the core-materials library (:mod:`sandslug.library.cores`; a key given beside it wins).

Layers (a spec's ``base``, then its file, then the command line, :meth:`PlateTarget.rebase`): a
layer that gives dimensions replaces the groups of the layer below it (whose plate is first turned
into dimensions, so a layer that gives only ``core_strength`` keeps the other dimensions), and a
layer that gives groups replaces its dimensions; one layer giving both is an error.
"""

from __future__ import annotations

import math
import warnings
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import ValidationError, field_validator, model_validator

from .. import params as P
from ..errors import Coded, SandslugError
from ..fe import materials as M
from ..fe.mesh import Layer, dispersion_rows
from ..library import cores
from ..lumped import LumpedResult, solve
from .base import Scales, at_least_one, fill_from_library, non_negative, positive
from .core import FoamCore
from .structure import CORE, STEEL, StructureTarget

FOAM = 1  # material id of the core
GROUP_KEYS = ("sigma_bar", "H_bar", "psi", "m_bar")
DIMENSION_KEYS = ("core_thickness", "core_density", "core_strength", "face_thickness",
                  "core_material")
LIBRARY_KEYS = tuple(cores.TARGET_KEYS.values())  # what core_material sets


class CoreModulusWarning(UserWarning):
    """A plate by dimensions whose core takes the paper's idealised modulus (no E_c given)."""


MODULUS_WARNING = (
    f"[target]: a plate given by dimensions without core_modulus or core_material takes the "
    f"paper's idealised core modulus E_c = {P.E_CORE / 1e9:g} GPa (§3.2, a stiff metal-lattice "
    "value); real foams and honeycombs below 500 kg/m³ have 0.1–1.5 GPa: give "
    "target.core_modulus, or target.core_material (see `sandslug materials`)")

# p_t^max is mesh-sensitive where the face filters the load onto the core for longer than this
# many τ (docs/validation_fe.md, "Dispersion": the design example's real cores, 0.44–3.4 τ, moved
# it by 2–7 % with the rows; the paper's plates, at most 0.09 τ: 4.3683e7 Pa on 40, 80 and 160
# rows of plate-pulse). Between 0.09 and 0.44 τ nothing was measured: 0.2 warns early.
FILTER_RATIO_WARN = 0.2
PT_MAX_WARNING = "p_t_max is mesh-sensitive"
PT_MAX_CODE = "pt_max_mesh_sensitive"  # its code (docs/contracts.md)


def _given(table: dict, keys) -> list[str]:
    return [k for k in keys if table.get(k) is not None]


class PlateTarget(FoamCore, StructureTarget):
    """``kind = "plate"``: face sheet (the steel fields) on a foam core."""

    kind: Literal["plate"] = "plate"
    # by groups ...
    sigma_bar: Optional[float] = None
    H_bar: Optional[float] = None
    psi: Optional[float] = None
    m_bar: Optional[float] = None
    # ... or by dimensions
    face_thickness: Optional[float] = None  # h, m
    core_thickness: Optional[float] = None  # c, m
    # the core's density, strength, library name and law: FoamCore
    # mesh: layers through the thickness
    face_layers: int = 5  # h/5
    core_layers: int = 40  # c/40

    group_keys: ClassVar[tuple[str, ...]] = GROUP_KEYS
    dimension_keys: ClassVar[tuple[str, ...]] = DIMENSION_KEYS

    @field_validator("H_bar", "psi", "m_bar", "face_thickness", "core_thickness")
    @classmethod
    def _pos_plate(cls, v):
        return positive(v)

    @field_validator("sigma_bar")
    @classmethod
    def _nonneg(cls, v):
        return non_negative(v)

    @field_validator("face_layers", "core_layers")
    @classmethod
    def _layers(cls, v):
        return at_least_one(v)

    @model_validator(mode="after")
    def _consistent(self):
        given = {k: getattr(self, k) for k in type(self).model_fields}
        groups, dims = _given(given, GROUP_KEYS), _given(given, DIMENSION_KEYS)
        if groups and dims:
            raise ValueError(
                "give the plate by groups (sigma_bar, H_bar, psi, m_bar) or by dimensions "
                "(core_thickness, core_density, core_strength, face_thickness, core_material), "
                f"not both: got {', '.join(groups + dims)}")
        fill_from_library(self)  # a core_material fills what is not given
        if groups:
            if self.sigma_bar is None or self.H_bar is None:
                raise ValueError("a plate by groups needs sigma_bar and H_bar (psi, m_bar: "
                                 f"default {P.PSI:g}, {P.M_BAR:g}); got {', '.join(groups)}")
        else:
            missing = [k for k in ("core_thickness", "core_density", "core_strength")
                       if getattr(self, k) is None]
            if missing:
                raise ValueError(
                    "a plate needs sigma_bar and H_bar (with psi, m_bar), or core_thickness with "
                    "core_density and core_strength or a core_material (with face_thickness); "
                    f"missing {', '.join(missing)}")
        if (not groups and self.core_material is None
                and "core_modulus" not in self.model_fields_set):
            warnings.warn(MODULUS_WARNING, CoreModulusWarning, stacklevel=1)
        return self

    # --- layers ----------------------------------------------------------------------------
    @classmethod
    def rebase(cls, base: dict, over: dict, sand) -> dict:
        """``base``, the ``[target]`` of a lower layer, as the layer ``over`` replaces it.

        ``over`` giving dimensions (or a core_material) replaces ``base``'s groups: ``base``'s
        plate is turned into dimensions against ``sand`` (the lower layer's SandSpec) first, so
        what ``over`` leaves out keeps its value. ``over`` giving groups replaces ``base``'s
        dimensions likewise (a library core's E_c, ν_c, ε_D stay). ``over`` naming a
        core_material replaces the lower layer's core properties (the library keys). Where
        ``over`` gives both, or ``base`` cannot be converted, the merged table says so when it
        is validated."""
        og, od = _given(over, GROUP_KEYS), _given(over, DIMENSION_KEYS)
        if og and od:
            return base
        out = dict(base)
        if od and _given(base, GROUP_KEYS):
            derived = cls._as_dimensions(base, sand)
            out = {k: v for k, v in out.items() if k not in GROUP_KEYS}
            out.update(derived)
        elif og and _given(base, DIMENSION_KEYS):
            derived = cls._as_groups(base, sand)
            out = {k: v for k, v in out.items() if k not in DIMENSION_KEYS}
            out.update(derived)
        if over.get("core_material") is not None:
            out = {k: v for k, v in out.items() if k not in LIBRARY_KEYS}
        return out

    @classmethod
    def _valid(cls, table: dict, sand):
        if sand is None:
            return None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", CoreModulusWarning)
                return cls.model_validate({**table, "kind": "plate"})
        except (ValidationError, SandslugError):
            return None

    @classmethod
    def _as_dimensions(cls, table: dict, sand) -> dict:
        """The dimensions of a plate given by groups (empty where it is not a valid plate)."""
        t = cls._valid(table, sand)
        if t is None:
            return {}
        try:
            d = t.plate(sand)
        except SandslugError:
            return {}
        out = {"core_thickness": d.c, "core_density": d.rho_c, "face_thickness": d.m_f / t.density}
        if d.sigma_c > 0:
            out["core_strength"] = d.sigma_c
        return out

    @classmethod
    def _as_groups(cls, table: dict, sand) -> dict:
        """The groups of a plate given by dimensions, with a library core's other properties."""
        t = cls._valid(table, sand)
        if t is None:
            return {}
        try:
            g = t.plate(sand).groups()
        except SandslugError:
            return {}
        out = {"sigma_bar": g.sigma_bar, "H_bar": g.H_bar, "psi": g.psi, "m_bar": g.m_bar}
        if t.core_material is not None:
            out.update({k: getattr(t, k) for k in ("core_modulus", "core_poisson", "eps_D")})
        return out


    # --- dimensions ------------------------------------------------------------------------
    def plate(self, sand) -> P.Dimensional:
        """The plate's dimensional values (face m_f, core c, ρ_c, σ_c) against this sand."""
        if self.sigma_bar is not None:
            g = P.Groups(
                sigma_bar=self.sigma_bar, H_bar=self.H_bar,
                psi=self.psi if self.psi is not None else P.PSI,
                m_bar=self.m_bar if self.m_bar is not None else P.M_BAR,
                rho_bar=sand.rho_bar, eps_D=self.eps_D, rho_max=sand.rho_max,
            )
            m_f = g.rho_bar * sand.density * sand.height / g.psi  # ψ = ρ̄ρ_s H/m_f, Eq. (2.7)
            return P.to_dimensional(g, v0=sand.velocity, rho_s=sand.density, m_f=m_f)
        h = self.face_thickness if self.face_thickness is not None else P.FACE_THICKNESS
        return P.Dimensional(
            m_f=self.density * h, rho_c=self.core_density, c=self.core_thickness,
            sigma_c=self.core_strength, H=sand.height, v0=sand.velocity, rho_bar=sand.rho_bar,
            rho_s=sand.density, eps_D=self.eps_D, rho_max=sand.rho_max,
        )

    def lumped_plate(self, sand) -> P.Dimensional:
        """:meth:`plate`: the lumped model describes this plate."""
        return self.plate(sand)

    def face_thickness_for(self, sand) -> float:
        return self.plate(sand).m_f / self.density

    def areal_mass(self, sand) -> float:
        """m_f + ρ_c c (kg/m²): face sheet and core."""
        d = self.plate(sand)
        return d.m_f + d.rho_c * d.c

    def stroke(self, sand, eps_c: float) -> float:
        """ε_c c (m)."""
        return eps_c * self.plate(sand).c

    def core_viscosity_for(self, sand) -> float:
        """η: given, or from the shock width l = c/10 (Eq. 3.12)."""
        if self.core_viscosity is not None:
            return self.core_viscosity
        return self.plate(sand).eta

    # --- structure ---------------------------------------------------------------------------
    def layers(self, sand) -> list[Layer]:
        """The core (c/40) on the foundation, the face sheet (h/5) on it: :meth:`rows`."""
        d = self.plate(sand)
        core_rows, face_rows = self.rows(sand)
        return [Layer(d.c, core_rows, FOAM, CORE),
                Layer(self.face_thickness_for(sand), face_rows, STEEL, "face")]

    def rows(self, sand) -> tuple[int, int]:
        """(core, face) rows: ``core_layers`` (c/40) and ``face_layers`` (h/5), or more where
        the shortest load a layer sees would disperse crossing it at its elastic wave speed
        (:func:`sandslug.fe.mesh.dispersion_rows`, as for a block). The face sees the sand's
        τ = ε_s H/v_0; the core sees it through the face: :meth:`core_load_time`. None of the
        paper's plates needs more than c/40 and h/5."""
        d = self.plate(sand)
        mats = self.materials(sand)
        c_p = M.p_wave_speed(mats[FOAM].row)
        core = dispersion_rows(d.c, c_p, self.core_load_time(sand, c_p))
        face = dispersion_rows(self.face_thickness_for(sand), M.p_wave_speed(mats[STEEL].row),
                               sand.pulse_duration)
        return max(self.core_layers, core), max(self.face_layers, face)

    def core_load_time(self, sand, c_p: float) -> float:
        """The duration of the load the core's elastic wave carries: τ + m_f/(ρ_c c_p).

        The face sheet (mass m_f, thin and stiff against the core) is driven by the sand's
        pressure and held by the core's impedance Z = ρ_c c_p, m_f dv/dt = p_f − Z v: the core
        receives σ = Z v, p_f through a first-order filter of time constant m_f/Z. A pulse of
        duration τ reaches it with its front ramped over τ and its tail stretched by m_f/Z
        (docs/validation_fe.md, "Dispersion": design plates' I_t, stroke and ε_c on 40 to 383
        core rows agree to 0.1 %)."""
        return sand.pulse_duration + self.face_filter_time(sand, c_p)

    def face_filter_time(self, sand, c_p: float) -> float:
        """m_f/(ρ_c c_p): the time constant of the face sheet on its core of p-wave speed c_p
        (:meth:`core_load_time`)."""
        d = self.plate(sand)
        return d.m_f / (d.rho_c * c_p)

    def materials(self, sand) -> list[M.Material]:
        """The face sheet's steel and the core's foam (Eqs 3.5–3.12)."""
        steel = M.elastic(self.density, self.modulus, self.poisson)
        d = self.plate(sand)
        foam = M.foam(
            density=d.rho_c, modulus=self.core_modulus, poisson=self.core_poisson,
            sigma_c=d.sigma_c, eps_D=self.eps_D, E_t=self.hardening_modulus_value(),
            eta=self.core_viscosity_for(sand), hardening=self.hardening_law,
            compaction=self.core_compaction,
        )
        return [steel, foam]

    def core_elements(self, mesh) -> np.ndarray:
        return np.flatnonzero(mesh.mat == FOAM)

    # --- scales, answers, checks, times ----------------------------------------------------
    def scales(self, sand) -> Scales:
        return Scales(sand.p0, sand.I0, sand.time_unit, self.eps_D)

    def lumped(self, sand) -> LumpedResult:
        """The lumped model's answer (§2) for this plate and sand."""
        g = self.plate(sand).groups()
        return solve(g.sigma_bar, g.H_bar, psi=g.psi, m_bar=g.m_bar, rho_bar=g.rho_bar,
                     eps_D=g.eps_D, rho_max=g.rho_max)

    def checks(self, sand) -> list[str]:
        """A core mesh too coarse for the foam's shock width (Eq. 3.12); a p_t^max that the
        mesh moves (:meth:`face_filter_ratio` above :data:`FILTER_RATIO_WARN`)."""
        d = self.plate(sand)
        out = []
        eta = self.core_viscosity_for(sand)
        l_shock = eta * self.eps_D / (d.rho_c * sand.velocity)  # Eq. (3.12)
        n_core = self.rows(sand)[0]
        h_el = d.c / n_core
        if l_shock < 2.0 * h_el:
            out.append(f"the core's mesh (c/{n_core} = {h_el:.3g} m) is too coarse for its "
                       f"shock width l = {l_shock:.3g} m (Eq. 3.12): use core_layers >= "
                       f"{math.ceil(2.0 * d.c / l_shock)} to resolve it with 2 elements")
        ratio = self.face_filter_ratio(sand)
        if ratio > FILTER_RATIO_WARN:
            out.append(Coded(PT_MAX_CODE, f"{PT_MAX_WARNING}: the face's filter time m_f/(rho_c c_p) is "
                       f"{ratio:.2g} tau (the paper's plates: at most 0.09 tau). On such plates "
                       "p_t_max, the first arrival of the core's elastic precursor at the "
                       "foundation, moved by 2-7 % with the core's rows, and I_t, the stroke "
                       "and eps_c by 0.1 % (docs/validation_fe.md): read p_t_max to +-7 %"))
        return out

    def face_filter_ratio(self, sand) -> float:
        """:meth:`face_filter_time` in units of the sand's load time τ = ε_s H/v_0."""
        c_p = M.p_wave_speed(self.materials(sand)[FOAM].row)
        return self.face_filter_time(sand, c_p) / sand.pulse_duration

    def pulse_t_min(self, sand, transit: float) -> float:
        """The core's crush under the pulse, I_0/σ_c (docs/paper-notes.md §2), then transits."""
        d = self.plate(sand)
        if d.sigma_c > 0:
            return 1.5 * sand.I0 / d.sigma_c + 4.0 * 2.0 * transit
        return 0.0

    def fundamental_period(self, sand, transit: float) -> float:
        """The larger of 4 transits and the face sheet on its core as a mass on a spring:
        T = 2π √((m_f + ρ_c c/3) c / M_c), M_c = E_c (1 − ν_c)/((1 + ν_c)(1 − 2ν_c)) the core's
        constrained modulus (laterally held, plane strain) — for the paper's plates (m̄ = 1) about
        1.8 × 4 transits, so I_t^avg gets its 10 periods."""
        d = self.plate(sand)
        M_c = M.constrained_modulus(self.core_modulus, self.core_poisson)
        T = 2.0 * math.pi * math.sqrt((d.m_f + d.rho_c * d.c / 3.0) * d.c / M_c)
        return max(4.0 * transit, T)

    def load_time(self, sand) -> float:
        """The lumped model's end of core compression or sand densification, with a margin."""
        r = self.lumped(sand)
        return 1.3 * max(r.t_bar_end, r.t_bar_sand_densified) * sand.time_unit
