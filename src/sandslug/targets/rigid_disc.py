"""A finite rigid disc (3D only): the face x_3 = 0 within a radius R of the slug's axis; sand that
misses it flies on (no FE structure: spheres only, :mod:`sandslug.scenarios.rigid3d`)."""

from __future__ import annotations

from typing import Literal

from pydantic import field_validator

from .base import Target, positive
from .rigid import T_END_BAR_DEFAULT


class RigidDiscTarget(Target):
    """``kind = "rigid_disc"``: a rigid disc of ``radius`` (m) centred on the slug's axis (a box
    slug: on its centre), struck by a 3D slug (``sand.dimension = 3``)."""

    kind: Literal["rigid_disc"] = "rigid_disc"
    radius: float = 5e-3

    @field_validator("radius")
    @classmethod
    def _pos(cls, v):
        return positive(v)

    def face_radius(self) -> float:
        """``radius``."""
        return self.radius

    def label(self) -> str:
        return f"rigid disc R = {self.radius * 1e3:g} mm"

    def default_t_end(self, sand, load: str = "sand", model=None) -> float:
        """1.6 H/v_0, as the infinite face."""
        return T_END_BAR_DEFAULT * sand.time_unit
