"""Throughput of the DEM engine on the rigid-target slug (time loop only).

    python benchmarks/dem.py [--json] [--steps N] [--widths 0.01,0.1,1.0] [--no-lammps]

Builds the rigid-target slug (paper defaults, H = 10 mm, ρ̄ = 0.2) at each width, compiles the
kernels with a short warm-up run, then times ``steps`` steps from the moment the slug's front
reaches the target (so contacts, rebuilds and wall forces are all active). Prints one line per case
and, with ``--json``, a last line of JSON:
``{"cases": [{"width", "n_particles", "particle_steps_per_s", ...}], "scaling_exponent", "lammps"}``.
The scaling exponent is the slope of log(wall time per step) against log(N) (1 = O(N)).
When ``import lammps`` works (optional; see docs), the same problem runs serially in LAMMPS and the
ratio is reported; otherwise ``"lammps": null``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sandslug.dem.rigid import build_rigid_system  # noqa: E402
from sandslug.spec import load_preset, with_overrides  # noqa: E402


def spec_for(width: float):
    return with_overrides(load_preset("rigid"), {"sand": {"width": width}})


def time_case(width: float, steps: int, pre: int) -> dict:
    s, dt, t_e, rho = build_rigid_system(spec_for(width))
    s.advance(pre)  # warm-up: JIT (cached) and the impact has started
    reb0 = s.n_rebuilds
    t0 = time.perf_counter()
    s.advance(steps)
    wall = time.perf_counter() - t0
    return dict(width=width, n_particles=s.n, steps=steps, wall_s=wall,
                particle_steps_per_s=s.n * steps / wall,
                rebuilds=s.n_rebuilds - reb0, pair_contacts=int(s.n_pair_contacts),
                target_contacts=int(s.n_target_contacts))


def lammps_case(width: float, steps: int, pre: int):
    """The same slug in LAMMPS (serial), or None when the lammps module is missing."""
    try:
        import ctypes
        import glob

        for lib in glob.glob(os.path.join(sys.prefix, "lib", "libmpi.so*")):
            ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
        import lammps  # noqa: F401
    except Exception:
        return None
    from sandslug.dem.lammps import export_lammps

    spec = spec_for(width)
    with tempfile.TemporaryDirectory() as d:
        info = export_lammps(spec, d, wall_friction=0.0)
        script = info["input"].read_text().splitlines()
        body = [ln for ln in script if not ln.startswith(("run ", "fix             pfout",
                                                          "thermo "))]
        cwd = os.getcwd()
        os.chdir(d)
        try:
            lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none"])
            for ln in body:
                lmp.command(ln)
            lmp.command("thermo 1000000")
            lmp.command(f"run {pre}")
            t0 = time.perf_counter()
            lmp.command(f"run {steps}")
            wall = time.perf_counter() - t0
            n = int(lmp.get_natoms())
            version = lmp.version()
            lmp.close()
        finally:
            os.chdir(cwd)
    return dict(width=width, n_particles=n, steps=steps, wall_s=wall,
                particle_steps_per_s=n * steps / wall, version=version,
                note="frictionless walls in both codes' wall/gran (28Mar23-2026 radius factor)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--pre", type=int, default=200, help="steps before timing (impact begun)")
    ap.add_argument("--widths", default="0.01,0.1,1.0")
    ap.add_argument("--no-lammps", action="store_true")
    a = ap.parse_args(argv)
    widths = [float(w) for w in a.widths.split(",")]
    # compile once on a tiny slug so that no case pays for JIT
    build_rigid_system(spec_for(2e-3))[0].advance(5)
    cases = []
    for w in widths:
        c = time_case(w, a.steps, a.pre)
        cases.append(c)
        print(f"W = {w:g} m: N = {c['n_particles']}, {c['particle_steps_per_s']:.3e} "
              f"particle-steps/s ({c['wall_s']:.3f} s for {a.steps} steps, "
              f"{c['rebuilds']} rebuilds)", flush=True)
    n = np.array([c["n_particles"] for c in cases], float)
    tps = np.array([c["wall_s"] / c["steps"] for c in cases])
    expo = float(np.polyfit(np.log(n), np.log(tps), 1)[0]) if len(cases) > 1 else None
    print(f"scaling exponent (time per step ~ N^k): {expo}")
    lam = None
    if not a.no_lammps:
        mid = widths[min(1, len(widths) - 1)]
        lc = lammps_case(mid, a.steps, a.pre)
        if lc is not None:
            ours = next(c for c in cases if c["width"] == mid)
            # like for like: sandslug with frictionless walls too
            fr = with_overrides(spec_for(mid), {"sand": {"wall_friction": 0.0}})
            s = build_rigid_system(fr)[0]
            s.advance(a.pre)
            t0 = time.perf_counter()
            s.advance(a.steps)
            ours_fr = s.n * a.steps / (time.perf_counter() - t0)
            lam = dict(lc, sandslug_particle_steps_per_s=ours_fr,
                       ratio_sandslug_over_lammps=ours_fr / lc["particle_steps_per_s"],
                       sandslug_walls_friction_particle_steps_per_s=ours["particle_steps_per_s"])
            print(f"LAMMPS {lc['version']}: {lc['particle_steps_per_s']:.3e} particle-steps/s; "
                  f"sandslug/LAMMPS = {lam['ratio_sandslug_over_lammps']:.2f}")
        else:
            print("LAMMPS: not installed (pip install 'lammps[mpi]' in a separate venv)")
    if a.json:
        print(json.dumps({"cases": cases, "scaling_exponent": expo, "lammps": lam}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
