"""Boundary conditions of §3.2 as per-node flags the kernel reads.

* lateral walls: u_1 = 0 on x_1 = 0 and W (both plate types), ``fix1 = 1``;
* the foundation at x_2 = 0, ``bottom``: ``ATTACHED`` (u_2 = 0, reaction of either sign) or
  ``UNATTACHED`` (compression-only contact: a penalty-free kinematic constraint; a bottom node whose
  new position would fall below x_2 = 0 has its v_2 set so that it lands exactly on the foundation,
  and the momentum removed is the foundation's impulse; a node moving away leaves freely and may
  land again later);
* ``drive``: nodes whose v_2 is prescribed (``v_drive``): a velocity boundary for validation
  (the "rigid striker at v" of the foam shock test); its reaction impulse is kept separately.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SandslugError
from .mesh import Mesh

FREE, ATTACHED, UNATTACHED = 0, 1, 2


@dataclass
class Supports:
    fix1: np.ndarray  # (Nn,) int8: 1 → v_1 = 0
    bottom: np.ndarray  # (Nn,) int8: FREE / ATTACHED / UNATTACHED
    drive: np.ndarray  # (Nn,) int8: 1 → v_2 = v_drive
    v_drive: float = 0.0
    attachment: str = "attached"


def make_supports(mesh: Mesh, attachment: str = "attached", lateral: bool = True,
                  drive_top: float | None = None) -> Supports:
    """Flags for ``attachment`` ("attached" | "unattached"), u_1 = 0 walls, optional top driver.

    ``drive_top``: prescribe v_2 = drive_top on the top surface nodes (validation only).
    """
    if attachment not in ("attached", "unattached"):
        raise SandslugError(
            f"attachment = {attachment!r}; valid: attached, unattached", "attachment"
        )
    n = mesh.n_nodes
    fix1 = np.zeros(n, dtype=np.int8)
    if lateral:
        fix1[mesh.left_nodes] = 1
        fix1[mesh.right_nodes] = 1
    bottom = np.zeros(n, dtype=np.int8)
    bottom[mesh.bottom_nodes] = ATTACHED if attachment == "attached" else UNATTACHED
    drive = np.zeros(n, dtype=np.int8)
    vd = 0.0
    if drive_top is not None:
        drive[mesh.top_nodes] = 1
        vd = float(drive_top)
    return Supports(fix1=fix1, bottom=bottom, drive=drive, v_drive=vd, attachment=attachment)
