"""The explicit finite-element engine (paper §3.1–3.2): blocks and buffer plates in plane strain.

Plain numbers and arrays in, arrays out: nothing here reads a spec (``sandslug.scenarios`` builds
the mesh, materials and supports from one). Public API (see docs/theory/fe.md):

* :func:`init_state` (→ :class:`FEState`), :func:`stable_dt`, :func:`internal_forces`,
  :func:`step` (advance with external nodal forces), :func:`energies`, :func:`momentum`;
* mesh and materials: :func:`structured_mesh`, :class:`Layer`, :func:`elastic`, :func:`foam`,
  :func:`j2`;
  supports as a per-node, per-dof mask: :func:`make_supports`, :class:`Supports` (``hold``);
* the kernels (``solver.advance``, ``solver.critical_dt``; ``solver.advance_with`` with the
  laws' constants and ``solver.scratch``'s work arrays made once, for a caller that steps one
  step at a time) take
  :class:`arrays.FEArrays` and :class:`arrays.FEModelArrays`; the element loop's CST pieces are in ``cst.py``, the
  selectively integrated quadrilateral (``structured_mesh(..., element="quad")``) in ``quad.py``;
* constitutive laws, one module each behind one interface, and how to add one:
  :mod:`sandslug.fe.constitutive`.
"""

from .materials import elastic, foam, j2
from .mesh import Layer, Mesh, structured_mesh
from .solver import (
    FEModel, FEState, energies, init_state, internal_forces, kinetic_energy, momentum, stable_dt,
    step,
)
from .supports import Supports, make_supports

__all__ = [
    "elastic", "foam", "j2", "Layer", "Mesh", "structured_mesh", "FEModel", "FEState",
    "energies", "init_state", "internal_forces", "kinetic_energy", "momentum", "stable_dt", "step",
    "Supports", "make_supports",
]
