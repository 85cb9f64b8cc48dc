"""numba's on-disk cache tracks only the file that defines a kernel, not the kernels it calls
from other files (the coupled kernel calls the DEM's, the FE's and the coupling's), so an edited
contact law or element could run stale from the cache of a kernel that inlined it.

Each version of the package's sources therefore gets its own cache folder: at import, the
sources' fingerprint (a hash of every ``*.py`` under the package, names and contents) names
``<cache root>/numba-<fingerprint>``, and numba's ``CACHE_DIR`` points there. A changed source
is a new folder (one recompilation), never a stale kernel; and nothing is deleted while another
process may be reading it: the former scheme (drop every cached file when a source was newer
than the oldest index) let a process starting after an edit delete the files that a concurrent
one had just written or was loading (a sweep's workers starting together; a crash was seen once).
Folders of other fingerprints not used for :data:`KEEP_DAYS` are removed.

The cache root: ``$SANDSLUG_CACHE_DIR``, else ``$XDG_CACHE_HOME/sandslug``, else
``~/.cache/sandslug``. A user's own ``NUMBA_CACHE_DIR`` is respected (used as the root).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import time
from pathlib import Path

KEEP_DAYS = 7.0


def fingerprint(root: Path) -> str:
    """A hash of the package's sources: every ``*.py`` under ``root``, its relative path and
    its bytes (mtimes change on a checkout; contents are what the kernels are made of)."""
    h = hashlib.blake2b(digest_size=8)
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


OURS = "SANDSLUG_NUMBA_CACHE"  # the folder we set (children inherit NUMBA_CACHE_DIR = it)


def cache_root() -> Path:
    own = os.environ.get("NUMBA_CACHE_DIR")
    if own and own == os.environ.get(OURS):  # ours, inherited from a parent: its root
        return Path(own).parent
    for var in ("SANDSLUG_CACHE_DIR", "NUMBA_CACHE_DIR"):
        if os.environ.get(var):
            return Path(os.environ[var])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sandslug"


def _prune(top: Path, keep: Path) -> None:
    """Remove the other fingerprints' folders unused for KEEP_DAYS (their mtime: touched at
    each import that uses them)."""
    old = time.time() - KEEP_DAYS * 86400.0
    for d in top.glob("numba-*"):
        try:
            if d != keep and d.is_dir() and d.stat().st_mtime < old:
                shutil.rmtree(d, ignore_errors=True)
        except OSError:
            pass


def use_versioned_cache(root: Path) -> Path | None:
    """Point numba's cache at this source version's folder (module docstring); its path, or
    None where it could not be made (numba's default, the sources' ``__pycache__``, then)."""
    try:
        top = cache_root()
        d = top / f"numba-{fingerprint(root)}"
        d.mkdir(parents=True, exist_ok=True)
        os.utime(d)
        _prune(top, d)
    except OSError:
        return None
    os.environ["NUMBA_CACHE_DIR"] = os.environ[OURS] = str(d)  # read when numba is imported
    if "numba" in sys.modules:  # imported before us: its config was read already
        sys.modules["numba"].config.CACHE_DIR = str(d)
    return d
