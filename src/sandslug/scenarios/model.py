"""A spec's structure and end time: what every scenario with an FE structure starts from.

The target (:mod:`sandslug.targets`) builds its own mesh, materials and supports against the
spec's ``[sand]``; the scenario that builds the model hands it on (to its stepper and the
frames it takes), so nothing above rebuilds it from the spec.
"""

from __future__ import annotations

from ..targets import require_structure


def build_model(spec, attachment: str | None = None, lateral_size: float | None = None):
    """The FE model of ``spec.target`` against ``spec.sand`` (kinds with a structure)."""
    t = require_structure(spec.target, "an FE model")
    return t.build_model(spec.sand, attachment, lateral_size)


def end_time(spec, load: str) -> float:
    """t_end of a run: ``run.t_end`` (s), ``run.t_end_bar`` H/v_0, or the target's default for
    ``load`` (:meth:`sandslug.targets.base.Target.default_t_end`)."""
    if spec.run.t_end is not None:
        return spec.run.t_end
    if spec.run.t_end_bar is not None:
        return spec.run.t_end_bar * spec.sand.time_unit
    return spec.target.default_t_end(spec.sand, load)
