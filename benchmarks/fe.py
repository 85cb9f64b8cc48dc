"""FE kernel throughput: the numba step vs a plain vectorised NumPy CST step, same mesh, same run.

    python benchmarks/fe.py [--json] [--steps N] [--preset G-III] [--lateral-size M]

The mesh is the preset's buffer plate (default G-III, W = 10 mm, the engine's default lateral size)
under the pulse load p_0, so the foam yields while it is timed. Both kernels do the same physics
per step: lumped-mass central difference with the supports, the mid-step velocity gradient, the
Hughes–Winget rotation, the elastic predictor, the foam's implicit over-stress return (NumPy: a
fixed 3 Gauss–Seidel sweeps, vectorised with masks) and the internal forces (NumPy: np.bincount
scatter). Single core (NUMBA_NUM_THREADS=1); each kernel's best of ``--repeats`` timings. The last stdout line is JSON; it never asserts a time.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sandslug.fe import materials as M  # noqa: E402
from sandslug.fe import solver as S  # noqa: E402
from sandslug.scenarios.pulse import build_model, pressure_weights, resolve_dt  # noqa: E402
from sandslug.spec import load_preset, with_overrides  # noqa: E402


def numpy_flow(se, ep, Cii, kd, Y0, epsD, H, hard):
    a = np.abs(se)
    k = Cii + kd
    if hard:
        comp = se < 0
        kap = -ep
        Ycur = np.where(comp & (kap > epsD), Y0 + H * (kap - epsD), Y0)
        lam_h = np.where(kap >= epsD, (a - Ycur) / (k + H), (a - Y0) / k)
        cross = (kap < epsD) & (kap + lam_h > epsD)
        # H = inf (lock-up): inf/inf, evaluated everywhere, taken only where an element crosses
        # ε_D (none does in the steps compared)
        with np.errstate(invalid="ignore"):
            lam_h = np.where(cross, (a - Y0 + H * (epsD - kap)) / (k + H), lam_h)
        lam = np.where(comp, lam_h, (a - Y0) / k)
        Y = np.where(comp, Ycur, Y0)
    else:
        lam = (a - Y0) / k
        Y = Y0
    lam = np.where(a > Y, lam, 0.0)
    return np.sign(se) * lam


class NumpyCST:
    """The same step as solver.advance, written as whole-array NumPy operations."""

    def __init__(self, model, state):
        self.model, self.st = model, state
        mesh = model.mesh
        self.tri = mesh.tri
        mt = model.mtab[mesh.mat]
        E, nu = mt[:, M.E], mt[:, M.NU]
        self.lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        self.mu = E / (2 * (1 + nu))
        self.foam = mt[:, M.KIND] == M.FOAM
        fm = mt[self.foam]
        self.Y0, self.epsD, self.H, self.eta = fm[:, M.Y], fm[:, M.EPS_D], fm[:, M.H_T], fm[:, M.ETA]
        s = model.supports
        self.fixed = s.fixed != 0  # (Nn, 2) held dofs
        self.contact = s.contact != 0
        self.nn = mesh.n_nodes
        self.idx = [self.tri[:, j] for j in range(3)]

    def step(self, dt, f_ext):
        st = self.st
        x, v, m = st.x, st.v, st.m
        v += dt * (f_ext - st.f_int) / m[:, None]
        v[self.fixed] = 0.0
        pen = self.contact & (x[:, 1] + dt * v[:, 1] < 0)
        v[pen, 1] = -x[pen, 1] / dt
        x += dt * v
        i1, i2, i3 = self.idx
        xm = x - 0.5 * dt * v
        X1, X2, X3 = xm[i1], xm[i2], xm[i3]
        V1, V2, V3 = v[i1], v[i2], v[i3]
        b1, b2, b3 = X2[:, 1] - X3[:, 1], X3[:, 1] - X1[:, 1], X1[:, 1] - X2[:, 1]
        c1, c2, c3 = X3[:, 0] - X2[:, 0], X1[:, 0] - X3[:, 0], X2[:, 0] - X1[:, 0]
        a2m = (X2[:, 0] - X1[:, 0]) * (X3[:, 1] - X1[:, 1]) - (X3[:, 0] - X1[:, 0]) * (X2[:, 1] - X1[:, 1])
        inv = 1.0 / a2m
        L11 = (V1[:, 0] * b1 + V2[:, 0] * b2 + V3[:, 0] * b3) * inv
        L12 = (V1[:, 0] * c1 + V2[:, 0] * c2 + V3[:, 0] * c3) * inv
        L21 = (V1[:, 1] * b1 + V2[:, 1] * b2 + V3[:, 1] * b3) * inv
        L22 = (V1[:, 1] * c1 + V2[:, 1] * c2 + V3[:, 1] * c3) * inv
        d11, d22, g12 = L11 * dt, L22 * dt, (L12 + L21) * dt
        aw = 0.25 * dt * (L12 - L21)
        den = 1.0 / (1.0 + aw * aw)
        cs, sn = (1 - aw * aw) * den, 2 * aw * den
        s = st.sig
        cc, ss, csn = cs * cs, sn * sn, cs * sn
        r11 = cc * s[:, 0] + 2 * csn * s[:, 3] + ss * s[:, 1]
        r22 = ss * s[:, 0] - 2 * csn * s[:, 3] + cc * s[:, 1]
        r12 = -csn * s[:, 0] + (cc - ss) * s[:, 3] + csn * s[:, 1]
        tr = d11 + d22
        t = np.empty_like(s)
        t[:, 0] = r11 + self.lam * tr + 2 * self.mu * d11
        t[:, 1] = r22 + self.lam * tr + 2 * self.mu * d22
        t[:, 2] = s[:, 2] + self.lam * tr
        t[:, 3] = r12 + self.mu * g12
        f = self.foam
        if f.any():
            lam, mu = self.lam[f], self.mu[f]
            Cn, kd = lam + 2 * mu, self.eta / dt
            tf = t[f]
            ep = st.epsp[f]
            p1 = p2 = p3 = 0.0
            for _ in range(3):
                p1 = numpy_flow(tf[:, 0] - lam * (p2 + p3), ep[:, 0], Cn, kd, self.Y0, self.epsD, self.H, False)
                p2 = numpy_flow(tf[:, 1] - lam * (p1 + p3), ep[:, 1], Cn, kd, self.Y0, self.epsD, self.H, True)
                p3 = numpy_flow(tf[:, 2] - lam * (p1 + p2), ep[:, 2], Cn, kd, self.Y0, self.epsD, self.H, False)
            pg = numpy_flow(tf[:, 3], ep[:, 3], mu, kd, self.Y0, self.epsD, self.H, False)
            ptr = p1 + p2 + p3
            tf[:, 0] -= lam * ptr + 2 * mu * p1
            tf[:, 1] -= lam * ptr + 2 * mu * p2
            tf[:, 2] -= lam * ptr + 2 * mu * p3
            tf[:, 3] -= mu * pg
            t[f] = tf
            ep[:, 0] += p1
            ep[:, 1] += p2
            ep[:, 2] += p3
            ep[:, 3] += pg
            st.epsp[f] = ep
        st.sig[:] = t
        Y1, Y2, Y3 = x[i1], x[i2], x[i3]
        b = [Y2[:, 1] - Y3[:, 1], Y3[:, 1] - Y1[:, 1], Y1[:, 1] - Y2[:, 1]]
        c = [Y3[:, 0] - Y2[:, 0], Y1[:, 0] - Y3[:, 0], Y2[:, 0] - Y1[:, 0]]
        fx = np.zeros(self.nn)
        fy = np.zeros(self.nn)
        for j in range(3):
            fx += np.bincount(self.idx[j], 0.5 * (t[:, 0] * b[j] + t[:, 3] * c[j]), self.nn)
            fy += np.bincount(self.idx[j], 0.5 * (t[:, 3] * b[j] + t[:, 1] * c[j]), self.nn)
        st.f_int[:, 0] = fx
        st.f_int[:, 1] = fy


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--numpy-steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--preset", default="G-III")
    ap.add_argument("--lateral-size", type=float, default=None)
    a = ap.parse_args(argv)
    spec = load_preset(a.preset)
    if a.lateral_size is not None:
        spec = with_overrides(spec, {"target": {"lateral_size": a.lateral_size}})
    model = build_model(spec)
    dt, lim = resolve_dt(spec, model)
    f = spec.sand.p0 * pressure_weights(model.mesh)
    ne = model.mesh.n_elements

    # numba: compile, then time (best of `repeats`: the machine may be shared)
    st = S.init_state(model)
    S.step(model, st, dt, f, 5)
    st = S.init_state(model)
    t_nb = math.inf
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        S.step(model, st, dt, f, a.steps)
        t_nb = min(t_nb, time.perf_counter() - t0)
    nb_rate = ne * a.steps / t_nb

    # the NumPy kernel on the same mesh, from the same start, best of `repeats` too
    st2 = S.init_state(model)
    npk = NumpyCST(model, st2)
    npk.step(dt, f)
    t_np = math.inf
    for _ in range(a.repeats):
        st2 = S.init_state(model)
        npk = NumpyCST(model, st2)
        t0 = time.perf_counter()
        for _ in range(a.numpy_steps):
            npk.step(dt, f)
        t_np = min(t_np, time.perf_counter() - t0)
    np_rate = ne * a.numpy_steps / t_np

    # same physics: both kernels from rest for numpy_steps steps
    st3 = S.init_state(model)
    S.step(model, st3, dt, f, a.numpy_steps)
    diff = float(np.abs(st3.sig - st2.sig).max() / max(np.abs(st3.sig).max(), 1e-300))

    out = {
        "benchmark": "fe",
        "preset": a.preset,
        "n_elements": int(ne),
        "n_nodes": int(model.mesh.n_nodes),
        "lateral_size": float(model.mesh.width / model.mesh.n_columns),
        "dt": dt,
        "dt_fe_stable": lim,
        "steps": a.steps,
        "repeats": a.repeats,
        "element_steps_per_s": nb_rate,
        "numpy_steps": a.numpy_steps,
        "numpy_element_steps_per_s": np_rate,
        "ratio": nb_rate / np_rate,
        "numpy_vs_numba_max_rel_stress_diff": diff,
        "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", "0")),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    if not a.json:
        print(f"{a.preset}: {ne} elements; numba {nb_rate:.3e} element-steps/s, "
              f"NumPy {np_rate:.3e}, ratio {nb_rate / np_rate:.1f}x")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
