"""numba's on-disk cache tracks only the file that defines a kernel, not the kernels it calls
from other files (the coupled kernel calls the DEM's, the FE's and the coupling's). So, at import,
drop every cached kernel of the package when any of its sources is newer than the oldest cache
index: an edited contact law or element is never run stale. Costs one recompilation after an edit.
"""

from __future__ import annotations

from pathlib import Path


def drop_stale_numba_cache(root: Path) -> None:
    try:
        idx = list(root.rglob("__pycache__/*.nbi"))
        if not idx:
            return
        newest = max(p.stat().st_mtime for p in root.rglob("*.py"))
        if min(p.stat().st_mtime for p in idx) < newest:
            for p in list(root.rglob("__pycache__/*.nbi")) + list(root.rglob("__pycache__/*.nbc")):
                try:
                    p.unlink()
                except OSError:
                    pass
    except (OSError, ValueError):
        pass
