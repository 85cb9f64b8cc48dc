"""What a simulation engine hands back to the pipeline (diagnostics and outputs live elsewhere).

Engines (``sandslug.dem``, ``sandslug.fe``, the coupled loop) fill a :class:`SimResult` with
*dimensional* samples; :mod:`sandslug.diagnostics` normalises them and derives I_t^max, I_t^avg …,
:mod:`sandslug.outputs` writes the files of docs/contracts.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

# progress(t_now, t_end) is called between chunks of steps (never inside a kernel).
Progress = Optional[Callable[[float, float], None]]


@dataclass
class Frame:
    """One snapshot for plots and ParaView."""

    t: float
    disc_x: Optional[np.ndarray] = None  # (N, 2) positions, m
    disc_v: Optional[np.ndarray] = None  # (N, 2) velocities, m/s
    disc_r: Optional[np.ndarray] = None  # (N,) radii, m
    nodes: Optional[np.ndarray] = None  # (Nn, 2) current node positions, m
    node_v: Optional[np.ndarray] = None  # (Nn, 2)
    triangles: Optional[np.ndarray] = None  # (Ne, 3) int
    cell_data: dict = field(default_factory=dict)  # name -> (Ne,) or (Ne, k) arrays
    quads: Optional[np.ndarray] = None  # (Nq, 4) int, a quadrilateral mesh (then no triangles)
    hexes: Optional[np.ndarray] = None  # (Nh, 8) int, a 3D hexahedral mesh (nodes (Nn, 3))
    picture: Optional["Frame"] = None  # a 2D frame to draw instead (a 3D mesh's section)
    # the structure the scenario built: its undeformed nodes (Nn, 2 or 3) and a material id per cell
    reference: Optional[np.ndarray] = None
    cell_material: Optional[np.ndarray] = None

    def cells(self) -> tuple[str, np.ndarray]:
        """(VTK cell type, connectivity) of the structure's mesh."""
        if self.hexes is not None:
            return "hexahedron", np.asarray(self.hexes)
        if self.quads is not None:
            return "quad", np.asarray(self.quads)
        return "triangle", np.asarray(self.triangles)

    def plot_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """(triangles, the cell each belongs to) for a triangle plot: a quad as two."""
        if self.quads is None:
            tri = np.asarray(self.triangles)
            return tri, np.arange(len(tri))
        q = np.asarray(self.quads)
        tri = np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
        return tri, np.concatenate([np.arange(len(q))] * 2)


@dataclass
class SimResult:
    """Samples of one run, SI units.

    ``history`` holds at least ``t`` (s), ``p_f`` (Pa, Eq. 3.15: the sand's force on the target's
    face per unit width), ``p_t`` (Pa, the foundation reaction per unit width), ``I_t`` (Pa s,
    Eq. 3.16, the time integral of p_t) and ``eps_c`` (core compression Δc/c; 0 without a core).
    Engines may add columns (energies, momenta, wall impulses …); all columns share ``t``.
    ``info`` holds scalars: ``n_particles``, ``n_elements``, ``n_steps``, ``dt``,
    ``momentum_balance_error`` and anything engine-specific (``t_e``, ``dt_fe_stable`` …).
    """

    history: dict[str, np.ndarray]
    info: dict
    frames: list[Frame] = field(default_factory=list)
    stopped_early: bool = False
    # variables of more than one dimension for history.nc: name -> dict(dims=("t", "r"),
    # coords={"r": (values, units, long_name)}, data, units, long_name) (3D: the footprint)
    fields: dict = field(default_factory=dict)
