"""3D FE throughput: hex element-steps per second of fe/hex.py at 1 and N threads, same run.

    python benchmarks/fe3d.py [--json] [--steps N] [--repeats R] [--threads N] [--plan H]

The `plate-impulse-3d` plate (clamped circular steel, R = 100 mm, H = 5 mm, 4 hexes through the
thickness, plan elements ``--plan`` m (default 3.5 mm: 2700 hexes, above the serial threshold solver3d.PARALLEL_MIN_HEXES), quarter model; J2 at σ_y = 300 MPa, V_0 = 50 m/s so that
it yields) advances ``--steps`` steps in a child process per thread count, alternating
1, N, 1, N … ``--repeats`` times (the machine may be shared: the range is reported, not only the
best). Each child compiles (cached), warms up, then times its steps. The last stdout line is
JSON: ns per hex-step at each thread count (min, max), hex-steps/s, and the speed-up N vs 1 from
the best of each; it never asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys

CHILD = r"""
import time, json
import numpy as np
from sandslug.fe import materials as M, solver3d as S3
from sandslug.fe.mesh import Layer
from sandslug.fe.mesh3d import plate_mesh
m = plate_mesh("circular", 0.1, [Layer(5e-3, 4, 0)], {plan}, "quarter")
model = S3.FE3Model(m, [M.j2(8000.0, 210e9, 0.3, 300e6)], S3.plate_supports(m, "clamped"))
st = S3.init_state(model); st.v[:, 2] = -50.0; st.v[model.supports.fixed != 0] = 0.0
dt = 0.5 * S3.stable_dt(model)
S3.step(model, st, dt, None, 20)
t0 = time.perf_counter(); S3.step(model, st, dt, None, {steps}); w = time.perf_counter() - t0
print(json.dumps({{"hexes": int(m.n_elements), "seconds": w}}))
"""


def child(threads: int, steps: int, plan: float) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    r = subprocess.run([sys.executable, "-c", CHILD.format(steps=steps, plan=plan)],
                       capture_output=True, text=True, env=env, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--plan", type=float, default=3.5e-3)  # > solver3d.PARALLEL_MIN_HEXES hexes
    a = ap.parse_args(argv)
    ns: dict = {1: [], a.threads: []}
    hexes = 0
    for _ in range(a.repeats):
        for n in (1, a.threads):
            r = child(n, a.steps, a.plan)
            hexes = r["hexes"]
            ns[n].append(1e9 * r["seconds"] / (a.steps * hexes))
            if not a.json:
                print(f"threads {n}: {ns[n][-1]:.0f} ns per hex-step")
    out = {
        "benchmark": "fe3d", "hexes": hexes, "steps": a.steps, "repeats": a.repeats,
        "ns_per_hex_step_1": [min(ns[1]), max(ns[1])],
        f"ns_per_hex_step_{a.threads}": [min(ns[a.threads]), max(ns[a.threads])],
        "hex_steps_per_s_1": 1e9 / min(ns[1]),
        f"hex_steps_per_s_{a.threads}": 1e9 / min(ns[a.threads]),
        "speedup": min(ns[1]) / min(ns[a.threads]),
        "target_ns_per_hex_step_1": 100.0, "target_speedup_2": 1.7,
        "machine": platform.machine(), "cpus": os.cpu_count(),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
