"""Beam throughput: the clamped-sandwich preset to its default end, and the beam's FE kernel
against the plate's, per element, in the same run.

    python benchmarks/beam.py [--json] [--preset clamped-sandwich] [--t-end SECONDS]
                              [--kernel-steps N]

1. **The run**: the preset through ``sandslug.run.run`` (discs on the quad-meshed beam), to its
   default end or ``--t-end``: wall time, steps, disc-steps/s and element-steps/s (elements × steps
   over the wall time of the whole coupled run).
2. **The kernels**: ``--kernel-steps`` FE-only steps (``sandslug.fe.solver.step``, no discs) of
   the beam's model (SRI quadrilaterals, 4 Gauss points each, J2 faces, foam core) and of the
   G-III plate's (constant-strain triangles), each given a uniform velocity of 10 m/s into its
   support so that the laws work: element-steps/s of each and their ratio (the issue's target:
   the beam's within 2× of the plate's per element), and per Gauss point.

Single core (NUMBA_NUM_THREADS=1); the kernels' best of 3 timings. The last stdout line is JSON;
nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sandslug.fe import solver as S  # noqa: E402
from sandslug.run import run  # noqa: E402
from sandslug.scenarios.model import build_model  # noqa: E402
from sandslug.spec import load_preset, with_overrides  # noqa: E402


def kernel_rate(model, steps: int, repeats: int = 3) -> float:
    """Element-steps per second of ``steps`` FE-only steps of ``model`` (best of ``repeats``)."""
    best = np.inf
    for _ in range(repeats + 1):  # the first call compiles
        st = S.init_state(model)
        st.v[:, 1] = -10.0
        st.v[model.supports.fixed != 0] = 0.0
        dt = 0.5 * S.stable_dt(model.mesh, model.mtab)
        t0 = time.perf_counter()
        S.step(model, st, dt, None, steps)
        best = min(best, time.perf_counter() - t0)
    return model.mesh.n_elements * steps / best


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--preset", default="clamped-sandwich")
    ap.add_argument("--t-end", type=float, default=None, help="s (default: the preset's)")
    ap.add_argument("--kernel-steps", type=int, default=2000)
    a = ap.parse_args(argv)

    sp = load_preset(a.preset)
    if a.t_end is not None:
        sp = with_overrides(sp, {"run": {"t_end": a.t_end}})
    beam_model = build_model(sp)
    plate_model = build_model(load_preset("G-III"))
    beam = kernel_rate(beam_model, a.kernel_steps)
    plate = kernel_rate(plate_model, a.kernel_steps)

    t0 = time.perf_counter()
    res = run(sp)
    wall = time.perf_counter() - t0
    n_steps, n_el = int(res.info["n_steps"]), int(res.info["n_elements"])
    out = {
        "benchmark": "beam",
        "preset": a.preset,
        "t_end_s": float(res.info.get("t_end", np.nan)),
        "wall_time_s": wall,
        "n_steps": n_steps,
        "n_particles": int(res.info["n_particles"]),
        "n_elements": n_el,
        "element_steps_per_s": n_el * n_steps / wall,
        "disc_steps_per_s": res.info["n_particles"] * n_steps / wall,
        "momentum_balance_error": float(res.info["momentum_balance_error"]),
        "kernel_beam_element_steps_per_s": beam,
        "kernel_plate_element_steps_per_s": plate,
        "kernel_ratio_plate_over_beam_per_element": plate / beam,
        "kernel_ratio_per_gauss_point": plate / (4.0 * beam),
        "kernel_beam_elements": int(beam_model.mesh.n_elements),
        "kernel_plate_elements": int(plate_model.mesh.n_elements),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    if not a.json:
        for k, v in out.items():
            print(f"{k:45s} {v}", file=sys.stderr)
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
