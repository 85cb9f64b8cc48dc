"""Structured hexahedral meshes of plates: circular (an O-grid / butterfly) and square, in layers.

The plate lies in the x_1–x_2 plane with its back (distal) face at x_3 = 0 and its front (struck)
face at x_3 = T; the load travels in −x_3. The plan-view mesh is built on one quarter
(x_1, x_2 ≥ 0) and mirrored on the symmetry planes x_1 = 0 and x_2 = 0 for a ``"half"``
(x_2 ≥ 0) or ``"full"`` model; it is then extruded through the stack of :class:`Layer` s
(from x_3 = 0 up: the back face, the core, the front face, or one layer), each cut into equal
rows of hexes. Layers share their interface nodes (a conforming mesh).

* **circular** (radius R): the butterfly of three patches per quarter, an inner square of side
  ``INNER`` R and two ring patches between its outer edges and the arc, each mapped by
  transfinite (linear) interpolation: no degenerate element, no node on the axis shared by more
  than four quads;
* **square** (side a, centred on the axis): a uniform grid.

Node sets (indices into ``x``): ``rim`` (the outer edge, every level), ``bottom``/``top``
(x_3 = 0 / T), ``sym_x``/``sym_y`` (on the symmetry planes x_1 = 0 / x_2 = 0 of a half or
quarter model), ``interfaces`` (the levels between layers, from the bottom). Hexes are stored
with positive Jacobians (nodes 0–3 counter-clockwise seen from +x_3, 4–7 above them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import SandslugError
from .hex import FACES
from .mesh import Layer

SHAPES = ("circular", "square")
SYMMETRIES = ("full", "half", "quarter")
FACTOR = {"full": 1, "half": 2, "quarter": 4}
INNER = 0.5  # the butterfly's inner square side / R


def _quarter_circle(R: float, n: int, m: int):
    """Plan-view (points (Np, 2), quads (Nq, 4)) of the quarter disc: n divisions along the inner
    square's side (and each half of the arc), m across the ring."""
    s = INNER * R
    pts, quads = [], []

    def patch(P):  # P: (a+1, b+1, 2) grid of points
        base = len(pts)
        a, b = P.shape[0] - 1, P.shape[1] - 1
        pts.extend(P.reshape(-1, 2))
        for i in range(a):
            for j in range(b):
                quads.append([base + i * (b + 1) + j, base + (i + 1) * (b + 1) + j,
                              base + (i + 1) * (b + 1) + j + 1, base + i * (b + 1) + j + 1])

    u = np.linspace(0.0, 1.0, n + 1)
    t = np.linspace(0.0, 1.0, m + 1)
    sq = np.stack(np.meshgrid(s * u, s * u, indexing="ij"), axis=-1)
    patch(sq)
    # the ring patches: inner edge (the square's right or top edge) to the arc, linear in t
    th = 0.25 * math.pi * u
    inner_r = np.stack([np.full_like(u, s), s * u], axis=-1)
    outer_r = R * np.stack([np.cos(th), np.sin(th)], axis=-1)
    patch(inner_r[:, None, :] * (1 - t)[None, :, None] + outer_r[:, None, :] * t[None, :, None])
    inner_t = np.stack([s * u, np.full_like(u, s)], axis=-1)
    outer_t = R * np.stack([np.cos(0.5 * math.pi - th), np.sin(0.5 * math.pi - th)], axis=-1)
    patch(inner_t[:, None, :] * (1 - t)[None, :, None] + outer_t[:, None, :] * t[None, :, None])
    return np.array(pts), np.array(quads, dtype=np.int64)


def _quarter_square(a: float, n: int):
    u = np.linspace(0.0, 0.5 * a, n + 1)
    P = np.stack(np.meshgrid(u, u, indexing="ij"), axis=-1).reshape(-1, 2)
    q = [[i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1]
         for i in range(n) for j in range(n)]
    return P, np.array(q, dtype=np.int64)


def _merge(pts: np.ndarray, quads: np.ndarray, scale: float):
    """Merge coincident points (to 1e-9 of ``scale``); orient every quad counter-clockwise."""
    key = np.round(pts / (1e-9 * scale)).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    P = pts[first]
    Q = inv[quads]
    a = P[Q[:, 0]]
    b = P[Q[:, 1]]
    c = P[Q[:, 2]]
    d = P[Q[:, 3]]
    area = 0.5 * ((c[:, 0] - a[:, 0]) * (d[:, 1] - b[:, 1]) - (d[:, 0] - b[:, 0]) * (c[:, 1] - a[:, 1]))
    Q[area < 0] = Q[area < 0][:, ::-1]
    return P, Q


def _mirror(P: np.ndarray, Q: np.ndarray, axis: int):
    M = P.copy()
    M[:, axis] *= -1.0
    return np.concatenate([P, M]), np.concatenate([Q, Q + len(P)])


@dataclass
class Mesh3D:
    """A layered hex mesh (module docstring). ``x`` (Nn, 3), ``hexes`` (Nh, 8), ``mat`` (Nh,)."""

    x: np.ndarray
    hexes: np.ndarray
    mat: np.ndarray
    layers: list
    shape: str
    size: float  # R (circular) or a (square), m
    symmetry: str
    n_plan: int  # nodes per level
    rim: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sym_x: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sym_y: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    levels: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_nodes(self) -> int:
        return self.x.shape[0]

    @property
    def n_elements(self) -> int:
        return self.hexes.shape[0]

    @property
    def n_points(self) -> int:
        return 8 * self.hexes.shape[0]

    @property
    def factor(self) -> int:
        """The full plate over the model (4 for a quarter)."""
        return FACTOR[self.symmetry]

    @property
    def height(self) -> float:
        return float(self.levels[-1])

    @property
    def point_mat(self) -> np.ndarray:
        return np.repeat(self.mat, 8)

    def level_nodes(self, k: int) -> np.ndarray:
        return np.arange(k * self.n_plan, (k + 1) * self.n_plan)

    @property
    def bottom(self) -> np.ndarray:
        return self.level_nodes(0)

    @property
    def top(self) -> np.ndarray:
        return self.level_nodes(len(self.levels) - 1)

    @property
    def interfaces(self) -> list:
        """Node sets of the levels between layers, from the bottom."""
        out, k = [], 0
        for ly in self.layers[:-1]:
            k += ly.rows
            out.append(self.level_nodes(k))
        return out

    def radius_of(self, nodes) -> np.ndarray:
        return np.hypot(self.x[nodes, 0], self.x[nodes, 1])

    def node_csr(self) -> tuple[np.ndarray, np.ndarray]:
        """(ptr, ref) of every node's (hex, local node) entries, ref = 3 (8h + i), in (h, i)
        order: the fixed order the forces are summed in (hex.gather_forces)."""
        flat = self.hexes.reshape(-1)
        order = np.argsort(flat, kind="stable")
        ptr = np.zeros(self.n_nodes + 1, dtype=np.int64)
        np.add.at(ptr, flat + 1, 1)
        return np.cumsum(ptr), (3 * order).astype(np.int64)

    def surface(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The outer faces: (quads (Nf, 4) node ids counter-clockwise seen from outside, the hex
        each belongs to (Nf,), outward unit normals (Nf, 3) on ``x``); faces on a symmetry plane
        are outer faces too (the coupling skips them by their normal)."""
        faces = self.hexes[:, FACES].reshape(-1, 4)
        owner = np.repeat(np.arange(self.n_elements), 6)
        key = np.sort(faces, axis=1)
        _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        outer = cnt[inv.reshape(-1)] == 1
        q = faces[outer]
        p = self.x
        n = np.cross(p[q[:, 2]] - p[q[:, 0]], p[q[:, 3]] - p[q[:, 1]])
        n /= np.linalg.norm(n, axis=1)[:, None]
        return q, owner[outer], n


def plate_mesh(shape: str, size: float, layers: list, h_plan: float,
               symmetry: str = "quarter") -> Mesh3D:
    """The hex mesh of a plate (module docstring): ``shape`` circular (``size`` = R) or square
    (``size`` = a), plan-view elements of about ``h_plan``, ``layers`` from x_3 = 0 up."""
    if shape not in SHAPES:
        raise SandslugError(f"shape = {shape!r}; valid: {', '.join(SHAPES)}", "shape")
    if symmetry not in SYMMETRIES:
        raise SandslugError(f"symmetry = {symmetry!r}; valid: {', '.join(SYMMETRIES)}",
                            "symmetry")
    if not (size > 0 and h_plan > 0) or not layers:
        raise SandslugError("a plate mesh needs size > 0, h_plan > 0 and at least one layer",
                            "mesh")
    if shape == "circular":
        n = max(2, int(math.ceil(INNER * size / h_plan)))
        m = max(2, int(math.ceil((1.0 - INNER) * size / h_plan)))
        P, Q = _quarter_circle(size, n, m)
    else:
        n = max(2, int(math.ceil(0.5 * size / h_plan)))
        P, Q = _quarter_square(size, n)
    P, Q = _merge(P, Q, size)
    if symmetry in ("half", "full"):
        P, Q = _merge(*_mirror(P, Q, 0), size)
    if symmetry == "full":
        P, Q = _merge(*_mirror(P, Q, 1), size)
    z = [0.0]
    mats = []
    for ly in layers:
        for r in range(ly.rows):
            z.append(z[-1] + ly.thickness / ly.rows)
            mats.append(ly.material)
    z = np.array(z)
    npl = len(P)
    x = np.concatenate([np.column_stack([P, np.full(npl, zk)]) for zk in z])
    hexes = np.concatenate([np.column_stack([Q + k * npl, Q + (k + 1) * npl])
                            for k in range(len(z) - 1)])
    mat = np.repeat(np.array(mats, dtype=np.int64), len(Q))
    tol = 1e-9 * size
    if shape == "circular":
        rim2 = np.flatnonzero(np.hypot(P[:, 0], P[:, 1]) >= size * (1 - 1e-9))
    else:
        rim2 = np.flatnonzero(np.maximum(np.abs(P[:, 0]), np.abs(P[:, 1])) >= 0.5 * size - tol)
    levels = np.arange(len(z))[:, None] * npl
    sx = np.flatnonzero(np.abs(P[:, 0]) < tol) if symmetry == "quarter" else np.zeros(0, np.int64)
    sy = np.flatnonzero(np.abs(P[:, 1]) < tol) if symmetry != "full" else np.zeros(0, np.int64)
    return Mesh3D(x=x, hexes=hexes.astype(np.int64), mat=mat, layers=list(layers), shape=shape,
                  size=float(size), symmetry=symmetry, n_plan=npl,
                  rim=(levels + rim2[None, :]).reshape(-1),
                  sym_x=(levels + sx[None, :]).reshape(-1),
                  sym_y=(levels + sy[None, :]).reshape(-1), levels=z)


__all__ = ["Layer", "Mesh3D", "plate_mesh", "SHAPES", "SYMMETRIES"]
