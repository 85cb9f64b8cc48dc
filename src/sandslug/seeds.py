"""Packings (seeds) as first-class: the N packings of one point and the statistics over them.

A point run with ``seeds = N`` is N ordinary runs, one per packing of the slug: packing ``j``
(j = 0 … N−1) is the point's spec with ``sand.seed`` = the point's own seed + j
(:func:`seed_specs`). Each is a point folder with its own key (:func:`sandslug.sweep.point_key`,
a hash of the full spec), so packing 0 is exactly the point run with one packing (its cache is
hit), and two points whose packings overlap share those runs.

:func:`aggregate` reduces the packings' numbers to the mean, the sample standard deviation
(ddof = 1; NaN with fewer than two) and the count; the sweeps (``results.nc``), the design
search and the paper's figures all use it.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from .errors import SpecError
from .spec import Spec, with_overrides


def check_seeds(n, where: str = "seeds") -> int:
    """``n`` as a count of packings (an int ≥ 1), else a one-line SpecError naming ``where``."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SpecError(f"{where} = {n!r}: the number of packings must be an integer >= 1",
                        "seeds")
    return n


def seed_of(spec: Spec, j: int) -> int:
    """The ``sand.seed`` of packing ``j`` of a point whose spec is ``spec``."""
    return int(spec.sand.seed) + j


def seed_specs(spec: Spec, n: int) -> list[Spec]:
    """The ``n`` packings of one point: sand.seed = the spec's seed + 0, 1, …, n − 1 (packing 0
    is ``spec`` itself; the others are named ``NAME#seedK``)."""
    check_seeds(n)
    if n == 1:
        return [spec]
    return [spec] + [with_overrides(spec, {"sand": {"seed": seed_of(spec, j)}}).model_copy(
        update={"name": f"{spec.name}#seed{seed_of(spec, j)}"}) for j in range(1, n)]


def _number(x) -> float:
    if isinstance(x, bool):
        return float(x)
    if isinstance(x, (int, float)):
        return float(x)
    return math.nan


def stats(values) -> tuple[float, float, int]:
    """(mean, sample SD with ddof = 1, n) of ``values``; NaN SD for n < 2, NaN mean for n = 0.
    A value that is not a finite number makes the mean and the SD NaN (n counts it)."""
    v = np.array([_number(x) for x in values], float)
    n = len(v)
    if n == 0:
        return math.nan, math.nan, 0
    mean = float(np.mean(v))
    sd = float(np.std(v, ddof=1)) if n > 1 else math.nan
    return mean, sd, n


def modal(labels) -> str | None:
    """The most frequent label (strings only; a tie goes to the one that comes first)."""
    labs = [x for x in labels if isinstance(x, str) and x]
    if not labs:
        return None
    counts = Counter(labs)
    best = max(counts.values())
    return next(x for x in labs if counts[x] == best)


def aggregate(per_seed: list[dict]) -> tuple[dict, dict]:
    """(mean, sd) over the packings of every key of ``per_seed`` (one dict per packing):
    numbers by :func:`stats` (NaN where a packing lacks the key); ``regime``: the modal one;
    ``complete``: true only when every packing's answer is."""
    mean: dict = {}
    sd: dict = {}
    for k in dict.fromkeys(k for v in per_seed for k in v):
        vals = [v.get(k) for v in per_seed]
        if k == "regime":
            mean[k] = modal(vals)
        elif k in ("complete", "final"):  # true only when every packing's is
            mean[k] = bool(all(bool(x) for x in vals))
        elif k == "densified":  # any packing's core densified
            mean[k] = bool(any(bool(x) for x in vals))
        elif k == "warning_codes":  # the codes any packing warned of
            mean[k] = sorted(set().union(*(x or [] for x in vals)))
        elif all(isinstance(x, (int, float)) and not isinstance(x, bool) or x is None
                 for x in vals):
            mean[k], sd[k], _ = stats(vals)
    return mean, sd


def spread_bounds(mean: float, sd: float, values) -> tuple[float, float, str]:
    """The error bar of one point: (low, high, kind); ``kind`` "sd" (mean ± 1 SD, n ≥ 3),
    "range" (the min–max, n = 2) or "" (one packing: no bar)."""
    v = np.array([_number(x) for x in values], float)
    v = v[np.isfinite(v)]
    if len(v) >= 3 and math.isfinite(sd):
        return mean - sd, mean + sd, "sd"
    if len(v) == 2:
        return float(v.min()), float(v.max()), "range"
    return mean, mean, ""


class Spread:
    """One quantity over the packings of a point: the finished packings' values (seed order;
    a packing that did not finish is left out) and the count asked for."""

    def __init__(self, values, n_seeds: int | None = None):
        v = np.array([_number(x) for x in values], float)
        self.values = tuple(float(x) for x in v[np.isfinite(v)])
        self.n_seeds = len(v) if n_seeds is None else int(n_seeds)
        self.mean, self.sd, self.n = stats(self.values)
        self.lo, self.hi, self.kind = spread_bounds(self.mean, self.sd, self.values)

    def __bool__(self) -> bool:
        return self.n > 0

    def text(self, nd: int = 3) -> str:
        """``"1.234 ± 0.012"`` (n ≥ 3), ``"1.234 (1.22–1.25)"`` (two packings) or ``"1.234"``."""
        m = f"{self.mean:.{nd}f}"
        if self.kind == "sd":
            return f"{m} ± {self.sd:.{nd}f}"
        if self.kind == "range":
            return f"{m} ({self.lo:.{nd}f}–{self.hi:.{nd}f})"
        return m


def band(curves: list[tuple], t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, low, high) of several packings' curves ``[(t_j, y_j)]`` on the times ``t`` that all of
    them cover: mean ± 1 SD with three or more, the min–max with two."""
    t = np.asarray(t, float)
    end = min(float(np.asarray(tj)[-1]) for tj, _ in curves)
    t = t[t <= end]
    ys = np.array([np.interp(t, tj, yj) for tj, yj in curves])
    if len(curves) >= 3:
        m, s = ys.mean(axis=0), ys.std(axis=0, ddof=1)
        return t, m - s, m + s
    return t, ys.min(axis=0), ys.max(axis=0)
