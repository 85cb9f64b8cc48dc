"""The elastic steel block of thickness c_b on the foundation (paper §3.3, Figs 8–11)."""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import field_validator, model_validator

from ..fe import materials as M
from ..fe.mesh import Layer, dispersion_rows
from .base import at_least_one, positive
from .structure import DEFAULT_LATERAL_DIAMETERS, STEEL, StructureTarget

PAPER_ROWS = 40  # c_b/40 (§3.2)
MAX_ROWS = 4096  # the rows from the loading time stop here (cost: see docs/validation_fe.md)


class BlockTarget(StructureTarget):
    """``kind = "block"``: give ``thickness`` (c_b, m) or ``cb_over_H`` (c_b/H), not both."""

    kind: Literal["block"] = "block"
    thickness: Optional[float] = None  # c_b, m
    cb_over_H: Optional[float] = None  # c_b / H, an alternative to `thickness`
    # rows through c_b; None: c_b/40 (§3.2), or more where the loading time asks (block_rows)
    block_layers: Optional[int] = None

    @field_validator("thickness", "cb_over_H")
    @classmethod
    def _pos_block(cls, v):
        return positive(v)

    @field_validator("block_layers")
    @classmethod
    def _layers(cls, v):
        return None if v is None else at_least_one(v)

    @model_validator(mode="after")
    def _one_thickness(self):
        if (self.thickness is None) == (self.cb_over_H is None):
            raise ValueError("a block needs exactly one of thickness or cb_over_H")
        return self

    def override(self, key: str, value) -> dict:
        """``cb_over_H`` replaces a given ``thickness`` and the other way round."""
        other = {"cb_over_H": "thickness", "thickness": "cb_over_H"}.get(key)
        return {key: value, other: None} if other else {key: value}

    def block_thickness(self, sand) -> float:
        return self.thickness if self.thickness is not None else self.cb_over_H * sand.height

    def areal_mass(self, sand) -> float:
        """ρ c_b (kg/m²)."""
        return self.density * self.block_thickness(sand)

    def layers(self, sand) -> list[Layer]:
        """One steel layer of c_b in :meth:`block_rows` rows."""
        return [Layer(self.block_thickness(sand), self.block_rows(sand), STEEL, "block")]

    def block_rows(self, sand) -> int:
        """``block_layers`` if given; else the paper's c_b/40, or more where the shortest load the
        block sees, the sand's ε_s H/v_0, would disperse over 40 rows
        (:func:`sandslug.fe.mesh.dispersion_rows`; at most MAX_ROWS). A thick block (c_b/H = 50:
        1125 rows) then transmits its 2 I_0 within 1 % (docs/validation_fe.md)."""
        if self.block_layers is not None:
            return self.block_layers
        c_p = M.p_wave_speed(self.materials(sand)[STEEL].row)
        need = dispersion_rows(self.block_thickness(sand), c_p, sand.pulse_duration)
        return max(PAPER_ROWS, min(MAX_ROWS, need))

    def default_lateral_size(self, sand) -> float:
        """As for the paper's rows (:meth:`StructureTarget.default_lateral_size` with c_b/40 or the
        given rows): the rows added for the loading time refine the thickness only (the problem is
        quasi-1D: u_1 = 0 on both sides), so a thick block stays one or a few columns wide."""
        rows = self.block_layers if self.block_layers is not None else PAPER_ROWS
        thinnest = self.block_thickness(sand) / rows
        return min(sand.width, max(DEFAULT_LATERAL_DIAMETERS * sand.diameter, thinnest))
