"""Speed of the regime map: points per second of ``regime_map`` on a 400 × 400 grid against a
per-point ``solve_ivp`` baseline (the paper used MATLAB's ode23 point by point), same run.

Prints one JSON line (with ``--json``, nothing else). Accuracy of the fast map against the
baseline on the sampled points is reported beside the speed.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from sandslug.lumped import regime_map, solve


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--sample", type=int, default=200)
    a = ap.parse_args()

    regime_map(n=8)  # compile (cached) outside the timing
    t = time.perf_counter()
    ds = regime_map(n=a.n)
    t_map = time.perf_counter() - t
    map_rate = a.n * a.n / t_map

    rng = np.random.default_rng(0)
    ii = rng.integers(0, a.n, a.sample)
    jj = rng.integers(0, a.n, a.sample)
    worst = 0.0
    t = time.perf_counter()
    res = [solve(float(ds.sigma_bar[j]), float(ds.H_bar[i])) for i, j in zip(ii, jj)]
    t_base = time.perf_counter() - t
    for r, i, j in zip(res, ii, jj):
        worst = max(worst, abs(r.eps_c_max_over_eps_D - float(ds.eps_c_max_over_eps_D[i, j])))
    base_rate = a.sample / t_base
    # a looser, ode23-like baseline (the paper's solver), on the same sample
    t = time.perf_counter()
    loose = [solve(float(ds.sigma_bar[j]), float(ds.H_bar[i]), method="RK23", rtol=1e-6,
                   atol=1e-9) for i, j in zip(ii, jj)]
    t_loose = time.perf_counter() - t
    worst_loose = max(abs(r.eps_c_max_over_eps_D - q.eps_c_max_over_eps_D)
                      for r, q in zip(res, loose))
    out = {
        "benchmark": "lumped_map",
        "grid": [a.n, a.n],
        "map_points_per_s": map_rate,
        "map_wall_s": t_map,
        "baseline": "scipy solve_ivp (DOP853, rtol 1e-11) per point",
        "baseline_points_per_s": base_rate,
        "baseline_sample": a.sample,
        "ratio": map_rate / base_rate,
        "target_ratio": 100.0,
        "max_abs_error_eps_c_max_over_eps_D": worst,
        "baseline_ode23_like": "solve_ivp RK23, rtol 1e-6, atol 1e-9 per point",
        "baseline_ode23_like_points_per_s": a.sample / t_loose,
        "ratio_ode23_like": map_rate / (a.sample / t_loose),
        "baseline_ode23_like_max_abs_error": worst_loose,
        "numba_threads": int(__import__("numba").get_num_threads()),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
