"""The registry of the 2D solver's element types: one entry per type, with its functions.

The solver (:mod:`.solver`) asks this table, never an ``if`` on the element type: its kernels
call :func:`update` and :func:`critical_dt` here, written from :data:`ELEMENTS` at import (the
chain "connectivity of entry 0 not empty: its function, entry 1: …", njit, inlined), and its
Python-level functions look the mesh's type up by its nodes per element (:func:`element_type`).

========= ======================================== ============================================
name      module                                   what
========= ======================================== ============================================
``cst``   :mod:`.cst`                              constant-strain triangle (the paper's §3.1)
``quad``  :mod:`.quad`                             4-node quadrilateral, selective integration
========= ======================================== ============================================

**Adding an element type** (of the 2D solver; the 3D solver has its own): write its module with
the five functions of :class:`ElementType` (numba; ``update`` with the signature and result of
``cst.cst_elements``), give the mesh its connectivity array (``Mesh`` and ``FEModelArrays``) and
append its entry to :data:`ELEMENTS`.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numba as nb

from .cst import cst_critical_dt, cst_elastic_energy, cst_elements, cst_internal_forces
from .quad import quad_critical_dt, quad_elastic_energy, quad_elements, quad_internal_forces


class ElementType(NamedTuple):
    """One element type: ``nodes`` per element and ``points`` (stress rows) per element;
    ``connectivity(fm)`` (njit) its (Ne, nodes) array in an ``FEModelArrays``; ``update(fs, fm,
    mcon, law, scr, dt, last) -> (bad, eel, dpl, dvi)`` (njit) the element loop of one step;
    ``critical_dt(x, conn, mat, mtab, area0, foam_strain)``, ``internal_forces(x, conn, sig,
    f_int)`` (njit) and ``elastic_energy(x, v, back, conn, mat, mtab, sig, hist, area0)`` (σ on
    x − back·v)."""

    name: str
    nodes: int
    points: int
    connectivity: Callable
    update: Callable
    critical_dt: Callable
    internal_forces: Callable
    elastic_energy: Callable


@nb.njit(cache=True, inline="always")
def _tri(fm):
    return fm.tri


@nb.njit(cache=True, inline="always")
def _quad(fm):
    return fm.quad


def _cst_energy(x, v, back, tri, mat, mtab, sig, hist, area0):
    """The CST's elastic energy on x (``back`` = 0: the Python-level caller's only use)."""
    assert back == 0.0
    return cst_elastic_energy(x, tri, mat, mtab, sig, hist, area0)


CST = ElementType("cst", 3, 1, _tri, cst_elements, cst_critical_dt, cst_internal_forces,
                  _cst_energy)
QUAD = ElementType("quad", 4, 4, _quad, quad_elements, quad_critical_dt, quad_internal_forces,
                   quad_elastic_energy)

ELEMENTS = (CST, QUAD)
BY_NODES = {et.nodes: et for et in ELEMENTS}
BY_NAME = {et.name: et for et in ELEMENTS}
assert len(BY_NODES) == len(ELEMENTS), "the 2D element types are told apart by their nodes"


def _dispatcher(name: str, params: str, doc: str):
    """The njit function ``name(fs, fm, <params>)`` that runs ``ELEMENTS[i].<name>`` of the first
    entry whose connectivity in ``fm`` is not empty (entry 0's for an empty mesh)."""
    args = {"update": "fs, fm, " + params,
            "critical_dt": "fs.x, c, fm.mat, fm.mtab, fs.area0, " + params}[name]
    lines = [f"def {name}(fs, fm, {params}):"]
    for i in range(len(ELEMENTS)):
        lines += [f"    c = C{i}(fm)", "    if c.shape[0] > 0:", f"        return F{i}({args})"]
    lines += ["    c = C0(fm)", f"    return F0({args})"]
    ns = {}
    for i, et in enumerate(ELEMENTS):
        ns[f"C{i}"] = et.connectivity
        ns[f"F{i}"] = getattr(et, name)
    exec(compile("\n".join(lines) + "\n", f"<sandslug.fe.elements.{name}>", "exec"), ns)  # noqa: S102
    fn = ns[name]
    fn.__doc__ = doc
    fn.__module__ = __name__
    return nb.njit(inline="always")(fn)


update = _dispatcher("update", "mcon, law, scr, dt, last",
                     "The element loop of one step of the model's element type: (bad, eel, dpl, "
                     "dvi), as ``cst.cst_elements``.")
critical_dt = _dispatcher("critical_dt", "foam_strain",
                          "The critical dt of the model's element type on the state ``fs``.")


def element_type(mesh) -> ElementType:
    """The registry entry of a mesh's elements (by its nodes per element)."""
    return BY_NODES[mesh.elements.shape[1]]
