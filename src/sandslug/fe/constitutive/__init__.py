"""Constitutive laws of the FE engine behind one interface, dispatched by material kind.

A law is one module here. For every element the solver (:func:`sandslug.fe.solver._update_elements`)
rotates σ^n objectively (Hughes–Winget), adds the isotropic elastic predictor C:D dt
(:func:`.elastic.predictor`: every law's elasticity is isotropic, with E, ν of its row, which the
solver's stored energy ½ σ:L:σ and critical dt assume), then asks the element's law — picked by
the ``KIND`` column of its material row — through :func:`yields` and :func:`flow` here. Layouts of
the material table, the per-call constants and the per-element history: :mod:`.layout`.

========================= =================================================================
law (module)              what
========================= =================================================================
``elastic``               isotropic linear elasticity (steel): never yields
``foam_overstress``       the foam core's over-stress plasticity, Eqs (3.7)–(3.12)
``j2``                    von Mises plasticity, linear isotropic hardening, radial return
                          (Simo & Hughes, Box 3.2), optional Cowper–Symonds rate sensitivity
                          (metal faces and beams, issue 14)
========================= =================================================================

**The interface** (each module defines):

* ``LAW_ID`` (int, its value in the KIND column: unique, = its place in :data:`LAWS`),
  ``NAME``, ``N_CON`` (per-call constants it adds after ``K0``), ``N_HIST`` (history columns it
  uses: the plastic strain in ``H_EPS`` … ``H_EPS + 3`` first, then its own), ``CRUSHES``
  (whether the critical dt must allow for a crushed element, as the foam's);
* its parameter columns as names ``P0 + i`` and a constructor returning a
  :class:`.layout.Material` (``layout.material(name, ρ, E, ν, LAW_ID, params)``);
* ``prepare(mtab, k, dt, mcon)``: njit, inline — fill its constants ``mcon[k, K0 + i]`` once per
  kernel call (λ, μ are in ``mcon[k, K_LAM]``, ``mcon[k, K_MU]`` already);
* ``yields(t11, t22, t33, t12, mtab, k, hist, e)``: njit, inline — whether the elastic trial
  stress of element e (material k) leaves the elastic range (cheap: it runs for every element);
* ``flow(t11, t22, t33, t12, mtab, mcon, k, hist, e)``: njit, inline — the return of a trial
  stress that yields: ``(σ11, σ22, σ33, σ12, w_p, w_v, flowed)``, the new stress, the plastic and
  the viscous work of the step per unit volume (the solver multiplies them by the element's
  mid-step area and books w_p − w_v as A_D_PLASTIC, w_v as A_D_VISCOUS) and whether it flowed;
  it updates its own row ``hist[e]``.

**Adding a law** (``j2.py`` is the worked example: J2 plasticity for a clamped beam):

1. write ``<law>.py`` here with the interface above: its ``LAW_ID`` (the next free place in
   :data:`LAWS`), its parameter columns (``j2``: ``SIG_Y = P0`` … ``CS_Q = P0 + 3``), a
   constructor returning a :class:`.layout.Material` with ``SandslugError`` on bad values,
   ``N_HIST`` (``j2``: 5, ε^p and then ε̄^p in ``H_EPS + 4``), ``CRUSHES``, a cheap ``yields``
   and the ``flow`` return;
2. register it below: import it, append it to :data:`LAWS`, and add its branch to
   :func:`prepare`, :func:`yields` and :func:`flow` (``if law == j2.LAW_ID: return j2.flow(...)``)
   and, if ``CRUSHES``, to :func:`crushes` (:func:`law_returns` picks it up from
   :data:`LAWS`); widen ``layout.N_COLS`` only if its parameters do
   not fit;
3. a material of the new kind then works in every scenario (block, plate, coupled): the mesh's
   material id picks it per element; test it in ``tests/test_fe_*.py``.

Numba caches each compiled kernel with its callees but checks only the kernel's own file for
changes: after editing a law module, delete the caches (``find src -name '*.nbi' -delete``) or the
solver may run the old law.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import literal_unroll

from . import elastic, foam_overstress, j2
from .layout import (
    E, K0, K_LAM, K_MU, KIND, N_COLS, N_EPS, NU, P0, RHO, Material, material, table,
)

LAWS = (elastic, foam_overstress, j2)
ELASTIC = elastic.LAW_ID
FOAM = foam_overstress.LAW_ID
J2 = j2.LAW_ID
N_CON = max(K0 + law.N_CON for law in LAWS)
N_HIST = max(N_EPS, max(law.N_HIST for law in LAWS))
BY_NAME = {law.NAME: law for law in LAWS}
# the laws whose trial stress may be returned (all but the elastic one): :func:`law_returns`
# compiles its rows' loop once for each
RETURNING = tuple(law.LAW_ID for law in LAWS if law is not elastic)

for _i, _law in enumerate(LAWS):
    assert _law.LAW_ID == _i, f"{_law.NAME}: LAW_ID {_law.LAW_ID} != its place {_i} in LAWS"

__all__ = ["LAWS", "ELASTIC", "FOAM", "J2", "N_CON", "N_HIST", "BY_NAME", "RETURNING", "constants",
           "yields", "flow", "law_returns", "crushes", "elastic", "foam_overstress", "j2",
           "Material", "material", "table", "RHO", "E", "NU", "KIND", "P0", "N_COLS"]


@nb.njit(cache=True, inline="always")
def prepare(law, mtab, k, dt, mcon):
    if law == FOAM:
        foam_overstress.prepare(mtab, k, dt, mcon)
    elif law == J2:
        j2.prepare(mtab, k, dt, mcon)
    else:
        elastic.prepare(mtab, k, dt, mcon)


@nb.njit(cache=True, error_model="numpy")
def constants(mtab, dt):
    """Per-call constants ``mcon`` (n_materials, N_CON) and each material's law id (int64)."""
    nm = mtab.shape[0]
    mcon = np.zeros((nm, N_CON))
    law = np.empty(nm, dtype=np.int64)
    for k in range(nm):
        E_ = mtab[k, E]
        nu = mtab[k, NU]
        mcon[k, K_LAM] = E_ * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        mcon[k, K_MU] = E_ / (2.0 * (1.0 + nu))
        law[k] = int(mtab[k, KIND])
        prepare(law[k], mtab, k, dt, mcon)
    return mcon, law


@nb.njit(cache=True, inline="always")
def yields(law, t11, t22, t33, t12, mtab, k, hist, e):
    """Whether the elastic trial stress of element e (material k) leaves the law's elastic
    range (then :func:`flow` returns it)."""
    if law == FOAM:
        return foam_overstress.yields(t11, t22, t33, t12, mtab, k, hist, e)
    if law == J2:
        return j2.yields(t11, t22, t33, t12, mtab, k, hist, e)
    return elastic.yields(t11, t22, t33, t12, mtab, k, hist, e)


@nb.njit(cache=True, inline="always", error_model="numpy")
def flow(law, t11, t22, t33, t12, mtab, mcon, k, hist, e):
    """The law's return of a trial stress that :func:`yields`: (σ11, σ22, σ33, σ12, w_p, w_v,
    flowed); updates ``hist[e]``."""
    if law == FOAM:
        return foam_overstress.flow(t11, t22, t33, t12, mtab, mcon, k, hist, e)
    if law == J2:
        return j2.flow(t11, t22, t33, t12, mtab, mcon, k, hist, e)
    return elastic.flow(t11, t22, t33, t12, mtab, mcon, k, hist, e)


@nb.njit(cache=True, inline="always", error_model="numpy")
def law_return(law, t11, t22, t33, t12, mtab, mcon, k, hist, row, vol):
    """The trial stress of row ``row`` (an element, or a quad's Gauss point) through its law:
    (σ11, σ22, σ33, σ12, plastic, viscous), the stress and the step's plastic (w_p − w_v) and
    viscous (w_v) dissipation over the row's mid-step area ``vol`` (0 where it did not flow):
    the CST loop's booking (through :func:`law_update`); the quad loop's, :func:`law_returns`,
    does the same arithmetic in :func:`_book_row`. The elastic law returns at once
    (its trial stress is the answer): ~30 % of an elastic element's step otherwise."""
    if law == ELASTIC:
        return t11, t22, t33, t12, 0.0, 0.0
    if yields(law, t11, t22, t33, t12, mtab, k, hist, row):
        t11, t22, t33, t12, wp, wv, flowed = flow(law, t11, t22, t33, t12, mtab, mcon, k, hist,
                                                  row)
        if flowed:
            wp = wp * vol
            wv = wv * vol
            return t11, t22, t33, t12, wp - wv, wv
    return t11, t22, t33, t12, 0.0, 0.0


@nb.njit(cache=True, inline="always", error_model="numpy")
def _book_row(T, A, o, r, t11, t22, t33, t12, wp, wv, flowed, dpl, dvi):
    """A returned row's stress into T[o … o + 3] and its dissipation (over A[r]) onto (dpl, dvi),
    as :func:`law_return` books it."""
    T[o] = t11
    T[o + 1] = t22
    T[o + 2] = t33
    T[o + 3] = t12
    if flowed:
        wp = wp * A[r]
        wv = wv * A[r]
        return dpl + (wp - wv), dvi + wv
    return dpl, dvi


@nb.njit(cache=True, error_model="numpy")
def law_returns(T, A, hist, mat, law, mtab, mcon, per):
    """:func:`law_return` of every row at once: element e (material ``mat[e]``) owns the ``per``
    rows per·e … per·e + per − 1 (a quad's four Gauss points: per = 4), their trial stresses
    T[4r … 4r + 3] (flat) returned in place, A[r] their mid-step areas; returns the plastic and
    the viscous dissipation, added in row order (as law_return's, one row at a time).

    The rows' loop is compiled once per law of :data:`RETURNING`, with the law's id a constant
    (``literal_unroll``), so the compiler keeps only that law's code in it: a loop whose body may
    run any law's return, or a helper that receives the law as an argument, was measured 2–5 ×
    slower on a quad's four Gauss points."""
    dpl = 0.0
    dvi = 0.0
    for e in range(mat.shape[0]):
        k = mat[e]
        lk = law[k]
        for lid in literal_unroll(RETURNING):
            if lk == lid:
                for r in range(per * e, per * e + per):
                    o = 4 * r
                    if yields(lid, T[o], T[o + 1], T[o + 2], T[o + 3], mtab, k, hist, r):
                        t11, t22, t33, t12, wp, wv, flowed = flow(lid, T[o], T[o + 1], T[o + 2],
                                                                  T[o + 3], mtab, mcon, k, hist,
                                                                  r)
                        dpl, dvi = _book_row(T, A, o, r, t11, t22, t33, t12, wp, wv, flowed,
                                             dpl, dvi)
    return dpl, dvi


@nb.njit(cache=True, inline="always", error_model="numpy")
def law_update(law, t11, t22, t33, t12, mtab, mcon, k, sig, hist, row, vol):
    """:func:`law_return`, the stress written to ``sig[row]`` too: the CST loop's constitutive
    update of one row (returns what law_return does; the quad loop's is :func:`law_returns`)."""
    t11, t22, t33, t12, w_pl, w_vi = law_return(law, t11, t22, t33, t12, mtab, mcon, k, hist,
                                                row, vol)
    sig[row, 0] = t11
    sig[row, 1] = t22
    sig[row, 2] = t33
    sig[row, 3] = t12
    return t11, t22, t33, t12, w_pl, w_vi


@nb.njit(cache=True, inline="always")
def crushes(law):
    """Whether the critical dt of this law must allow for crushed elements (CRUSHES)."""
    return law == FOAM
