"""The one message of an FE blow-up (an inverted element or a non-finite state), for every
caller of the FE kernels (:func:`sandslug.fe.solver.step`, the coupled stepper)."""

from __future__ import annotations

import numpy as np

from ..errors import BlowUpError


def fe_blowup(mesh, x: np.ndarray, mtab: np.ndarray, bad: int, t: float,
              dt: float) -> BlowUpError:
    """The :class:`BlowUpError` of the kernels' code ``bad`` (an element index ≥ 0: inverted,
    J ≤ 0; else −node − 2: NaN/inf), naming the element, its position, the time and dt. It
    carries ``element`` (or None) and ``law`` (the element's law id, ``fe.materials.KIND``; or
    None), from which the caller names the likely cause and the key to change."""
    from .constitutive.layout import KIND

    if bad >= 0:
        c = x[mesh.elements[bad]].mean(axis=0)
        err = BlowUpError(f"FE element {bad} inverted (J <= 0) at x = ({c[0]:.6g}, {c[1]:.6g}) "
                          f"m, t = {t:.6g} s (dt = {dt:.3g} s)")
        err.element, err.law = bad, int(mtab[int(mesh.mat[bad]), KIND])
        return err
    err = BlowUpError(f"FE solution is NaN/inf at node {-bad - 2}, t = {t:.6g} s "
                      f"(dt = {dt:.3g} s)")
    err.element, err.law = None, None
    return err
