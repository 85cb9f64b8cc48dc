"""Target kinds: one module per kind, found by this registry (``sandslug/targets/``).

A kind is one class, a subclass of :class:`~.base.Target` (no FE structure: ``rigid.py``) or of
:class:`~.structure.StructureTarget` (an FE structure: ``block.py``, ``plate.py``, ``beam.py``),
that holds everything about that kind — nothing outside this package asks which kind a target
is (``tests/test_architecture.py`` scans for ``kind ==`` and ``getattr`` probes):

* its ``[target]`` fields (a pydantic model; ``sandslug.spec`` makes the union of the kinds,
  discriminated on ``kind``, so a wrong key names the nearest key of *that* kind);
* its structure: :meth:`layers` (the stack from x_2 = 0 up, each ``fe.mesh.Layer`` named by its
  role: ``"core"`` for a crushable core, whichever layer it is), :meth:`materials`,
  :meth:`supports`, hence :meth:`build_model`; :meth:`transit_time` from its layers;
* what a run measures on it: :meth:`core_compression` (ε_c of the layer whose role is
  ``"core"``; a beam's at mid-span), :meth:`probes` and :meth:`probe_values`,
  :meth:`core_elements`; where the slug meets it (:meth:`loaded_width`, :meth:`slug_origin`,
  :meth:`disc_lateral`, :meth:`span_range`); an impulse's :meth:`impulse_velocity`;
* its scales (:meth:`scales`: p_0, I_0, H/v_0, ε_D or None), :meth:`default_t_end` (from its
  layers and materials: no model needs building), :meth:`areal_mass`, :meth:`stroke`;
* its checks (:meth:`checks`: warnings), :meth:`hardening_note` (a core's E_t beyond ε_D), and
  its lumped-model answer (:meth:`lumped`, :meth:`lumped_plate`: plates; None elsewhere);
* the command-line options it takes: a field of the kind (``--attachment`` for FE targets,
  ``--cb-over-H`` for blocks), set through :meth:`override`.

The defaults live in ``base.py`` (a target without a structure) and ``structure.py`` (an FE
structure on the foundation); a kind overrides where it differs.

Adding a kind (e.g. a 3D plate): write ``sandslug/targets/NAME.py`` with ::

    from .structure import StructureTarget

    class Plate3DTarget(StructureTarget):
        kind: Literal["plate-3d"] = "plate-3d"
        ...                                # its fields and validators
        def layers(self, sand): ...        # and materials/supports/scales/checks where they differ

and a preset ``presets/<name>.toml`` with ``[target] kind = "plate-3d"``. Nothing else: this
registry imports every module of the package (but ``base``, ``structure``, ``core`` and ``_*``)
and collects each Target subclass defined there whose ``kind`` has a string default (one module
may hold several kinds); the spec's union, the messages that list kinds, sweeps' keys, the tests'
kinds and the scenarios follow from it, and ``sandslug.spec.PRESET_NAMES`` lists every
``presets/*.toml``. Supports other than §3.2's (a clamped end) come from overriding
:meth:`supports` (``Supports.hold`` holds any node's dofs); a kind whose end time is not set by
the slug overrides :meth:`default_t_end`.

A kind whose keys come in alternative sets (the plate: by groups or by dimensions) says in
:meth:`~.base.Target.rebase` how a layer of a spec (its ``base``, the file, the command line)
replaces the set of the layer below; :meth:`~.base.Target.given` is what a later layer merges
onto (the keys given, not those filled by defaults or by the core-materials library).

Layering (docs/architecture.md): this package lies below :mod:`sandslug.spec` and the scenarios
and imports only ``params``, ``errors``, ``lumped``, ``library``, ``fe`` and pydantic, so the
schema composes the kinds' fields and the scenarios use their structures without an arrow back
up. (It was ``sandslug.scenarios.targets`` until issue 25.)
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Annotated, Union

from pydantic import Discriminator, Tag

from ..errors import SpecError
from .base import Scales, Section, Target  # noqa: F401
from .structure import StructureTarget  # noqa: F401

DEFAULT_KIND = "rigid"  # a [target] table without `kind`
_SHARED = ("base", "structure", "core")  # shared pieces, no kinds


def _discover() -> dict[str, type[Target]]:
    found: dict[str, type[Target]] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_") or info.name in _SHARED:
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        for obj in vars(mod).values():
            if (isinstance(obj, type) and issubclass(obj, Target) and obj.__module__ == mod.__name__
                    and isinstance(obj.model_fields["kind"].default, str)):
                found[obj.model_fields["kind"].default] = obj
    return found


TARGETS: dict[str, type[Target]] = _discover()
KINDS: tuple[str, ...] = tuple(TARGETS)


def _kind_of(v) -> str | None:
    k = v.get("kind", DEFAULT_KIND) if isinstance(v, dict) else getattr(v, "kind", None)
    return k if isinstance(k, str) and k in TARGETS else None


# The [target] schema: the kinds' models, discriminated on `kind` (default "rigid").
TargetUnion = Annotated[
    Union[tuple(Annotated[cls, Tag(kind)] for kind, cls in TARGETS.items())],
    Discriminator(_kind_of, custom_error_type="target_kind",
                  custom_error_message=f"valid kinds: {', '.join(KINDS)}"),
]


def all_fields() -> dict:
    """Every key some kind takes (name → pydantic FieldInfo, the first kind's)."""
    out: dict = {}
    for cls in TARGETS.values():
        for k, f in cls.model_fields.items():
            out.setdefault(k, f)
    return out


def kinds_with(key: str) -> list[str]:
    """The kinds that take the key ``key``."""
    return [k for k, cls in TARGETS.items() if key in cls.model_fields]


def structure_kinds() -> list[str]:
    """The kinds with an FE structure (pulse loads, coupled runs)."""
    return [k for k, cls in TARGETS.items() if cls.has_structure]


def carry_over(table: dict, kind) -> dict:
    """The keys of a ``[target]`` table that a target of ``kind`` also takes (for a spec that
    changes the kind of the one it starts from: the rest belong to the old kind)."""
    cls = TARGETS.get(kind) if isinstance(kind, str) else None
    if cls is None:
        return {}
    return {k: v for k, v in table.items() if k in cls.model_fields and k != "kind"}


def require_structure(target: Target, what: str, key: str = "target.kind") -> Target:
    """``target`` if it has an FE structure, else a one-line error naming the kinds that do."""
    if not target.has_structure:
        raise SpecError(f"{what} needs [target].kind {' or '.join(structure_kinds())}, got "
                            f"{target.kind!r}", key)
    return target


def option_override(target: Target, key: str, value, flag: str) -> dict:
    """The ``[target]`` overrides of a command-line option ``flag`` that sets ``key``; refused
    (naming the kinds that take it) where this kind has no such key."""
    if key not in type(target).model_fields:
        raise SpecError(f"{flag} applies to a {' or '.join(kinds_with(key))} target, not "
                            f"{target.kind!r}", key)
    return target.override(key, value)
