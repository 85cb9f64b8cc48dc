"""numba's cache is kept per version of the sources (sandslug._numba_cache): an edit anywhere in
the package is a new folder, nothing is deleted under a running process, old folders age out."""

from __future__ import annotations

import os
import time

from sandslug import _numba_cache as NC


def _tree(tmp_path, body="x = 1\n"):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True, exist_ok=True)
    (pkg / "a.py").write_text("def f():\n    return 1\n")
    (pkg / "sub" / "b.py").write_text(body)
    return pkg


def test_any_edit_changes_the_fingerprint_and_a_touch_does_not(tmp_path):
    pkg = _tree(tmp_path)
    f0 = NC.fingerprint(pkg)
    os.utime(pkg / "sub" / "b.py", (1, 1))  # a checkout's new mtimes: the same kernels
    assert NC.fingerprint(pkg) == f0
    (pkg / "sub" / "b.py").write_text("x = 2\n")  # a kernel's callee edited in another file
    assert NC.fingerprint(pkg) != f0
    (pkg / "sub" / "b.py").write_text("x = 1\n")
    assert NC.fingerprint(pkg) == f0


def test_the_folder_is_set_for_numba_and_inherited_without_nesting(tmp_path, monkeypatch):
    pkg = _tree(tmp_path)
    monkeypatch.setenv("SANDSLUG_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv(NC.OURS, raising=False)
    monkeypatch.delitem(__import__("sys").modules, "numba", raising=False)
    d = NC.use_versioned_cache(pkg)
    assert d == tmp_path / "cache" / f"numba-{NC.fingerprint(pkg)}" and d.is_dir()
    assert os.environ["NUMBA_CACHE_DIR"] == str(d)
    # a child process inherits NUMBA_CACHE_DIR = d: the same folder, not d/numba-…
    monkeypatch.delenv("SANDSLUG_CACHE_DIR")
    assert NC.use_versioned_cache(pkg) == d
    # a user's own NUMBA_CACHE_DIR is the root
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.delenv(NC.OURS)
    assert NC.use_versioned_cache(pkg).parent == tmp_path / "mine"


def test_other_versions_age_out_and_the_current_one_stays(tmp_path, monkeypatch):
    pkg = _tree(tmp_path)
    top = tmp_path / "cache"
    monkeypatch.setenv("SANDSLUG_CACHE_DIR", str(top))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv(NC.OURS, raising=False)
    monkeypatch.delitem(__import__("sys").modules, "numba", raising=False)  # keep this session's
    old, recent = top / "numba-old", top / "numba-recent"
    for d in (old, recent):
        (d / "x").mkdir(parents=True)
    long_ago = time.time() - (NC.KEEP_DAYS + 1) * 86400
    os.utime(old, (long_ago, long_ago))
    cur = NC.use_versioned_cache(pkg)
    assert not old.exists() and recent.exists() and cur.exists()
    os.utime(cur, (long_ago, long_ago))  # the current one is touched at each use: kept
    assert NC.use_versioned_cache(pkg) == cur and cur.exists()
