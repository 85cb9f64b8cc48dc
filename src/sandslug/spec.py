"""Scenario specs: validated TOML files and shipped presets.

A spec has three sections, ``[sand]``, ``[target]`` and ``[run]``, and an optional top-level
``base = "PRESET"`` that starts from a shipped preset (``sandslug/presets/*.toml``) and overrides
it key by key. Unknown keys are errors that name the nearest valid key. All values are SI.

``[target]`` is one of the kinds of :mod:`sandslug.targets` (one module per kind, each
owning its fields), chosen by ``kind``; a spec that changes the kind of its base keeps only the
base's keys the new kind also takes. The plate of a ``target.kind = "plate"`` spec is given
either by the paper's groups (``sigma_bar``, ``H_bar``, ``psi``, ``m_bar``; with the sand's
height, density and velocity they fix every dimension, see
:meth:`sandslug.targets.plate.PlateTarget.plate`) or by its dimensional values, where
``core_material`` names a core of the library (:mod:`sandslug.library.cores`).

Layers: the base preset, the spec file, then the command line (``--set`` and the options, one
layer). A layer that gives a plate's dimensions replaces the groups below it and the other way
round (:meth:`~sandslug.targets.plate.PlateTarget.rebase`); one layer giving both is an
error.
"""

from __future__ import annotations

import copy
import difflib
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar, Literal, Optional

from pydantic import ValidationError, field_validator, model_validator

from . import params as P
from .dem.laws import LAWS
from .dem.laws import hooke as _hooke
from .dem.laws.hooke import (collision_time, damping_from_restitution,  # noqa: F401
                             default_stiffness, stiffness_from_collision_time)
from .errors import SpecError
from . import targets as T
from .targets.base import Section as _Section
from .targets.base import finite, non_negative, positive
from .targets.rigid import RigidTarget

from .presets import PRESET_NAMES  # noqa: E402  (re-exported)

ATTACHMENTS = ("attached", "unattached")
DEFAULT_SAMPLES = 2000  # history samples of a run that gives no run.sample_every
# ρ̄_c of spheres: the density the 3D slugs compact to behind the front on a rigid face
# (measured, docs/validation_dem3d.md); the 3D default of sand.rho_max
RHO_C_3D = 0.60


class SandSpec(_Section):
    """The slug of discs (Section 3.1–3.2; contact law Eqs 3.1–3.4)."""

    height: float = 10e-3  # H, m
    width: float = 10e-3  # W, m
    diameter: float = P.DIAMETER  # D, m
    density: float = P.RHO_S  # ρ_s, kg/m³
    rho_bar: float = P.RHO_BAR
    rho_max: float = P.RHO_MAX
    velocity: float = P.V0  # v_0 at the slug's front, m/s (towards the target)
    tail_velocity: Optional[float] = None  # velocity of the slug's tail; None: uniform v_0
    stiffness: Optional[float] = None  # K_n, N/m per metre of depth; None: docs/paper-notes.md C12
    collision_time: Optional[float] = None  # t_e, s: an alternative to `stiffness`
    restitution: float = 0.7  # e, both contact types (docs/paper-notes.md C8)
    friction: float = 0.7  # μ
    stiffness_ratio: float = 2.0 / 7.0  # K_s / K_n
    seed: int = 0
    lateral: Literal["walls", "periodic"] = "walls"
    wall_friction: Optional[float] = None  # μ against the target face / plate; None: `friction`
    # μ against the lateral walls x_1 = 0, W. They stand for the sand around the column (paper
    # §2: "the sand at the periphery constrains the lateral flow"), i.e. symmetry planes: no
    # friction by default. With μ = 0.7 there they take a few per cent of I_0 from a W = 10 mm
    # slug (2.8 % against a rigid target, 5 % on the G-III plate: docs/validation.md).
    lateral_friction: float = 0.0
    # a beam target (its span is wider than the slug): the slug's centre from mid-span (m) and
    # the gap between its front and the beam at t = 0 (m); None: centred, touching
    offset: Optional[float] = None
    standoff: Optional[float] = None
    # --- 3D (docs/howto/specs.md): spheres instead of discs -----------------------------
    dimension: Literal[2, 3] = 2
    # the 3D slug: a cylinder (`width` its diameter) or a box `width` × `depth`, periodic
    # laterally; `symmetry` the model ("auto": a quarter of a cylinder, the whole box)
    shape: Literal["cylinder", "box"] = "cylinder"
    depth: Optional[float] = None  # the box's x_2 size, m; None: `width`
    symmetry: Literal["auto", "full", "half", "quarter"] = "auto"
    diameter_spread: float = 0.0  # 3D: diameters uniform in D (1 ± spread); 0: monodisperse
    # the contact law (sandslug.dem.laws.LAWS); Hertz-Mindlin needs the grains' elasticity
    contact_law: str = "hooke"
    youngs_modulus: float = 70e9  # E of the grains, Pa (hertz_mindlin)
    poisson_ratio: float = 0.25  # ν of the grains (hertz_mindlin)

    @field_validator("contact_law")
    @classmethod
    def _law(cls, v):
        if v not in LAWS:
            raise ValueError(f"must be one of {', '.join(LAWS)}, got {v!r}")
        return v

    @field_validator("depth", "youngs_modulus")
    @classmethod
    def _pos3(cls, v):
        return positive(v)

    @field_validator("diameter_spread")
    @classmethod
    def _spread(cls, v):
        if not 0.0 <= v < 1.0:
            raise ValueError(f"must lie in [0, 1), got {v!r}")
        return v

    @model_validator(mode="before")
    @classmethod
    def _rho_c_3d(cls, data):
        """Spheres compact to ρ̄_c = RHO_C_3D, not the discs' 0.9: the 3D default of rho_max."""
        if isinstance(data, dict) and data.get("dimension") == 3 and "rho_max" not in data:
            data = {**data, "rho_max": RHO_C_3D}
        return data

    @field_validator("height", "width", "diameter", "density", "velocity", "stiffness",
                     "collision_time", "stiffness_ratio")
    @classmethod
    def _pos(cls, v):
        return positive(v)

    @field_validator("tail_velocity", "friction", "wall_friction", "lateral_friction",
                     "standoff")
    @classmethod
    def _non_negative(cls, v):
        return non_negative(v)

    @field_validator("offset")
    @classmethod
    def _offset(cls, v):
        return finite(v, "m")

    @field_validator("restitution")
    @classmethod
    def _e(cls, v):
        if not (0.0 < v <= 1.0):
            raise ValueError(f"must lie in (0, 1], got {v!r}")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        if not (0.0 < self.rho_max <= 1.0):
            raise ValueError(f"rho_max = {self.rho_max!r} must lie in (0, 1]")
        if not (0.0 < self.rho_bar < self.rho_max):
            raise ValueError(
                f"rho_bar = {self.rho_bar!r} must lie in (0, rho_max) = (0, {self.rho_max:g})"
            )
        if self.diameter >= min(self.width, self.height):
            raise ValueError(
                f"diameter = {self.diameter!r} must be smaller than the slug's width "
                f"({self.width!r}) and height ({self.height!r})"
            )
        if self.stiffness is not None and self.collision_time is not None:
            raise ValueError("give either stiffness or collision_time, not both")
        if self.dimension == 2 and self.contact_law != "hooke":
            raise ValueError(LAWS[self.contact_law].REFUSE_2D)
        if self.dimension == 2 and self.diameter_spread != 0.0:
            raise ValueError("diameter_spread is a 3D option (sand.dimension = 3); discs are "
                             "monodisperse")
        if self.dimension == 3 and self.shape == "box" and self.symmetry not in ("auto", "full"):
            raise ValueError(f"symmetry = {self.symmetry!r}: a periodic box slug is whole "
                             "(auto or full)")
        return self

    # --- derived values -------------------------------------------------------------------
    @property
    def eps_s(self) -> float:
        """ε_s = 1 − ρ̄/ρ̄_max, the slug's densification strain (Eq. 2.16)."""
        return P.eps_s(self.rho_bar, self.rho_max)

    @property
    def particle_mass(self) -> float:
        """m_p of a disc of unit depth (2D) or of a sphere (3D)."""
        return _hooke.particle_mass(self.diameter, self.density, self.dimension)

    @property
    def model_symmetry(self) -> str:
        """The model actually run: full, half or quarter ("auto": a quarter of a cylinder)."""
        if self.dimension == 2 or self.shape == "box":
            return "full"
        return "quarter" if self.symmetry == "auto" else self.symmetry

    @property
    def I0(self) -> float:
        """I_0 = ρ̄ ρ_s H v_0 (uniform slug)."""
        return self.rho_bar * self.density * self.height * self.velocity

    @property
    def p0(self) -> float:
        """ρ̄ ρ_s v_0² / ε_s, the unit of p̄."""
        return self.rho_bar * self.density * self.velocity**2 / self.eps_s

    @property
    def time_unit(self) -> float:
        """H / v_0, the unit of t̄."""
        return self.height / self.velocity

    @property
    def pulse_duration(self) -> float:
        """ε_s H / v_0: how long the slug loads a rigid stationary face at p_0
        (docs/paper-notes.md C4), the sand-free pulse's duration."""
        return self.eps_s * self.height / self.velocity

    def normal_stiffness(self) -> float:
        """K_n per metre of disc depth: ``stiffness``, or from ``collision_time`` (Eq. 3.4
        inverted), or the default of the contact law for this diameter
        (:func:`sandslug.dem.laws.hooke.default_stiffness`, docs/paper-notes.md C12)."""
        return _hooke.stiffness(self.diameter, self.density, self.restitution, self.dimension,
                                self.stiffness, self.collision_time)


class TargetSpec:
    """``[target]``: what the slug hits, one of the registered kinds (rigid, block, plate, …;
    :mod:`sandslug.targets`), a pydantic union discriminated on ``kind`` (default
    "rigid"). As an annotation it validates to that kind's model; ``TargetSpec.model_fields``
    holds every key some kind takes (docs, sweeps)."""

    model_fields: ClassVar[dict] = T.all_fields()
    kinds: ClassVar[tuple[str, ...]] = T.KINDS

    @classmethod
    def __get_pydantic_core_schema__(cls, source, handler):
        return handler.generate_schema(T.TargetUnion)

    @classmethod
    def validate(cls, data: dict):
        """A ``[target]`` table validated to its kind's model (a one-line SpecError if bad)."""
        try:
            return Spec.model_validate({"target": data}).target
        except ValidationError as err:
            raise SpecError(_format_validation_error(err, "")) from None


class RunSpec(_Section):
    """Time span, sampling and outputs of a run."""

    t_end_bar: Optional[float] = None  # end time in t̄ = t v_0/H; None: the scenario's default
    t_end: Optional[float] = None  # end time in seconds (an alternative to t_end_bar)
    # "pulse": p_0 for ε_s H/v_0, no discs (validation); "impulse": no discs, the structure
    # starts with target.initial_velocity (a beam)
    load: Literal["sand", "pulse", "impulse"] = "sand"
    dt: Optional[float] = None  # s; None: min(t_e × dt_fraction, FE stability × safety)
    dt_fraction: float = 0.1  # of t_e (the paper's t_e/10)
    fe_safety: float = 0.5  # of the FE stability limit
    sample_every: Optional[int] = None  # steps between history samples; None: ~2000 samples
    frames: int = 0
    checkpoint_every: Optional[int] = None
    # plausibility limits (sandslug.plausible): None gives MAX_PARTICLES, MAX_ELEMENTS
    max_particles: Optional[int] = None
    max_elements: Optional[int] = None
    threads: Optional[int] = None  # numba threads inside a run; None: all cores

    @field_validator("threads")
    @classmethod
    def _threads(cls, v):
        if v is not None and v < 1:
            raise ValueError(f"must be an integer >= 1, got {v!r}")
        return v

    @field_validator("t_end_bar", "t_end", "dt", "dt_fraction", "fe_safety")
    @classmethod
    def _pos(cls, v):
        return positive(v)

    @model_validator(mode="after")
    def _one_end(self):
        if self.t_end is not None and self.t_end_bar is not None:
            raise ValueError(f"give run.t_end (s) = {self.t_end!r} or run.t_end_bar = "
                             f"{self.t_end_bar!r}, not both")
        return self

    @field_validator("sample_every", "checkpoint_every", "max_particles", "max_elements")
    @classmethod
    def _posint(cls, v):
        if v is not None and v < 1:
            raise ValueError(f"must be an integer >= 1, got {v!r}")
        return v

    @field_validator("frames")
    @classmethod
    def _frames(cls, v):
        if v < 0:
            raise ValueError(f"must be an integer >= 0, got {v!r}")
        return v

    # --- the sampling policy (every scenario) ---------------------------------------------
    def sample_steps(self, t_end: float, dt: float) -> int:
        """Steps between history samples at a fixed dt: ``sample_every``, or about
        :data:`DEFAULT_SAMPLES` samples over ``t_end``."""
        n_total = int(math.ceil(t_end / dt - 1e-9))
        return self.sample_every or max(1, n_total // DEFAULT_SAMPLES)

    def sample_interval(self, t_end: float, dt: float, adaptive: bool = False) -> float:
        """Δt_s between history samples (s): :meth:`sample_steps` steps of dt; where dt adapts
        during the run (coupled runs), ``sample_every`` steps of the first dt, or
        t_end/:data:`DEFAULT_SAMPLES`."""
        if adaptive:
            return self.sample_every * dt if self.sample_every else t_end / DEFAULT_SAMPLES
        return self.sample_steps(t_end, dt) * dt


class Spec(_Section):
    """A whole scenario."""

    name: str = "custom"
    base: Optional[str] = None
    sand: SandSpec = SandSpec()
    target: TargetSpec = RigidTarget()
    run: RunSpec = RunSpec()


# ------------------------------------------------------------------------------------------
# Loading
# ------------------------------------------------------------------------------------------

_SECTIONS = {"sand": SandSpec, "target": TargetSpec, "run": RunSpec}


def _nearest(name: str, valid) -> str:
    m = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f" (did you mean {m[0]!r}?)" if m else f" (valid: {', '.join(sorted(valid))})"


def _format_validation_error(err: ValidationError, source: str) -> str:
    e = err.errors()[0]
    loc = [str(x) for x in e["loc"]]
    typ = e["type"]
    where = f" in {source}" if source else ""
    kind = loc.pop(1) if len(loc) > 1 and loc[0] == "target" and loc[1] in T.TARGETS else None
    if typ == "target_kind":  # the union's discriminator: no such kind
        inp = e.get("input")
        if isinstance(inp, dict):
            return f"[target].kind = {inp.get('kind')!r}{where}: valid kinds: {', '.join(T.KINDS)}"
        return (f"[target] = {inp!r}{where}: must be a table whose kind is one of "
                f"{', '.join(T.KINDS)}")
    if typ == "extra_forbidden":
        key = loc[-1]
        section = loc[0] if len(loc) > 1 else None
        if kind is not None:  # a key of [target]: the nearest of that kind's keys
            others = [k for k in T.kinds_with(key) if k != kind]
            also = f"; {key!r} is a key of {', '.join(others)} targets" if others else ""
            return (f"unknown key [target].{key} for kind {kind!r}{where}"
                    f"{_nearest(key, T.TARGETS[kind].model_fields)}{also}")
        valid = _SECTIONS[section].model_fields if section in _SECTIONS else Spec.model_fields
        label = f"[{section}].{key}" if section else key
        return f"unknown key {label}{where}{_nearest(key, valid)}"
    label = f"[{loc[0]}].{'.'.join(loc[1:])}" if len(loc) > 1 else (loc[0] if loc else "spec")
    msg = e["msg"].removeprefix("Value error, ")
    if "input" in e and typ not in ("value_error",) and not isinstance(e["input"], dict):
        return f"{label} = {e['input']!r}{where}: {msg}"
    return f"{label}{where}: {msg}"


def preset_dict(name: str) -> dict:
    """The raw TOML dict of a shipped preset."""
    if name not in PRESET_NAMES:
        raise SpecError(f"unknown preset {name!r}; valid: {', '.join(PRESET_NAMES)}", "preset")
    text = resources.files("sandslug.presets").joinpath(f"{name}.toml").read_text()
    return tomllib.loads(text)


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _sand_of(data: dict) -> SandSpec | None:
    """The ``[sand]`` of a (lower) layer, validated; None where it does not validate."""
    try:
        return SandSpec.model_validate(data.get("sand", {}))
    except ValidationError:
        return None


def _merge_spec(base: dict, over: dict) -> dict:
    """``over`` (a layer: a spec file on its ``base``, or the command line's overrides) on
    ``base`` key by key. Where ``over`` changes the target's kind, only the keys of ``base``'s
    ``[target]`` that the new kind takes are kept; where it keeps the kind, the kind's
    :meth:`~sandslug.targets.base.Target.rebase` lets ``over``'s keys replace an
    alternative set of ``base``'s (a plate's dimensions replace its groups and vice versa)."""
    bt, ot = base.get("target"), over.get("target")
    if isinstance(bt, dict) and isinstance(ot, dict):
        kind = ot.get("kind", bt.get("kind", T.DEFAULT_KIND))
        if kind != bt.get("kind", T.DEFAULT_KIND):
            base = {**base, "target": T.carry_over(bt, kind)}
        elif isinstance(kind, str) and kind in T.TARGETS:
            base = {**base, "target": T.TARGETS[kind].rebase(bt, ot, _sand_of(base))}
    return _merge(base, over)


def _resolve_base(data: dict, seen: tuple = ()) -> dict:
    base = data.get("base")
    if base is None:
        return data
    if not isinstance(base, str):
        raise SpecError(f"base = {base!r} must be a preset name; valid: {', '.join(PRESET_NAMES)}", "base")
    if base in seen:
        raise SpecError(f"base = {base!r} refers to itself", "base")
    parent = _resolve_base(preset_dict(base), seen + (base,))
    merged = _merge_spec(parent, {k: v for k, v in data.items() if k != "base"})
    merged["base"] = base
    if "name" not in data:  # not the base's name: a based spec is another scenario
        merged.pop("name", None)
    return merged


def spec_from_dict(data: dict, source: str = "") -> Spec:
    """Validate a spec dict (with an optional ``base``) into a :class:`Spec`."""
    if not isinstance(data, dict):
        raise SpecError(f"a spec must be a table, got {type(data).__name__}")
    data = _resolve_base(data)
    try:
        return Spec.model_validate(data)
    except ValidationError as err:
        raise SpecError(_format_validation_error(err, source)) from None


def read_toml(path: str | Path, what: str = "spec") -> dict:
    """A TOML file as a dict; a missing, unreadable or malformed file is a one-line SpecError
    (the TOML parser's message names the line)."""
    p = Path(path)
    if not p.exists():
        raise SpecError(f"{what} file {str(p)!r} does not exist", what)
    if not p.is_file():
        raise SpecError(f"{what} file {str(p)!r} is not a file", what)
    try:
        return tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as err:
        raise SpecError(f"{p}: malformed TOML: {err}", what) from None
    except UnicodeDecodeError:
        raise SpecError(f"{p}: not a UTF-8 text file", what) from None


def load_spec_file(path: str | Path) -> Spec:
    """The spec of a TOML file; without a ``name`` it is named by the file's stem."""
    data = read_toml(path, "spec")
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(path).stem, **data}
    return spec_from_dict(data, source=str(path))


def load_preset(name: str) -> Spec:
    return spec_from_dict({"base": name, "name": name}, source=f"preset {name}")


def given_dict(spec: Spec) -> dict:
    """``spec`` as a dict whose ``[target]`` holds only the keys it was given (a later layer
    merges onto these: values that a default or the core-materials library filled in are
    filled again, from the merged keys)."""
    data = spec.model_dump(exclude_none=True)
    data["target"] = spec.target.given()
    return data


def with_overrides(spec: Spec, overrides: dict[str, dict[str, Any]]) -> Spec:
    """A copy of ``spec`` with ``{"section": {"key": value}}`` overrides (one layer),
    re-validated."""
    data = _merge_spec(given_dict(spec), overrides)
    data.pop("base", None)
    try:
        return Spec.model_validate(data)
    except ValidationError as err:
        raise SpecError(_format_validation_error(err, "")) from None
