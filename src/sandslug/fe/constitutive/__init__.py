"""Constitutive laws of the FE engine behind one interface, dispatched by material kind.

A law is one module here. For every element the element loop (``sandslug.fe.cst.cst_elements``;
the quads' ``quad.quad_elements`` per Gauss point)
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
2. register it below: import it and append it to :data:`LAWS` — nothing else. :func:`prepare`,
   :func:`yields` and :func:`flow` find a law's functions in that table (at compile time, by the
   literal law id: no ``if`` chain to extend), :func:`crushes` and :func:`crush_strain` read its
   ``CRUSHES`` / ``crush_strain``, and :func:`law_returns` (both 2D element loops' law pass)
   is written with one branch per entry of :data:`RETURNING`; widen ``layout.N_COLS`` only if
   its parameters do not fit;
3. a material of the new kind then works in every scenario (block, plate, coupled): the mesh's
   material id picks it per element; test it in ``tests/test_fe_*.py``.

Numba caches each compiled kernel with its callees but checks only the kernel's own file for
changes: after editing a law module, delete the caches (``find src -name '*.nbi' -delete``) or the
solver may run the old law.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from . import elastic, foam_overstress, j2
from .layout import (
    E, K0, K_LAM, K_MU, KIND, N_COLS, N_EPS, NU, P0, RHO, Material, material, table,
)

# the registry: a law's place here is its LAW_ID (the KIND column of its material rows)
LAWS = (elastic, foam_overstress, j2)
ELASTIC = elastic.LAW_ID
FOAM = foam_overstress.LAW_ID
J2 = j2.LAW_ID
N_CON = max(K0 + law.N_CON for law in LAWS)
N_HIST = max(N_EPS, max(law.N_HIST for law in LAWS))
BY_NAME = {law.NAME: law for law in LAWS}
LAW_IDS = tuple(law.LAW_ID for law in LAWS)
# the laws whose trial stress may be returned (all but the elastic one): law_returns has one
# branch for each, with the law's functions called directly
RETURNING = tuple(law.LAW_ID for law in LAWS if law is not elastic)
# per law id: whether the critical dt must allow for crushed elements
CRUSHES = tuple(bool(law.CRUSHES) for law in LAWS)

for _i, _law in enumerate(LAWS):
    assert _law.LAW_ID == _i, f"{_law.NAME}: LAW_ID {_law.LAW_ID} != its place {_i} in LAWS"
    assert not _law.CRUSHES or callable(getattr(_law, "crush_strain", None)), \
        f"{_law.NAME}: CRUSHES needs crush_strain(row)"

__all__ = ["LAWS", "ELASTIC", "FOAM", "J2", "N_CON", "N_HIST", "BY_NAME", "LAW_IDS", "RETURNING",
           "CRUSHES", "constants", "prepare", "yields", "flow", "law_step", "law_returns",
           "crushes", "crush_strain", "compaction", "compaction_tangent", "elastic",
           "foam_overstress", "j2", "Material", "material", "table", "RHO", "E", "NU", "KIND",
           "P0", "N_COLS"]


# --------------------------------------------------------------------------------------------
# dispatch by the registry: prepare, yields and flow are written from LAWS when this module is
# imported, each the chain "law == 0: LAWS[0]'s function, law == 1: …" (njit, inlined), so that
# registering a law in LAWS is the whole of its dispatch. A literal id leaves one branch (LLVM
# folds the rest); a run-time id (an array entry) runs the chain. (Through numba overloads
# instead, the law's function was called, not inlined, in the CST loop: 1.3 × slower.)
# --------------------------------------------------------------------------------------------


def _dispatcher(name: str, params: str, doc: str, error_model: str = "python"):
    """The njit function ``name(law, <params>)`` that calls ``LAWS[law].<name>(<params>)``."""
    lines = [f"def {name}(law, {params}):"]
    for law in LAWS:
        lines += [f"    if law == {law.LAW_ID}:", f"        return L{law.LAW_ID}.{name}({params})"]
    lines.append(f"    return L0.{name}({params})  # not reached for a table FEModel accepted")
    ns = {f"L{law.LAW_ID}": law for law in LAWS}
    exec(compile("\n".join(lines) + "\n", f"<sandslug.fe.constitutive.{name}>", "exec"), ns)  # noqa: S102
    fn = ns[name]
    fn.__doc__ = doc
    fn.__module__ = __name__
    return nb.njit(inline="always", error_model=error_model)(fn)


prepare = _dispatcher("prepare", "mtab, k, dt, mcon",
                      "Fill law ``law``'s per-call constants of material k (its module's "
                      "``prepare``).", "numpy")
yields = _dispatcher("yields", "t11, t22, t33, t12, mtab, k, hist, e",
                     "Whether the elastic trial stress of element e (material k) leaves law "
                     "``law``'s elastic range (then :func:`flow` returns it).")
flow = _dispatcher("flow", "t11, t22, t33, t12, mtab, mcon, k, hist, e",
                   "Law ``law``'s return of a trial stress that :func:`yields`: (σ11, σ22, σ33, "
                   "σ12, w_p, w_v, flowed); updates ``hist[e]``.", "numpy")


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


@nb.njit(cache=True, inline="always", error_model="numpy")
def law_step(lk, t11, t22, t33, t12, mtab, mcon, k, hist, row, vol, dpl, dvi):
    """The trial stress of row ``row`` (an element, or a quad's Gauss point; material k of law
    ``lk``) through its law, and the step's dissipation over the row's mid-step area ``vol``
    added to the running sums: (σ11, σ22, σ33, σ12, dpl + w_p − w_v, dvi + w_v), the sums
    untouched where it did not flow (an elastic row returns its trial stress at once).

    The arithmetic of a row's law step in :func:`law_returns` (which writes it out per law, the
    faster form there); for a caller with one row at a time. The dissipation is added only
    where a row flowed."""
    if yields(lk, t11, t22, t33, t12, mtab, k, hist, row):
        t11, t22, t33, t12, wp, wv, flowed = flow(lk, t11, t22, t33, t12, mtab, mcon, k, hist,
                                                  row)
        if flowed:
            wp = wp * vol
            wv = wv * vol
            dvi += wv
            dpl += wp - wv
    return t11, t22, t33, t12, dpl, dvi


def _law_returns():
    """:func:`law_returns`, written from :data:`RETURNING` when this module is imported."""
    lines = ["def law_returns(T, A, hist, mat, law, mtab, mcon, per):",
             "    dpl = 0.0",
             "    dvi = 0.0",
             "    for e in range(mat.shape[0]):",
             "        k = mat[e]",
             "        lk = law[k]"]
    for n, lid in enumerate(RETURNING):
        lines += [f"        {'if' if n == 0 else 'elif'} lk == {lid}:",
                  "            for r in range(per * e, per * e + per):",
                  "                o = 4 * r",
                  "                t11 = T[o]",
                  "                t22 = T[o + 1]",
                  "                t33 = T[o + 2]",
                  "                t12 = T[o + 3]",
                  f"                if L{lid}.yields(t11, t22, t33, t12, mtab, k, hist, r):",
                  f"                    t11, t22, t33, t12, wp, wv, flowed = L{lid}.flow(",
                  "                        t11, t22, t33, t12, mtab, mcon, k, hist, r)",
                  "                    if flowed:",  # law_step's booking, written out
                  "                        vol = A[r]",
                  "                        wp = wp * vol",
                  "                        wv = wv * vol",
                  "                        dvi += wv",
                  "                        dpl += wp - wv",
                  "                    T[o] = t11",
                  "                    T[o + 1] = t22",
                  "                    T[o + 2] = t33",
                  "                    T[o + 3] = t12"]
    lines.append("    return dpl, dvi")
    ns = {f"L{law.LAW_ID}": law for law in LAWS}
    exec(compile("\n".join(lines) + "\n", "<sandslug.fe.constitutive.law_returns>", "exec"), ns)  # noqa: S102
    fn = ns["law_returns"]
    fn.__doc__ = _LAW_RETURNS_DOC
    fn.__module__ = __name__
    # not cached itself (no source file): the element loops that call it are, with it inside
    return nb.njit(error_model="numpy")(fn)


_LAW_RETURNS_DOC = """:func:`law_step` of every row at once: element e (material ``mat[e]``) owns the
    ``per`` rows per·e … per·e + per − 1 (a triangle's one: per = 1, a quad's four Gauss points:
    per = 4), their trial stresses T[4r … 4r + 3] (flat) returned in place, A[r] their mid-step
    areas; returns the plastic and the viscous dissipation, added in row order.

    Written from :data:`RETURNING` at import: one branch per law that may return (``if lk ==
    1: … elif lk == 2: …``), each calling that law module's own ``yields`` and ``flow`` with the
    arithmetic of :func:`law_step`, so a new law needs nothing here. Measured (issue 25, G-III's
    1,800 CST elements, in one process): this form runs the rows' returns 1.3 × faster than a
    ``literal_unroll`` over RETURNING calling :func:`law_step` (0.62 of the speed of 96b1e78's
    inline foam return against 0.48; the foam's full compaction and lock-up since then are most
    of the rest; docs/validation_fe.md), and a loop whose body may run any law's return, or a helper that
    receives the law as an argument, was 2–5 × slower on a quad's four Gauss points."""

law_returns = _law_returns()


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction(law, mtab, k, hist, e):
    """(p_s, U_s) of row e (material k of law ``law``): the compaction pressure in its stress
    σ = σ_skeleton − p_s I and the energy it stores per unit initial volume (the foam's full
    compaction, :mod:`.foam_overstress`); (0, 0) for every other law. The element loops' elastic
    energy is ½ σ_s:L:σ_s A + U_s A_0."""
    if law == FOAM:
        p = hist[e, foam_overstress.H_PS]
        return p, foam_overstress.compaction_energy(mtab[k, E], mtab[k, foam_overstress.LNJ_F], p)
    return 0.0, 0.0


@nb.njit(cache=True, inline="always", error_model="numpy")
def compaction_tangent(law, mtab, k, J):
    """What the critical dt adds to the constrained modulus of a row of law ``law`` at relative
    volume J: the foam's compaction tangent E_c/J below full compaction, else 0."""
    if law == FOAM:
        return foam_overstress.compaction_tangent(mtab, k, J)
    return 0.0


@nb.njit(cache=True, inline="always")
def crushes(law):
    """Whether the critical dt of this law must allow for crushed elements (its CRUSHES)."""
    return CRUSHES[law]


def crush_strain(mtab) -> float:
    """The largest uniaxial strain an element of the material table ``mtab`` reaches crushed
    (0 where no law :func:`crushes`): what ``solver.stable_dt`` allows for, from each crushing
    law's ``crush_strain(row)``."""
    worst = 0.0
    for row in np.asarray(mtab):
        law = LAWS[int(row[KIND])]
        if law.CRUSHES:
            worst = max(worst, float(law.crush_strain(row)))
    return worst
