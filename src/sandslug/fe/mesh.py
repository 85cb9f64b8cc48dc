"""Structured plane-strain meshes of blocks and buffer plates (paper §3.2).

The structure occupies 0 ≤ x_1 ≤ W, 0 ≤ x_2 ≤ T with the rigid foundation at x_2 = 0 and the
loaded (sand-facing) surface at x_2 = T; the slug travels in −x_2. Each layer of the stack (from
the foundation up: the core then the face sheet of a buffer plate, or the single block) is cut
into ``n`` equal rows of quadrilaterals, and each quadrilateral into four constant-strain
triangles by its diagonals (a centre node), as in the paper (``element="cst"``), or kept as one
4-node quadrilateral with selective integration (``element="quad"``, corner nodes only:
:mod:`sandslug.fe.quad`, for structures that bend). Layers share their interface nodes, so the
mesh is conforming at the face/core interface.

Per-point arrays (the stresses and histories of ``FEState``) have :attr:`Mesh.n_points` rows: one
per triangle, or one per Gauss point of a quad (row 4q + g); :attr:`Mesh.point_element` and
:attr:`Mesh.point_mat` map a row to its element and material.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import SandslugError
from . import quad as _quad


ELEMENTS = ("cst", "quad")

_NO_QUADS = np.zeros((0, 4), dtype=np.int64)


# Rows from the loading time (docs/validation_fe.md, "Dispersion"). A lumped-mass CST mesh of rows h
# is a dispersive lattice, ω ≈ c k (1 − (kh)²/24): a load edge that has crossed a layer of thickness
# L rings over the Airy width w = (L h²/8)^{1/3} behind it, and the momentum that a load lasting t
# (length λ = c t) transmits through a foundation contact is off by ≈ 0.4 w/λ (measured: the
# c_b/H = 50 block at 40, 160 and 640 rows). DISPERSION_WIDTH is the w/λ allowed.
DISPERSION_WIDTH = 0.02  # ≈ 0.8 % on the transmitted momentum


def dispersion_rows(thickness: float, wave_speed: float, t_load: float,
                    width: float = DISPERSION_WIDTH) -> int:
    """The fewest rows through a layer (``thickness``, P-wave speed ``wave_speed``) for which a
    load lasting ``t_load`` crosses it with its edges dispersed over at most ``width`` of its
    length: h ≤ √(8 (width c t_load)³ / thickness)."""
    if not (thickness > 0 and wave_speed > 0 and t_load > 0):
        return 1
    h_max = math.sqrt(8.0 * (width * wave_speed * t_load) ** 3 / thickness)
    return max(1, int(math.ceil(thickness / h_max - 1e-9)))


@dataclass(frozen=True)
class Layer:
    """One layer of the stack: thickness (m), rows of quads through it, material id, and its
    role in the structure ("core", "face", "back_face" …: what code asks for by name instead
    of by position; "" where none is needed)."""

    thickness: float
    rows: int
    material: int
    role: str = ""


@dataclass
class Mesh:
    """Nodes, triangles and the node sets the supports and the sand contact need.

    ``x``: (Nn, 2) initial node coordinates (m); ``tri``: (Ne, 3) node indices, counter-clockwise
    (empty (0, 3) for a quad mesh); ``quad``: (Nq, 4) node indices of the quadrilaterals,
    counter-clockwise (empty (0, 4) for a triangle mesh); ``mat``: material id per element (Ne
    or Nq); ``top_segments``: (Ns, 2) node pairs of the loaded
    surface ordered from x_1 = 0 to W (each pair left→right, so the outward normal is +x_2);
    ``bottom_nodes``: nodes on x_2 = 0 ordered in x_1; ``left_nodes`` / ``right_nodes``: nodes on
    x_1 = 0 / W; ``interfaces``: for each internal layer boundary (from the bottom), the ordered
    node indices on it; ``width`` W, ``height`` T, ``layers``.
    """

    x: np.ndarray
    tri: np.ndarray
    mat: np.ndarray
    top_segments: np.ndarray
    top_nodes: np.ndarray
    bottom_nodes: np.ndarray
    left_nodes: np.ndarray
    right_nodes: np.ndarray
    interfaces: list = field(default_factory=list)
    width: float = 0.0
    height: float = 0.0
    layers: tuple = ()
    n_columns: int = 0
    quad: np.ndarray = field(default_factory=lambda: _NO_QUADS.copy())

    @property
    def n_nodes(self) -> int:
        return self.x.shape[0]

    def layer_bounds(self, role: str) -> tuple[np.ndarray, np.ndarray] | None:
        """(the nodes under, the nodes over) the layer of ``role`` (:class:`Layer`): the bottom
        nodes or the interface below it, the interface above it or the top nodes; None where
        no layer has that role."""
        roles = [ly.role for ly in self.layers]
        if role not in roles:
            return None
        i = roles.index(role)
        bounds = [self.bottom_nodes, *self.interfaces, self.top_nodes]
        return bounds[i], bounds[i + 1]

    @property
    def is_quad(self) -> bool:
        return self.quad.shape[0] > 0

    @property
    def n_elements(self) -> int:
        return self.quad.shape[0] if self.is_quad else self.tri.shape[0]

    @property
    def n_points(self) -> int:
        """Rows of the per-point arrays: Ne triangles, or 4 Nq Gauss points (row 4q + g)."""
        return 4 * self.quad.shape[0] if self.is_quad else self.tri.shape[0]

    @property
    def point_element(self) -> np.ndarray:
        """(n_points,) the element of each per-point row."""
        if self.is_quad:
            return np.repeat(np.arange(self.quad.shape[0], dtype=np.int64), 4)
        return np.arange(self.tri.shape[0], dtype=np.int64)

    @property
    def point_mat(self) -> np.ndarray:
        """(n_points,) the material id of each per-point row."""
        return self.mat[self.point_element]

    @property
    def elements(self) -> np.ndarray:
        """The element connectivity: ``quad`` of a quad mesh, else ``tri``."""
        return self.quad if self.is_quad else self.tri

    def element_areas(self, x: np.ndarray | None = None) -> np.ndarray:
        """(n_elements,) signed areas on ``x`` (default the initial nodes)."""
        xx = self.x if x is None else x
        if self.is_quad:
            p = [xx[self.quad[:, j]] for j in range(4)]
            return 0.5 * ((p[2][:, 0] - p[0][:, 0]) * (p[3][:, 1] - p[1][:, 1])
                          - (p[3][:, 0] - p[1][:, 0]) * (p[2][:, 1] - p[0][:, 1]))
        a, b, c = xx[self.tri[:, 0]], xx[self.tri[:, 1]], xx[self.tri[:, 2]]
        return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))

    def point_areas(self, x: np.ndarray | None = None) -> np.ndarray:
        """(n_points,) the area of each per-point row on ``x``: the triangle's, or a quad's
        det J_g (Gauss weight 1; the four sum to the quad's area)."""
        if not self.is_quad:
            return self.element_areas(x)
        xx = np.ascontiguousarray(self.x if x is None else x, dtype=np.float64)
        out = np.empty(self.n_points)
        _quad.point_areas(xx, self.quad, out)
        return out


def structured_mesh(width: float, layers: list[Layer], lateral_size: float,
                    element: str = "cst") -> Mesh:
    """A stack of layers on 0 ≤ x_1 ≤ width: each quad split into four triangles
    (``element="cst"``) or kept as a selectively integrated quadrilateral (``"quad"``).

    ``lateral_size`` is rounded to an integer number of columns (at least one). The node sets
    (top, bottom, left, right, interfaces) are the same node indices for both elements (the corner
    nodes come first; the CST mesh appends its centre nodes).
    """
    if element not in ELEMENTS:
        raise SandslugError(f"element = {element!r}; valid: {', '.join(ELEMENTS)}", "element")
    if not (math.isfinite(width) and width > 0):
        raise SandslugError(f"mesh width = {width!r} must be > 0", "width")
    if not (math.isfinite(lateral_size) and lateral_size > 0):
        raise SandslugError(f"lateral_size = {lateral_size!r} must be > 0", "lateral_size")
    if not layers:
        raise SandslugError("a mesh needs at least one layer", "layers")
    for ly in layers:
        if not (ly.thickness > 0 and ly.rows >= 1):
            raise SandslugError(f"bad layer {ly!r}: thickness > 0 and rows >= 1 needed", "layers")
    nx = max(1, int(round(width / lateral_size)))
    # corner-node rows (x_2 levels)
    y_levels = [0.0]
    row_mat = []
    interface_rows = []
    for k, ly in enumerate(layers):
        y0 = y_levels[-1]
        for r in range(1, ly.rows + 1):
            y_levels.append(y0 + ly.thickness * r / ly.rows)
            row_mat.append(ly.material)
        if k < len(layers) - 1:
            interface_rows.append(len(y_levels) - 1)
    ny = len(row_mat)
    xs = np.linspace(0.0, width, nx + 1)
    ys = np.asarray(y_levels)
    n_corner = (nx + 1) * (ny + 1)
    corner = np.empty((n_corner, 2))
    corner[:, 0] = np.tile(xs, ny + 1)
    corner[:, 1] = np.repeat(ys, nx + 1)
    cx = 0.5 * (xs[:-1] + xs[1:])
    cy = 0.5 * (ys[:-1] + ys[1:])
    centre = np.empty((nx * ny, 2))
    centre[:, 0] = np.tile(cx, ny)
    centre[:, 1] = np.repeat(cy, nx)

    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    i = i.ravel()
    j = j.ravel()
    n00 = j * (nx + 1) + i
    n10 = n00 + 1
    n01 = n00 + (nx + 1)
    n11 = n01 + 1
    sets = _node_sets(nx, ny, interface_rows)
    if element == "quad":
        quad = np.stack([n00, n10, n11, n01], axis=1).astype(np.int64)
        return Mesh(
            x=corner, tri=np.zeros((0, 3), dtype=np.int64),
            mat=np.asarray(row_mat, dtype=np.int64)[j], **sets, width=float(width),
            height=float(ys[-1]), layers=tuple(layers), n_columns=nx, quad=quad,
        )
    x = np.vstack([corner, centre])
    nc = n_corner + j * nx + i
    # four counter-clockwise triangles per quad: bottom, right, top, left
    tri = np.empty((nx * ny, 4, 3), dtype=np.int64)
    tri[:, 0] = np.stack([n00, n10, nc], axis=1)
    tri[:, 1] = np.stack([n10, n11, nc], axis=1)
    tri[:, 2] = np.stack([n11, n01, nc], axis=1)
    tri[:, 3] = np.stack([n01, n00, nc], axis=1)
    tri = tri.reshape(-1, 3)
    mat = np.repeat(np.asarray(row_mat, dtype=np.int64)[j], 4)
    return Mesh(
        x=x, tri=tri, mat=mat, **sets, width=float(width), height=float(ys[-1]),
        layers=tuple(layers), n_columns=nx,
    )


def _node_sets(nx: int, ny: int, interface_rows: list) -> dict:
    """The corner-node sets of an nx × ny structured mesh (the same for both elements)."""
    top = ny * (nx + 1) + np.arange(nx + 1)
    bottom = np.arange(nx + 1)
    left = np.arange(ny + 1) * (nx + 1)
    right = left + nx
    segs = np.stack([top[:-1], top[1:]], axis=1)
    interfaces = [r * (nx + 1) + np.arange(nx + 1) for r in interface_rows]
    return dict(top_segments=segs, top_nodes=top, bottom_nodes=bottom, left_nodes=left,
                right_nodes=right, interfaces=interfaces)
