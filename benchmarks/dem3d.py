"""Throughput of the 3D sphere engine on the rigid-3d slug, at 1 thread and at every thread count up
to the cores (time loop only).

    python benchmarks/dem3d.py [--json] [--steps N] [--pre N] [--preset rigid-3d] [--repeats R]

Builds the preset's slug (rigid-3d: a quarter of a cylinder 20 mm across, H = 10 mm, ρ̄ = 0.2,
37,500 spheres), advances ``pre`` steps so that the front has struck the target (contacts,
rebuilds and the target all active), then times ``steps`` steps at each thread count,
alternating the counts ``repeats`` times on the same state copy, and keeps the best of each.
Prints one line per measurement and, with ``--json``, a last line of JSON:
``{"preset", "n_particles", "steps", "threads": [{"n", "particle_steps_per_s",
"ns_per_particle_step", "cpu_ns_per_particle_step"}], "speedup": {"2": ...}, "bitwise_same": true,
"ns_per_particle_step_1", "rebuilds_per_step"}`` (every thread count gave the same bits after the
timed steps; cpu_ns: the process's CPU time, all threads, per sphere-step: on a loaded machine
the wall time also holds the other processes' share, the CPU time much less so).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import time

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", str(os.cpu_count() or 1))

import numba  # noqa: E402

from sandslug.scenarios.rigid3d import build_system  # noqa: E402
from sandslug.spec import load_preset, with_overrides  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--pre", type=int, default=1200)
    ap.add_argument("--preset", default="rigid-3d")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    spec = load_preset(a.preset)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    s, dt, t_e, slug = build_system(with_overrides(spec, {"run": {"threads": None}}))
    s.advance(2)  # compile
    s.advance(a.pre)
    start = copy.deepcopy(s.state())
    counts = list(range(1, numba.config.NUMBA_NUM_THREADS + 1))
    best: dict[int, float] = {}
    cpu: dict[int, float] = {}
    finals: dict[int, np.ndarray] = {}
    for _ in range(a.repeats):
        for n in counts:
            numba.set_num_threads(n)
            s.restore(copy.deepcopy(start))
            r0 = s.n_rebuilds
            t0 = time.perf_counter()
            c0 = time.process_time()
            s.advance(a.steps)
            wall = time.perf_counter() - t0
            c = (time.process_time() - c0) * 1e9 / (s.n * a.steps)
            rebuilds = (s.n_rebuilds - r0) / a.steps
            rate = s.n * a.steps / wall
            best[n] = max(best.get(n, 0.0), rate)
            cpu[n] = min(cpu.get(n, math.inf), c)
            finals[n] = np.concatenate([s.x.ravel(), s.v.ravel(), s.w.ravel()])
            print(f"threads {n}: {rate:.4g} sphere-steps/s ({1e9 / rate:.1f} ns/sphere-step)",
                  flush=True)
    same = all(np.array_equal(finals[counts[0]], f) for f in finals.values())
    out = dict(preset=a.preset, n_particles=s.n, steps=a.steps, pre=a.pre,
               pair_contacts=int(s.n_pair_contacts), target_contacts=int(s.n_target_contacts),
               threads=[dict(n=n, particle_steps_per_s=best[n],
                             ns_per_particle_step=1e9 / best[n], cpu_ns_per_particle_step=cpu[n])
                        for n in counts],
               speedup={str(n): best[n] / best[1] for n in counts}, bitwise_same=bool(same),
               ns_per_particle_step_1=1e9 / best[1], rebuilds_per_step=rebuilds)
    if a.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
