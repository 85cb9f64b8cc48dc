"""Layouts of the three arrays every constitutive law reads or writes (the one place they are named).

**The material table** ``mtab`` (n_materials, N_COLS) float64, one row per material (row index =
material id, ``FEModel.mtab``). Columns 0–3 are read by every law and by the solver (masses,
critical dt, elastic energy); columns ``P0`` … ``N_COLS − 1`` are the law's own parameters, named
in its module (the foam's Y, EPS_D, H_T, ETA in :mod:`.foam_overstress`):

===== ======== ===============================================================================
col   name     meaning
===== ======== ===============================================================================
0     RHO      initial density ρ (kg/m³)
1     E        Young's modulus (E or E_c); every law's elasticity is isotropic (Eq. 3.11)
2     NU       Poisson's ratio (ν or ν_c)
3     KIND     the law's id (``LAW_ID`` of its module, see the registry in ``__init__``)
4–9   P0 + i   the law's parameters
===== ======== ===============================================================================

**Per-call constants** ``mcon`` (n_materials, N_CON): what a law derives from its row and dt once
per kernel call (not per step). ``K_LAM``, ``K_MU`` (the Lamé constants) for every material, the
law's own from ``K0`` on.

**The per-element history** ``hist`` (Ne, N_HIST) of :class:`sandslug.fe.arrays.FEArrays`:
columns ``H_EPS`` … ``H_EPS + 3`` hold the plastic strain (ε^p_11, ε^p_22, ε^p_33, γ^p_12) of
every law that has one (γ: engineering shear, the ε_6 of Eq. 3.11; zeros for an elastic
element); a law may keep further internal variables after them (e.g. an equivalent plastic strain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import SandslugError

# the material table: common columns, then the law's parameters
RHO, E, NU, KIND = range(4)
P0 = 4
N_COLS = 10
# per-call constants
K_LAM, K_MU = 0, 1
K0 = 2
# per-element history: the plastic strain first
H_EPS = 0
N_EPS = 4


@dataclass(frozen=True)
class Material:
    """One row of the material table (``row``: N_COLS floats) and a name."""

    name: str
    row: tuple

    @property
    def kind(self) -> int:
        return int(self.row[KIND])


def material(name: str, density: float, modulus: float, poisson: float, law_id: int,
             params: tuple = ()) -> Material:
    """A table row: the common columns, then ``params`` in P0 …, zero-padded to N_COLS."""
    check_elastic(density, modulus, poisson)
    if P0 + len(params) > N_COLS:
        raise SandslugError(f"{name}: {len(params)} law parameters do not fit the table "
                            f"({N_COLS - P0} columns; widen N_COLS)", "material")
    row = [density, modulus, poisson, law_id, *params]
    row += [0.0] * (N_COLS - len(row))
    return Material(name, tuple(float(r) for r in row))


def check_elastic(rho, E_, nu):
    if not (rho > 0 and E_ > 0 and math.isfinite(rho) and math.isfinite(E_)):
        raise SandslugError(f"density {rho!r} and modulus {E_!r} must be > 0", "material")
    if not (-1 < nu < 0.5):
        raise SandslugError(f"poisson = {nu!r} must lie in (-1, 0.5)", "material")


def table(materials: list[Material]) -> np.ndarray:
    """The (n_materials, N_COLS) float64 table the kernels read (row index = material id)."""
    return np.ascontiguousarray(np.array([m.row for m in materials], dtype=np.float64))
