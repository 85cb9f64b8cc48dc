"""The explicit finite-element engine (paper §3.1–3.2): blocks and buffer plates in plane strain.

Public API (see docs/theory/fe.md):

* :func:`build_model` (spec → :class:`FEModel`), :func:`init_state` (→ :class:`FEState`),
  :func:`stable_dt`, :func:`internal_forces`, :func:`step` (advance with external nodal forces),
  :func:`energies`, :func:`momentum`;
* :func:`run_pulse` (spec → :class:`~sandslug.result.SimResult`) for ``run.load = "pulse"``;
* mesh and materials: :func:`structured_mesh`, :class:`Layer`, :func:`elastic`, :func:`foam`,
  :func:`make_supports`, :func:`pressure_weights`, :func:`core_compression`.
"""

from .materials import elastic, foam
from .mesh import Layer, Mesh, structured_mesh
from .pulse import (
    build_model, core_compression, default_lateral_size, pressure_weights, resolve_dt, run_pulse,
)
from .solver import (
    FEModel, FEState, energies, init_state, internal_forces, kinetic_energy, momentum, stable_dt,
    step,
)
from .supports import Supports, make_supports

__all__ = [
    "elastic", "foam", "Layer", "Mesh", "structured_mesh", "build_model", "core_compression",
    "default_lateral_size", "pressure_weights", "resolve_dt", "run_pulse", "FEModel", "FEState",
    "energies", "init_state", "internal_forces", "kinetic_energy", "momentum", "stable_dt", "step",
    "Supports", "make_supports",
]
