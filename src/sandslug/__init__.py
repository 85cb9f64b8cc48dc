"""sandslug: sand slugs striking foam-backed buffer plates (Liu, Wadley & Deshpande 2014)."""

__version__ = "0.1.0"
