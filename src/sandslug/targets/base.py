"""What every target kind shares: the spec section base, value checks and the :class:`Target`
interface (the defaults a kind overrides).

A target is a pydantic model (its ``[target]`` fields) with the methods the scenarios, outputs and
checks ask it for. The defaults here are those of a target without an FE structure (the rigid
face); :class:`sandslug.targets.structure.StructureTarget` holds what FE targets share.
"""

from __future__ import annotations

import math
from typing import ClassVar, NamedTuple

from pydantic import BaseModel, ConfigDict

from ..errors import SandslugError
from ..library import cores


class Section(BaseModel):
    """A spec section: unknown keys are errors, assignments are validated."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


def positive(v: float | None) -> float | None:
    """A finite number > 0 (None passes: "not given")."""
    if v is None:
        return v
    if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"must be a finite number > 0, got {v!r}")
    return float(v)


def finite(v: float | None, unit: str) -> float | None:
    """A finite number of any sign (None passes); the message names the ``unit``."""
    if v is not None and not math.isfinite(v):
        raise ValueError(f"must be a finite number ({unit}), got {v!r}")
    return v


def non_negative(v: float | None) -> float | None:
    """A finite number >= 0 (None passes)."""
    if v is not None and (not math.isfinite(v) or v < 0):
        raise ValueError(f"must be a finite number >= 0, got {v!r}")
    return v


def at_least_one(v: int) -> int:
    """An integer >= 1 (layers of a mesh)."""
    if v < 1:
        raise ValueError(f"must be an integer >= 1, got {v!r}")
    return v


def densification_strain(v: float) -> float:
    """ε_D in (0, 1)."""
    if not (0.0 < v < 1.0):
        raise ValueError(f"must lie in (0, 1), got {v!r}")
    return v


def tangent_modulus(v: float | None) -> float | None:
    """E_t beyond ε_D: a number >= 0 (any value >= E_c, inf too, is the lock-up of the
    "tangent" reading); None passes (not given: lock-up)."""
    if v is not None and not (v >= 0):
        raise ValueError(f"must be a number >= 0 (inf: lock-up), got {v!r}")
    return None if v is None else float(v)


def library_core(v: str | None) -> str | None:
    """The core library's own spelling of a core's name (case and blanks ignored); an unknown
    name lists the valid ones, nearest first."""
    if v is None:
        return v
    try:
        return cores.get(v).name
    except SandslugError as err:
        raise ValueError(str(err).removeprefix("core_material = ")) from None


def fill_from_library(target) -> None:
    """Set the keys a ``core_material`` gives (ρ_c, σ_c, E_c, ν_c, ε_D) where the target was
    not given them (they are not "given": dumps of the given keys skip them)."""
    if target.core_material is None:
        return
    for key, value in cores.target_fields(target.core_material).items():
        if key not in target.model_fields_set or getattr(target, key) is None:
            object.__setattr__(target, key, value)


def core_value(target, key: str):
    """``key`` of a target's core as :func:`fill_from_library` will set it: given, else its
    ``core_material``'s, else the field's default (for checks that run before the filling)."""
    if target.core_material is not None and key not in target.model_fields_set:
        return cores.target_fields(target.core_material).get(key, getattr(target, key))
    return getattr(target, key)


def poisson_ratio(v: float) -> float:
    if not (-1.0 < v < 0.5):
        raise ValueError(f"must lie in (-1, 0.5), got {v!r}")
    return v


class Scales(NamedTuple):
    """The units of a run's normalised outputs (Eqs 3.13–3.14)."""

    p0: float  # ρ̄ ρ_s v_0² / ε_s, the unit of p̄
    I0: float  # ρ̄ ρ_s H v_0
    time_unit: float  # H / v_0, the unit of t̄
    eps_D: float | None  # the core's densification strain (ε_c/ε_D); None: no core


class Target(Section):
    """The interface of a target kind, with the defaults of a target that has no FE structure.

    Each kind sets ``kind: Literal["<kind>"] = "<kind>"``. ``sand`` arguments are the spec's
    ``[sand]`` (:class:`sandslug.spec.SandSpec`); ``load`` is ``[run].load`` ("sand" or "pulse").
    """

    kind: str  # each kind: Literal["<kind>"] = "<kind>" (the union's discriminator)
    has_structure: ClassVar[bool] = False  # an FE structure: pulse loads and coupled runs
    has_regimes: ClassVar[bool] = True  # a core on a foundation: the regimes I–IV of Fig. 5
    dimension: ClassVar[int] = 2  # 3: a 3D structure (scenarios/impulse3d.py runs its impulse)

    # --- what the outputs need -------------------------------------------------------------
    def scales(self, sand) -> Scales:
        """(p_0, I_0, H/v_0, ε_D or None) of a run on this target."""
        return Scales(sand.p0, sand.I0, sand.time_unit, None)

    def label(self) -> str:
        """A few words for plot titles."""
        return self.kind

    def lumped(self, sand):
        """The lumped model's answer (§2) for this target, or None where it has none."""
        return None

    def lumped_plate(self, sand):
        """The plate the lumped model (§2) describes, in SI (:class:`sandslug.params.Dimensional`:
        face m_f, core c, ρ_c, σ_c against this sand), or None where it describes none."""
        return None

    def areal_mass(self, sand) -> float | None:
        """The structure's mass per unit area of face (kg/m²); None: no structure."""
        return None

    def stroke(self, sand, eps_c: float) -> float | None:
        """The core's crush (m) at a core compression ``eps_c`` = Δc/c; None: no core."""
        return None

    def settle_rule(self, sand, load: str):
        """An object with ``add(row)`` (each history row) and ``done()`` (the answer has
        settled: the run may end early), or None: the scenario's own end (a beam's:
        :class:`sandslug.targets.beam.Settled`)."""
        return None

    def checks(self, sand) -> list[str]:
        """Warnings (one line each) about this target against ``sand``; errors raise."""
        return []

    def hardening_note(self) -> str | None:
        """Names the key a densified core's answer depends on, with its value (None: no core;
        :class:`~.core.FoamCore`)."""
        return None

    def face_radius(self) -> float:
        """The radius (m) of a rigid face around the slug's axis; inf: an unbounded face."""
        return math.inf

    def impulse_velocity(self) -> float | None:
        """The uniform initial velocity (m/s, in −x_2) of ``run.load = "impulse"``; None: this
        target was given none (or takes none)."""
        return None

    def default_t_end(self, sand, load: str) -> float:
        """The end time of a run with no ``run.t_end_bar`` or ``run.t_end`` (s)."""
        raise NotImplementedError

    def require_load(self, load: str) -> None:
        """Refuse (one-line SandslugError) a ``run.load`` this kind cannot take; default: any."""
        return None

    def override(self, key: str, value) -> dict:
        """The ``[target]`` overrides that set ``key`` (a kind may clear an alternative key)."""
        return {key: value}

    # --- layers of a spec (base preset, file, command line) -------------------------------
    @classmethod
    def rebase(cls, base: dict, over: dict, sand) -> dict:
        """The ``[target]`` table ``base`` of a lower layer as the layer ``over`` sees it, before
        their keys merge: a kind whose keys come in alternative sets (the plate's groups or
        dimensions) drops the lower layer's set where ``over`` gives the other. ``sand``: the
        lower layer's :class:`sandslug.spec.SandSpec`, or None where it does not validate."""
        return base

    def given(self) -> dict:
        """The keys this target was given (not those a default or a library filled), as a
        ``[target]`` table: what a later layer merges onto."""
        return self.model_dump(include=set(self.model_fields_set) | {"kind"}, exclude_none=True)

    # --- the FE structure (kinds with ``has_structure``: see structure.StructureTarget) --
    def rings(self) -> bool:
        """Whether the structure keeps oscillating on its supports after the load (nothing lets
        it go): then its ``frequency()`` sets how long the sand stays on it (plausible's
        estimate) and its end time. False: it comes to rest or lifts off."""
        return False

    def core_elements(self, mesh):
        """Indices of the elements of a crushable core (None: no core)."""
        return None
