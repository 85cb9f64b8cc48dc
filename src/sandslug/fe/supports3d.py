"""The 3D solver's supports: per-node, per-dof masks (the 2D :mod:`.supports`' sibling) and the
plate's edge, symmetry planes and foundation (:func:`plate_supports`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SandslugError
from .mesh3d import Mesh3D


@dataclass
class Supports3D:
    """Per-node, per-dof supports: ``fixed`` (Nn, 3) int8 (1: v_d = 0), ``contact`` (Nn,) int8
    (1: compression-only contact with x_3 = 0, the unattached foundation); ``attachment`` names
    the foundation's kind for the outputs."""

    fixed: np.ndarray
    contact: np.ndarray
    attachment: str = "free"

    @classmethod
    def free(cls, n_nodes: int) -> "Supports3D":
        return cls(np.zeros((n_nodes, 3), dtype=np.int8), np.zeros(n_nodes, dtype=np.int8))

    def hold(self, nodes, dofs=(0, 1, 2)) -> "Supports3D":
        """Hold the dofs ``dofs`` (0, 1, 2: u_1, u_2, u_3) of ``nodes``; returns self."""
        nodes = np.asarray(nodes, dtype=np.int64)
        for d in np.atleast_1d(dofs):
            if d not in (0, 1, 2):
                raise SandslugError(f"dof = {d!r}; valid: 0, 1, 2 (u_1, u_2, u_3)", "supports")
            self.fixed[nodes, int(d)] = 1
        return self


def plate_supports(mesh: Mesh3D, edge: str = "clamped", foundation: str | None = None) -> Supports3D:
    """The symmetry planes (u_1 = 0 on x_1 = 0, u_2 = 0 on x_2 = 0 of a half or quarter model),
    then the edge: ``"clamped"`` (every dof of the rim's nodes held), ``"simple"`` (u_3 of the
    rim's nodes, the in-plane dofs of its mid-thickness nodes: a pin on the mid-plane that lets
    the edge rotate), ``"free"``; and ``foundation`` ``"attached"`` (u_3 = 0 on x_3 = 0),
    ``"unattached"`` (compression-only x_3 ≥ 0) or None."""
    s = Supports3D.free(mesh.n_nodes)
    s.hold(mesh.sym_x, 0)
    s.hold(mesh.sym_y, 1)
    if edge == "clamped":
        s.hold(mesh.rim, (0, 1, 2))
    elif edge == "simple":
        s.hold(mesh.rim, 2)
        zmid = 0.5 * mesh.height
        lev = int(np.argmin(np.abs(mesh.levels - zmid)))
        mid = mesh.rim[(mesh.rim >= lev * mesh.n_plan) & (mesh.rim < (lev + 1) * mesh.n_plan)]
        s.hold(mid, (0, 1))
    elif edge != "free":
        raise SandslugError(f"edge = {edge!r}; valid: clamped, simple, free", "support")
    s.attachment = edge
    if foundation == "attached":
        s.hold(mesh.bottom, 2)
        s.attachment = "attached"
    elif foundation == "unattached":
        s.contact[mesh.bottom] = 1
        s.attachment = "unattached"
    elif foundation is not None:
        raise SandslugError(f"attachment = {foundation!r}; valid: attached, unattached",
                            "attachment")
    return s
