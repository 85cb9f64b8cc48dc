"""The rigid stationary face x_2 = 0 (Pingle et al.; paper §3.3's reference case): no fields
beyond ``kind``, no FE structure (discs only, :mod:`sandslug.scenarios.rigid`)."""

from __future__ import annotations

from typing import Literal

from .base import Target

T_END_BAR_DEFAULT = 1.6  # t v_0/H; the slug densifies on the face at t̄ = ε_s = 0.78


class RigidTarget(Target):
    """``kind = "rigid"``: the face the slug strikes; p_t = p_f (Eq. 3.15)."""

    kind: Literal["rigid"] = "rigid"

    def default_t_end(self, sand, load: str = "sand") -> float:
        """1.6 H/v_0: the slug's densification on the face (t̄ = ε_s) and its rebound."""
        return T_END_BAR_DEFAULT * sand.time_unit
