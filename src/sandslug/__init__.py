"""sandslug: sand slugs striking foam-backed buffer plates (Liu, Wadley & Deshpande 2014)."""

from pathlib import Path as _Path

from ._numba_cache import drop_stale_numba_cache as _drop

__version__ = "0.1.0"

_drop(_Path(__file__).parent)
