"""The same slug momentum on the same clamped plate as the slug's diameter grows (issue 23
item 7): a study a 2D tool cannot make.

    python benchmarks/diameter_study.py [--out DIR] [--ratios 0.2,0.4,0.6,0.8,1.0]
        [--diameter 1.2e-3] [--t-end 1.0e-3] [--json]

The plate: ``clamped-circular-3d``'s (clamped circular steel, R = 100 mm, H = 5 mm, σ_y =
300 MPa, quarter model). The slug: its reference (d_0 = 40 mm across, H = 20 mm, ρ̄_0 = 0.2,
v_0 = 200 m/s) with its diameter d = ratio × 2R and ρ̄ = ρ̄_0 (d_0/d)², so that its momentum
ρ̄ ρ_s H v_0 π d²/4, its height, speed and passage time H/v_0 (the load stays impulsive), and its
sphere count stay the same; only how the momentum is spread over the plate changes. Spheres of
D = ``--diameter`` (coarse: 1,389 in the quarter model; the particle size is a numerical choice,
docs/validation_3d.md). Each run goes through ``pipeline.simulate_to`` to ``--t-end``.

Beside the runs, at ratio 1 (the slug's momentum spread uniformly over the plate: V = I/(ρ H π
R²)): Jones' approximate method for the circular plate (circumscribing and inscribing yield
curves) and, the 2D per-metre answer, Jones' clamped beam of half-span L = R under the same
V. Writes ``DIR/diameter_study.json`` and ``DIR/diameter_study.png`` (w_max/H and w_final/H,
I_f/I_0 and I_t^max/I_0 against d/2R).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/diameter_study")
    ap.add_argument("--ratios", default="0.2,0.4,0.6,0.8,1.0")
    ap.add_argument("--diameter", type=float, default=1.2e-3)
    ap.add_argument("--t-end", type=float, default=1.0e-3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()

    from sandslug.lumped import beams as B
    from sandslug.lumped import plates as LP
    from sandslug.pipeline import simulate_to
    from sandslug.spec import load_preset, with_overrides

    base = load_preset("clamped-circular-3d")
    sand, plate = base.sand, base.target
    R, Hp = plate.radius, plate.face_thickness
    d0, rho0 = sand.width, sand.rho_bar
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for ratio in (float(r) for r in a.ratios.split(",")):
        d = ratio * 2.0 * R
        rho = rho0 * (d0 / d) ** 2
        sp = with_overrides(base, {"sand": {"width": d, "rho_bar": rho, "diameter": a.diameter},
                                   "run": {"t_end": a.t_end, "frames": 0}})
        t0 = time.perf_counter()
        s = simulate_to(out / f"ratio_{ratio:.2f}", sp, overwrite=True)
        rows.append({"d_over_2R": ratio, "slug_diameter": d, "rho_bar": rho,
                     "n_particles": s["n_particles"], "w_max_over_H": s["w_max"] / Hp,
                     "w_final_over_H": s["w_final"] / Hp,
                     "I_f_over_I0": s["I_sand_total"] / s["slug_momentum_total"],
                     "I_t_max_over_I0": s["I_t_max_over_I0"],
                     "momentum_balance_error": s["momentum_balance_error"],
                     "wall_s": time.perf_counter() - t0, "complete": s["complete"]})
        print(json.dumps(rows[-1]), flush=True)
    P = sand.I0 * math.pi * (0.5 * d0) ** 2  # the slug's momentum, N s
    V = P / (plate.density * Hp * math.pi * R * R)
    jp = LP.monolithic(plate.density, V, R, Hp, plate.face_yield)
    jb = B.impulsive_beam(plate.density, V, R, Hp, plate.face_yield)
    ref = {"slug_momentum": P, "uniform_velocity": V, "jones_plate_lambda": jp.lam,
           "jones_plate_W_circ_over_H": jp.W_circ / Hp, "jones_plate_W_insc_over_H": jp.W_insc / Hp,
           "jones_beam_W_over_H": jb.W_jones / Hp,
           "elastic_energy_ratio_note": "E_r = K/U_e is small here: the rigid-plastic limits "
                                        "bound the permanent deflection only where E_r >> 1"}
    res = {"rows": rows, "reference": ref, "particle_diameter": a.diameter, "t_end": a.t_end}
    (out / "diameter_study.json").write_text(json.dumps(res, indent=1))
    _figure(res, out / "diameter_study.png")
    if a.json:
        print(json.dumps(res))


def _figure(res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, ref = res["rows"], res["reference"]
    x = [r["d_over_2R"] for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.5, 3.8), layout="constrained")
    a1.plot(x, [r["w_max_over_H"] for r in rows], "o-", label=r"$w_{max}/H$ (3D)")
    a1.plot(x, [r["w_final_over_H"] for r in rows], "s--", label=r"$w_{final}/H$ (3D)")
    a1.errorbar([1.0], [0.5 * (ref["jones_plate_W_circ_over_H"] + ref["jones_plate_W_insc_over_H"])],
                yerr=[[0.5 * (ref["jones_plate_W_insc_over_H"] - ref["jones_plate_W_circ_over_H"])]],
                fmt="k^", capsize=3, label="Jones plate, uniform impulse")
    a1.plot([1.0], [ref["jones_beam_W_over_H"]], "kv", label="Jones beam L = R (2D per metre)")
    a1.set_xlabel(r"slug diameter / plate diameter $d/2R$")
    a1.set_ylabel(r"deflection at the centre / $H$")
    a1.legend(fontsize=8)
    a2.plot(x, [r["I_f_over_I0"] for r in rows], "o-", label=r"$I_f/I_0$ (sand on the plate)")
    a2.plot(x, [r["I_t_max_over_I0"] for r in rows], "s--", label=r"$I_t^{max}/I_0$ (supports)")
    a2.axhline(1.0, color="grey", lw=0.6, ls=":")
    a2.set_xlabel(r"$d/2R$")
    a2.set_ylabel(r"momentum / slug's $I_0$")
    a2.legend(fontsize=8)
    fig.suptitle(f"the same slug momentum ({ref['slug_momentum']:.3g} N s) on the "
                 "clamped-circular-3d plate", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
