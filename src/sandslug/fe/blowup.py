"""The one message of an FE blow-up (an inverted element or a non-finite state), for every
caller of the FE kernels (:func:`sandslug.fe.solver.step`, the coupled stepper)."""

from __future__ import annotations

import numpy as np

from ..errors import BlowUpError

# why an element of each law inverts, and what to change (by the law's id, fe.materials.KIND).
# A foam element cannot be crushed through zero volume by a finite load (its full compaction,
# constitutive.foam_overstress), whatever E_t: if one inverts, a step crushed it through faster
# than the time step resolves.
_FOAM_CAUSE = ("a core element crushed through within a step (the compaction pressure stops "
               "any finite load, so the step was too long for the crush, or the core mesh too "
               "coarse for its shock): lower run.fe_safety or refine the core "
               "(target.core_layers)")
_OTHER_CAUSE = ("the element deformed faster than the time step resolves: lower run.fe_safety "
                "(or run.dt)")


def fe_blowup(mesh, x: np.ndarray, mtab: np.ndarray, bad: int, t: float,
              dt: float) -> BlowUpError:
    """The :class:`BlowUpError` of the kernels' code ``bad`` (an element index ≥ 0: inverted,
    J ≤ 0; else −node − 2: NaN/inf), naming the element, its position, the time and dt. It
    carries ``element`` (or None), ``law`` (the element's law id, ``fe.materials.KIND``; or
    None) and ``cause``: the likely cause and the key to change, one line, for the caller to
    add to the message (``pipeline.blowup_hint`` words it with the spec's values)."""
    from .constitutive import FOAM
    from .constitutive.layout import KIND

    if bad >= 0:
        c = x[mesh.elements[bad]].mean(axis=0)
        law = int(mtab[int(mesh.mat[bad]), KIND])
        err = BlowUpError(f"FE element {bad} inverted (J <= 0) at x = ({c[0]:.6g}, {c[1]:.6g}) "
                          f"m, t = {t:.6g} s (dt = {dt:.3g} s)")
        err.element, err.law = bad, law
        err.cause = _FOAM_CAUSE if law == FOAM else _OTHER_CAUSE
        return err
    err = BlowUpError(f"FE solution is NaN/inf at node {-bad - 2}, t = {t:.6g} s "
                      f"(dt = {dt:.3g} s)")
    err.element, err.law = None, None
    err.cause = "an unstable time step: lower run.fe_safety (or run.dt)"
    return err
