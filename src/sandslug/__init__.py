"""sandslug: sand slugs striking foam-backed buffer plates (Liu, Wadley & Deshpande 2014)."""

from pathlib import Path as _Path

from ._numba_cache import use_versioned_cache as _versioned_cache

__version__ = "0.1.0"

_versioned_cache(_Path(__file__).parent)
