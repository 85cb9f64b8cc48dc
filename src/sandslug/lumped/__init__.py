"""The lumped-parameter model of §2: point solver, dimensional solver and fast regime maps."""

from .model import REGIMES, DimensionalResult, LumpedResult, solve, solve_dimensional  # noqa: F401
from .fastmap import default_axes, regime_map  # noqa: F401,E402
