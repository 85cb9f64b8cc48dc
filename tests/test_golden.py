"""Golden numbers of every preset, recorded before the architecture redesign (issue 10).

``tests/golden/presets.json`` holds summary.json (less the wall time) and a fingerprint of
history.csv (per column: samples, mean, rms, first, last, min, max) of each case in
``tests/golden/capture.py``. A restructuring must reproduce them: summaries within 1e-12 and the
history's fingerprints within 1e-9 of the column's scale (summation order, and the last-digit
differences between numba/LLVM versions, which moved a byte digest of history.csv while every
summary stayed within 1e-12). Columns may be added (the contract allows it), not removed.
Re-record only with a physics change, and say why in the commit.
"""
import json
import math
from pathlib import Path

import pytest

from golden.capture import CASES, run_case

GOLDEN = json.loads((Path(__file__).parent / "golden" / "presets.json").read_text())


def _close(a, b, path=""):
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys differ: {sorted(set(a) ^ set(b))}"
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None or (isinstance(a, float) and math.isnan(a)):
            assert (a is None and b is None) or (math.isnan(a) and math.isnan(b)), path
        else:
            assert b == pytest.approx(a, rel=1e-12, abs=1e-300), f"{path}: {b!r} != {a!r}"
    else:
        assert a == b, f"{path}: {b!r} != {a!r}"


# the fast tier (make test) keeps one case of each kind of run, the cheapest: the rigid target,
# the pulse-loaded block and plate, a coupled plate; the golden set as a whole is the slow
# tier's (make test-all; the acceptance-size coupled runs took 10–112 s each on the loaded
# 2-core machine, 0.4 of the fast tier)
FAST_CASES = {"rigid", "block-pulse", "plate-pulse", "G-III-unattached"}


@pytest.mark.parametrize("name", [n if n in FAST_CASES else pytest.param(n, marks=pytest.mark.slow)
                                  for n in sorted(CASES)])
def test_preset_golden(name, tmp_path):
    got = run_case(name, CASES[name], tmp_path)
    ref = GOLDEN[name]
    new_keys = set(got["summary"]) - set(ref["summary"])  # additions are allowed (contract)
    _close(ref["summary"], {k: v for k, v in got["summary"].items() if k not in new_keys}, name)
    fp, rf = got["history_fingerprint"], ref["history_fingerprint"]
    missing = [c for c in rf if c not in fp]
    assert not missing, f"{name}: history.csv lost columns {missing}"
    for c, want in rf.items():
        have = fp[c]
        assert have[0] == want[0], f"{name}: history.csv has {have[0]} samples, golden {want[0]}"
        scale = max(abs(v) for v in want[1:]) or 1.0
        for label, a, b in zip(("mean", "rms", "first", "last", "min", "max"), want[1:], have[1:]):
            assert abs(a - b) <= 1e-9 * scale, f"{name}: {c} {label} {b!r} != {a!r}"
