"""The foam core's fields that the plate and the sandwich beam share (Eqs 3.5–3.12).

:class:`FoamCore` is a mixin: ``class PlateTarget(FoamCore, StructureTarget)``. It declares the
core's density, strength, library name and law (E_c, ν_c, ε_D, E_t and its reading, η) with
their checks, once; each kind adds its own geometry and what it requires of them.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

from pydantic import BaseModel, field_validator, model_validator

from .. import params as P
from .base import (core_value, densification_strain, library_core, poisson_ratio, positive,
                   tangent_modulus)


class FoamCore(BaseModel):
    """A foam core (:mod:`sandslug.fe.constitutive.foam_overstress`): by ρ_c and σ_c, or a
    ``core_material`` of the library, which sets what is not given
    (:func:`~.base.fill_from_library`)."""

    core_density: Optional[float] = None  # ρ_c, kg/m³
    core_strength: Optional[float] = None  # σ_c, Pa, > 0
    # a library core (`sandslug materials`): sets ρ_c, σ_c, E_c, ν_c, ε_D where not given
    core_material: Optional[str] = None
    # the core's law (Eqs 3.5–3.12)
    core_modulus: float = P.E_CORE
    core_poisson: float = P.NU_CORE
    eps_D: float = P.EPS_D
    # E_t beyond ε_D; None: ∞, elastic lock-up at ε_D (docs/paper-notes.md C10)
    hardening_modulus: Optional[float] = None
    # how E_t becomes the foam's plastic modulus (sandslug.fe.constitutive.foam_overstress.foam)
    hardening_law: Literal["tangent", "plastic"] = "tangent"
    core_viscosity: Optional[float] = None  # η, Pa s; None: shock width c/10, Eq. (3.12)
    # J_f, the relative volume of full compaction (foam_overstress): None, Gibson & Ashby's
    # (1 − ε_D)/1.4; 0: none (the paper's law, which a soft E_t crushes through zero volume)
    core_compaction: Optional[float] = None

    @field_validator("core_density", "core_strength", "core_modulus", "core_viscosity")
    @classmethod
    def _pos_core(cls, v):
        return positive(v)

    @field_validator("hardening_modulus")
    @classmethod
    def _hardening(cls, v):
        return tangent_modulus(v)

    @field_validator("core_poisson")
    @classmethod
    def _nu_core(cls, v):
        return poisson_ratio(v)

    @field_validator("eps_D")
    @classmethod
    def _epsd(cls, v):
        return densification_strain(v)

    @model_validator(mode="after")
    def _compaction(self):
        J_f = self.core_compaction
        eps_D = core_value(self, "eps_D")
        if J_f is not None and not (0.0 <= J_f < 1.0 - eps_D):
            raise ValueError(f"core_compaction = {J_f!r} must lie in [0, 1 - eps_D = "
                             f"{1.0 - eps_D:g}) (the relative volume V/V_0 of full "
                             "compaction; 0: none; unset: (1 - eps_D)/1.4)")
        return self

    @field_validator("core_material")
    @classmethod
    def _material(cls, v):
        return library_core(v)

    def hardening_modulus_value(self) -> float:
        """E_t: given, or ∞ (elastic lock-up at ε_D: docs/paper-notes.md C10)."""
        h = self.hardening_modulus
        return h if h is not None else math.inf

    def hardening_note(self) -> str:
        """Names the key a densified core's answer depends on, with its value."""
        given = self.hardening_modulus
        if given is not None:
            return (f"target.hardening_modulus = {given:.4g} Pa (E_t, the core's tangent beyond "
                    "eps_D)")
        value = self.hardening_modulus_value()
        if value == float("inf"):
            return ("target.hardening_modulus (not given: the core locks up elastically at eps_D, "
                    "docs/paper-notes.md C10)")
        return (f"target.hardening_modulus (not given: E_t = {value:.4g} Pa, "
                "docs/paper-notes.md C10)")
