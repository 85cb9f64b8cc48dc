"""Coupled DEM/FE speed: G-III unattached to its default end, and where the time goes.

    python benchmarks/coupled.py [--json] [--preset G-III] [--attachment unattached]

1. The whole run (``sandslug.run.run``), wall time after a warm-up run has compiled the kernels.
2. The fractions spent in discs, elements and coupling, measured on the run's own state at
   t̄ = 0.5 (mid-crush, sand in contact): the same number of steps of (a) the discs alone
   (``dem.integrate.run_steps``), (b) the structure alone (``fe.solver.advance``), (c) the
   disc–surface contact alone (``coupling.surface_forces``), each on a copy of that state.
3. An estimate of Fig. 17 (2 attachments × 3 H̄ × 8 σ̄_c) from a sample of its points, per core.

The last stdout line is JSON; it never asserts a time.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from sandslug.scenarios.coupled import CoupledStepper, default_t_end  # noqa: E402
from sandslug.coupling import N_OUT, Surface, surface_forces  # noqa: E402
from sandslug.dem.integrate import run_steps  # noqa: E402
from sandslug.fe import solver as S  # noqa: E402
from sandslug.run import run  # noqa: E402
from sandslug.spec import load_preset, with_overrides  # noqa: E402

FIG17_SIGMA = [0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.2, 2.0]
FIG17_H = [0.2, 1.0, 10.0]


@njit(cache=True)
def _couple_n(n, d, law, surf, xn, vn, dt):
    for _ in range(n):
        d.f[:, :] = 0.0
        d.tq[:] = 0.0
        surf.f_ext[:, :] = 0.0
        surface_forces(d, law, surf, xn, vn, dt)


def fractions(spec, n=2000):
    st = CoupledStepper(spec)
    st.advance(1 << 60, 0.5 * spec.sand.time_unit)
    d, fe, mod = st.dem, st.fe, st.model

    def timed(fn):
        fn(10)  # compile / warm
        t = time.perf_counter()
        fn(n)
        return time.perf_counter() - t

    def dem_alone(k):
        dd = copy.deepcopy(d)
        run_steps(k, dd.discs, dd.pairs, dd.walls, dd.law, dd.box, float(st.dt))

    def fe_alone(k):
        f2 = copy.deepcopy(fe)
        S.advance(S.state_arrays(f2), S.model_arrays(mod), st.f_ext.copy(), float(st.dt), int(k))

    def couple_alone(k):
        _couple_n(k, d.discs._replace(f=d.f.copy(), tq=d.tq.copy()), d.law,
                  Surface(st.top, st.xs_hist.copy(), st.f_ext.copy(), np.zeros(N_OUT)), fe.x,
                  fe.v, float(st.dt))

    def all_together(k):
        s2 = copy.deepcopy(st)
        s2._kernel(k)

    tt = {"discs": timed(dem_alone), "elements": timed(fe_alone),
          "coupling": timed(couple_alone)}
    t_all = timed(all_together)
    tot = sum(tt.values())
    return {"steps": n, "n_particles": int(d.n), "n_elements": int(mod.mesh.n_elements),
            "fused_step_us": 1e6 * t_all / n,
            "fractions": {k: v / tot for k, v in tt.items()},
            "component_step_us": {k: 1e6 * v / n for k, v in tt.items()}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--preset", default="G-III")
    ap.add_argument("--attachment", default="unattached")
    ap.add_argument("--fig17-sample", type=int, default=4, help="points timed for the estimate")
    a = ap.parse_args()
    spec = with_overrides(load_preset(a.preset), {"target": {"attachment": a.attachment}})
    # warm-up: compile every kernel on a short run
    run(with_overrides(spec, {"sand": {"width": 2e-3}, "run": {"t_end_bar": 0.05}}))
    t = time.perf_counter()
    res = run(spec)
    wall = time.perf_counter() - t
    st = CoupledStepper(spec)
    out = {
        "benchmark": "coupled",
        "case": f"{a.preset} {a.attachment}, W = {spec.sand.width} m, default end",
        "t_end_s": default_t_end(spec),
        "wall_time_s": wall,
        "n_steps": res.info["n_steps"],
        "steps_per_s": res.info["n_steps"] / wall,
        "n_particles": res.info["n_particles"],
        "n_elements": res.info["n_elements"],
        "dt_s": res.info["dt"], "dt_min_s": res.info.get("dt_min"),
        "momentum_balance_error": res.info["momentum_balance_error"],
    }
    out.update(fractions(spec))
    # Fig. 17 estimate from a sample of its 48 points
    rng = np.random.default_rng(0)
    pts = [(s, h, att) for s in FIG17_SIGMA for h in FIG17_H for att in ("attached", "unattached")]
    sample = [pts[i] for i in rng.choice(len(pts), size=min(a.fig17_sample, len(pts)),
                                         replace=False)]
    times = []
    for s, h, att in sample:
        sp = with_overrides(load_preset("G-III"), {"target": {"sigma_bar": s, "H_bar": h,
                                                               "attachment": att}})
        t = time.perf_counter()
        run(sp)
        times.append(time.perf_counter() - t)
    est = float(np.mean(times)) * len(pts)
    out["fig17"] = {"points": len(pts), "sampled": [list(p) for p in sample],
                    "sample_wall_s": times, "estimate_one_core_s": est,
                    "estimate_two_workers_s": est / 2, "target_s": 1800.0}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
