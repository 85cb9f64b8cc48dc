"""``sandslug reproduce``: every figure of the paper with numbers in it, recomputed.

For each figure ``NN`` this writes ``OUT/figNN.png`` (styled after the paper's axes and
normalisations), ``OUT/figNN.nc`` (the data drawn) and ``OUT/facts/figNN.json`` (the paper's
stated numbers beside ours, for the report), then ``OUT/report.html`` (:mod:`sandslug.report`).

Every coupled run goes through the sweep machinery (:func:`sandslug.sweep.run_sweep`) into
``OUT/runs/<base>/points/<key>/``: a run is keyed by its full spec, so figures that need the same
run share it (G-I … G-IV of Figs 6a, 12–16 and 17; the Fig. 17 grid gives Fig. 6b's coupled
points) and re-running ``reproduce`` skips every finished run.

Regime of a coupled run (Figs 5a, 5b), from its history (:func:`classify_regime`):

* **IV** if the plastic core strain stays below 1 % of ε_D;
* else **I** or **II** if the core fully densifies (ε_c ≥ 0.95 ε_D): **I** when that happens
  before the slug has densified, **II** after. The slug has densified when its compaction front
  has reached its top, i.e. when the front face has closed the slug's compaction ε_s H relative to
  the slug's unstopped top, ∫ (v_0 − v_f) dt = ε_s H from first contact (the lumped model's event
  ii; it is the moment of the p_f drop in Figs 14a/15a, measured kinematically so that a light
  face (ψ = 10), whose p_f decays smoothly, is not misread);
* else **III**.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import io, params as P
from .errors import SandslugError

FIGURES = ("5a", "5b", "6a", "6b", "8", "9", "10", "11", "12", "13", "14", "15", "16", "17")
GEOMS = ("G-I", "G-II", "G-III", "G-IV")
PLATE_FIG = {"12": "G-I", "14": "G-II", "15": "G-III", "16": "G-IV"}
SLICE_H = (0.2, 1.0, 10.0)
E_T_NEAR_ELASTIC = 19e9  # paper-notes C10: E_t = 0.1 E_steel ≥ E_c, i.e. a nearly elastic core
FRAMES = 5  # snapshots of Figs 12b–16b: the first (t̄ = 0) is not drawn
SNAP_T_END = {"G-I": 1.0, "G-II": 4.0, "G-III": 2.0, "G-IV": 1.2}  # t̄ span of the snapshot runs

# plane-strain longitudinal wave speed of the steel block (for the Fig. 8 arrival time)
_C_BAR = math.sqrt(P.E_STEEL / P.RHO_STEEL)


def parse_figs(figs: list[str]) -> list[str]:
    """Figure names → the ordered list to make; ``all`` (or nothing) → every figure."""
    names = [str(f).strip().lower().removeprefix("fig").removeprefix(".") for f in figs]
    if not names or "all" in names:
        return list(FIGURES)
    bad = [f for f in names if f not in FIGURES]
    if bad:
        raise SandslugError(f"unknown figure(s) {', '.join(bad)}; valid: {', '.join(FIGURES)}, "
                            "all", "figs")
    return [f for f in FIGURES if f in names]


# ---------------------------------------------------------------------------------------------
# configuration: the full and the quick set
# ---------------------------------------------------------------------------------------------


@dataclass
class Config:
    quick: bool
    width: float = 10e-3
    map_n: int = 400
    spot_H_a: tuple = (0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 35.0)
    spot_H_b: tuple = (0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0)
    tau: tuple = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
    v0s: tuple = (400.0, 200.0)
    sigma17: tuple = (0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.2, 2.0)
    rigid_kn: tuple = (0.25, 1.0, 4.0)  # K_n / K_n(C12) for the rigid-target K_n dependence
    extra: dict = field(default_factory=dict)

    @classmethod
    def make(cls, quick: bool) -> "Config":
        if not quick:
            return cls(quick=False)
        return cls(quick=True, width=4e-3, map_n=150,
                   spot_H_a=(0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 35.0),
                   spot_H_b=(1.0, 5.0, 10.0),
                   tau=(0.1, 0.5, 2.0, 10.0, 100.0),
                   sigma17=(0.05, 0.1, 0.35, 0.8, 2.0),
                   rigid_kn=(0.25, 1.0, 4.0))


# ---------------------------------------------------------------------------------------------
# points: (base preset, values) → sweep key; running them
# ---------------------------------------------------------------------------------------------


def _plate(cfg, sigma_bar, H_bar, psi=P.PSI, attachment="unattached", frames=0,
           t_end_bar=None, **target):
    v = {"sigma_bar": float(sigma_bar), "H_bar": float(H_bar), "psi": float(psi),
         "attachment": attachment, "sand.width": cfg.width}
    if frames:
        v["frames"] = frames
    if t_end_bar is not None:
        v["t_end_bar"] = float(t_end_bar)
    v.update(target)
    return ("G-III", v)


def _geom(cfg, name, attachment="unattached", **target):
    g = P.REFERENCE_GEOMETRIES[name]
    return _plate(cfg, g["sigma_bar"], g["H_bar"], attachment=attachment, **target)


def _snap(cfg, name):
    """The run whose frames are the snapshots of Figs 12b–16b (a shorter span than the run of
    the histories, so that the evenly spaced frames fall while the sand loads the plate)."""
    g = P.REFERENCE_GEOMETRIES[name]
    return _plate(cfg, g["sigma_bar"], g["H_bar"], frames=FRAMES, t_end_bar=SNAP_T_END[name])


def _block(cfg, cb_over_H, attachment, v0=P.V0):
    return ("block", {"cb_over_H": float(cb_over_H), "attachment": attachment,
                      "sand.velocity": float(v0), "sand.width": cfg.width})


def _rigid(cfg, kn_factor=1.0, lateral_friction=None):
    v = {"sand.width": cfg.width}
    if lateral_friction is not None:
        v["sand.lateral_friction"] = float(lateral_friction)
    if kn_factor != 1.0:
        v["sand.stiffness"] = float(kn_factor * 7.3e6 * 1.5 / P.DIAMETER)
    return ("rigid", v)


def _cb_over_H(tau, v0, eps_s=1.0 - P.RHO_BAR / P.RHO_MAX):
    """c_b/H for τ̄ = ε_s H √(E/ρ_m)/(c_b v_0)."""
    return eps_s * _C_BAR / (tau * v0)


def spot_points(cfg, psi, H_list):
    """Spot geometries near the lumped regime boundaries: each boundary σ̄_b at each H̄ gives a
    point on either side (a factor ≤ 1.3 away, less where two boundaries are close)."""
    from .lumped import regime_map

    sig = np.logspace(-2.5, 1.0, 600)
    ds = regime_map(sigma_bar=sig, H_bar=np.array(H_list, float), psi=psi)
    pts = []
    for hb in H_list:
        r = ds["regime"].sel(H_bar=hb).values
        ch = np.nonzero(np.diff(r))[0]
        bounds = [math.sqrt(sig[i] * sig[i + 1]) for i in ch]
        for j, b in enumerate(bounds):
            lo = bounds[j - 1] if j > 0 else b / 10
            hi = bounds[j + 1] if j + 1 < len(bounds) else b * 10
            f_lo = min(1.3, (b / lo) ** 0.45)
            f_hi = min(1.3, (hi / b) ** 0.45)
            for s in (b / f_lo, b * f_hi):
                pts.append((float(hb), float(round(s, 4))))
    return sorted(set(pts))


def needed_points(figs: list[str], cfg: Config) -> list[tuple[str, dict]]:
    pts: list[tuple[str, dict]] = []
    if "5a" in figs:
        pts += [_plate(cfg, s, h) for h, s in spot_points(cfg, P.PSI, cfg.spot_H_a)]
    if "5b" in figs:
        pts += [_plate(cfg, s, h, psi=10.0) for h, s in spot_points(cfg, 10.0, cfg.spot_H_b)]
    if "6a" in figs:
        pts += [_geom(cfg, g, a) for g in GEOMS[:3] for a in ("unattached", "attached")]
    if "6b" in figs or "17" in figs:
        pts += [_fig17_point(cfg, s, h, a) for h in SLICE_H for s in cfg.sigma17
                for a in ("unattached", "attached")]
    if "17" in figs:
        pts += [_rigid(cfg)]
    if {"8", "9", "10"} & set(figs):
        pts += [_block(cfg, cb, a) for cb in (0.4, 50.0) for a in ("unattached", "attached")]
    if "11" in figs:
        pts += [_block(cfg, _cb_over_H(t, v), a, v) for t in cfg.tau for v in cfg.v0s
                for a in ("unattached", "attached")]
    for f, g in PLATE_FIG.items():
        if f in figs:
            pts += [_geom(cfg, g), _snap(cfg, g)]
    if "13" in figs:
        pts += [_geom(cfg, g, a) for g in GEOMS for a in ("unattached", "attached")]
        pts.append(_geom(cfg, "G-II", hardening_modulus=E_T_NEAR_ELASTIC))
        pts += [_rigid(cfg, k) for k in cfg.rigid_kn]
        pts.append(_rigid(cfg, lateral_friction=0.7))
    out, seen = [], set()
    for b, v in pts:
        k = (b, json.dumps(v, sort_keys=True))
        if k not in seen:
            seen.add(k)
            out.append((b, v))
    return out


def _fig17_point(cfg, s, h, att):
    """A Fig. 17 grid point; the G-presets' own points (with frames) where they coincide."""
    for name, g in P.REFERENCE_GEOMETRIES.items():
        if abs(g["sigma_bar"] - s) < 1e-12 and abs(g["H_bar"] - h) < 1e-12:
            return _geom(cfg, name, att)
    return _plate(cfg, s, h, attachment=att)


class Runs:
    """Finds (and runs) the coupled points under ``OUT/runs/<base>/``."""

    def __init__(self, out: Path):
        self.root = out / "runs"
        self._keys: dict = {}

    def key(self, point) -> str:
        from .spec import load_preset
        from .sweep import Sweep, point_key

        b, v = point
        ck = (b, json.dumps(v, sort_keys=True))
        if ck not in self._keys:
            self._keys[ck] = point_key(Sweep(load_preset(b), {}, [v], {}).specs[0])
        return self._keys[ck]

    def dir(self, point) -> Path:
        return self.root / point[0] / "points" / self.key(point)

    def done(self, point) -> bool:
        return (self.dir(point) / "summary.json").exists()

    def run(self, points, workers: int, scheduler: str | None, progress: bool = True) -> dict:
        from .spec import load_preset
        from .sweep import Sweep, run_sweep

        todo = [p for p in points if not self.done(p)]
        stats = {"points": len(points), "ran": 0, "failed": 0, "failures": {}}
        if not todo:
            return stats
        groups: dict[str, list[dict]] = {}
        for b, v in points:
            groups.setdefault(b, []).append(v)
        cluster = None
        if scheduler is None and workers > 0:
            from dask.distributed import LocalCluster

            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            scheduler = cluster.scheduler_address
        try:
            for b, vals in groups.items():
                sw = Sweep(load_preset(b), {}, vals, {})
                r = run_sweep(sw, self.root / b, workers=workers, scheduler=scheduler,
                              progress=progress)
                stats["ran"] += r["ran"]
                stats["failed"] += r["failed"]
                stats["failures"].update(r["failures"])
        finally:
            if cluster is not None:
                cluster.close()
        return stats

    def summary(self, point) -> dict | None:
        p = self.dir(point) / "summary.json"
        return json.loads(p.read_text()) if p.exists() else None

    def history(self, point) -> dict | None:
        import xarray as xr

        p = self.dir(point) / "history.nc"
        if not p.exists():
            return None
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            h = {k: np.asarray(ds[k].values, float) for k in ds.data_vars}
            h["t"] = np.asarray(ds["t"].values, float)
            h["attrs"] = dict(ds.attrs)
        return h

    def frames(self, point) -> list[Path]:
        return sorted((self.dir(point) / "frames").glob("frame_*.png"))

    def snapshots(self, point) -> list[dict]:
        """The run's frames as arrays: t, disc positions/radii/speeds, mesh and ε_p,22."""
        import re

        import meshio

        d = self.dir(point) / "frames"
        out = []
        for name in ("discs.pvd",):
            p = d / name
            if not p.exists():
                return out
            entries = re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', p.read_text())
            for t, f in entries:
                k = f.split("_")[-1].split(".")[0]
                dm = meshio.read(d / f)
                mp = d / f"mesh_{k}.vtu"
                snap = {"t": float(t), "disc_x": dm.points[:, :2],
                        "disc_r": np.asarray(dm.point_data["radius"], float),
                        "disc_speed": np.hypot(*np.asarray(dm.point_data["velocity"])[:, :2].T)}
                if mp.exists():
                    mm = meshio.read(mp)
                    snap["nodes"] = mm.points[:, :2]
                    snap["triangles"] = mm.cells[0].data
                    snap["eps_p_22"] = np.asarray(mm.cell_data.get("eps_p_22", [None])[0], float)
                out.append(snap)
        return out


# ---------------------------------------------------------------------------------------------
# regime of a coupled run
# ---------------------------------------------------------------------------------------------


def classify_regime(t_bar, eps_c, eps_c_plastic, p_f_bar, face_velocity, v0: float,
                    eps_D: float = P.EPS_D, eps_s: float = 1.0 - P.RHO_BAR / P.RHO_MAX,
                    ) -> tuple[str, dict]:
    """The regime (I–IV) a coupled run showed; see the module docstring for the rule.

    ``face_velocity``: the front face's velocity in the model's axes (negative towards the
    foundation); ``v0``: the slug's speed. Returns (regime, times): the times (in t̄) of the core's
    full densification and of the slug's densification (None when they did not occur).
    """
    t = np.asarray(t_bar, float)
    eps_c = np.asarray(eps_c, float)
    epl = np.asarray(eps_c_plastic, float)
    pf = np.asarray(p_f_bar, float)
    vf = -np.asarray(face_velocity, float) / v0  # towards the foundation, / v_0
    info = {"t_bar_core_densified": None, "t_bar_slug_densified": None,
            "eps_c_plastic_max_over_eps_D": float(np.nanmax(epl) / eps_D) if len(epl) else 0.0}
    contact = np.nonzero(pf > 0.05)[0]
    if len(contact):
        i0 = contact[0]
        closing = np.concatenate([[0.0], np.cumsum(0.5 * ((1 - vf[i0 + 1:]) + (1 - vf[i0:-1]))
                                                    * np.diff(t[i0:]))])
        js = np.nonzero(closing >= eps_s)[0]
        if len(js):
            info["t_bar_slug_densified"] = float(t[i0 + js[0]])
    if info["eps_c_plastic_max_over_eps_D"] < 0.01:
        return "IV", info
    jd = np.nonzero(eps_c >= 0.95 * eps_D)[0]
    if not len(jd):
        return "III", info
    td = float(t[jd[0]])
    info["t_bar_core_densified"] = td
    ts = info["t_bar_slug_densified"]
    return ("I" if ts is None or td < ts else "II"), info


def regime_of_run(runs: Runs, point) -> tuple[str | None, dict]:
    h = runs.history(point)
    if h is None:
        return None, {}
    spec = json.loads(h["attrs"]["spec"])
    v0 = spec["sand"]["velocity"]
    s = spec["sand"]
    eps_s = 1.0 - s["rho_bar"] / s["rho_max"]
    eps_D = spec["target"]["eps_D"]
    return classify_regime(h["t_bar"], h["eps_c"], h["eps_c_plastic"], h["p_f_bar"],
                           h["face_velocity"], v0, eps_D, eps_s)


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def _row(quantity, paper, ours, tol=0.1, note="", unit=""):
    """One comparison: ``paper`` a number, a [lo, hi] range or text; ``ours`` a number or text."""
    return {"quantity": quantity, "paper": paper, "ours": ours, "tol": tol, "note": note,
            "unit": unit}


def _curves_dataset(curves: dict, attrs: dict | None = None):
    """{label: {"x": (name, array), var: array, ...}} → one Dataset, one dimension per curve."""
    import xarray as xr

    data = {}
    coords = {}
    for label, c in curves.items():
        xname, x = c["x"]
        dim = f"{xname}__{label}"
        coords[dim] = np.asarray(x, float)
        for var, y in c.items():
            if var == "x":
                continue
            data[f"{var}__{label}"] = (dim, np.asarray(y, float))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({k: (v if isinstance(v, (str, int, float)) else json.dumps(v))
                     for k, v in (attrs or {}).items()})
    return ds


def _safe(label: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in label)


def _write_facts(out: Path, fig: str, title: str, caption: str, rows: list, cfg: Config,
                 extra: dict | None = None) -> Path:
    p = out / "facts" / f"fig{fig}.json"
    io.write_json(p, {"fig": fig, "title": title, "caption": caption, "rows": rows,
                      "quick": cfg.quick, "width_m": cfg.width, **(extra or {})})
    return p


def smooth(t, y, width: float = 0.03):
    """Moving average of ``y`` over ``width`` (in the units of ``t``; samples ~uniform): the
    discs' contact force is sampled instantaneously and fluctuates from sample to sample."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if len(t) < 3:
        return y
    dt = float(np.median(np.diff(t)))
    n = int(max(1, round(width / dt))) if dt > 0 else 1
    if n <= 1:
        return y
    k = np.ones(n) / n
    num = np.convolve(y, k, mode="same")
    den = np.convolve(np.ones_like(y), k, mode="same")
    return num / den


def _last_time(t, mask):
    i = np.nonzero(mask)[0]
    return float(t[i[-1]]) if len(i) else None


def _first_time(t, mask):
    i = np.nonzero(mask)[0]
    return float(t[i[0]]) if len(i) else None


SLAP_NOTE = ("the paper's event: p̄_t first exceeds 1 (the face slaps into the foundation "
             "through the densified core, §3.4); ε_c reaches 0.95 ε_D at t̄ = {}")


def slap_time(t_bar, p_t_bar):
    """The slap of §3.4: the first time the transmitted pressure exceeds the rigid-face sand
    pressure p_0 (p̄_t > 1) — "a sudden increase in p_t to levels significantly above
    ρ̄ρ_s v_0²/ε_s". None if it never does."""
    return _first_time(t_bar, np.asarray(p_t_bar) > 1.0)


def _fmt(x, nd=3):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else round(x, nd)


# ---------------------------------------------------------------------------------------------
# the figures
# ---------------------------------------------------------------------------------------------


def _fig5(out, cfg, runs, fig):
    from . import plots
    from .lumped import regime_map

    psi = P.PSI if fig == "5a" else 10.0
    ds = regime_map(psi=psi, n=cfg.map_n)
    ref = regime_map(psi=P.PSI, n=cfg.map_n) if fig == "5b" else None
    H_list = cfg.spot_H_a if fig == "5a" else cfg.spot_H_b
    spots = []
    lum = regime_map(sigma_bar=np.array(sorted({s for _, s in spot_points(cfg, psi, H_list)})),
                     H_bar=np.array(sorted(set(H_list)), float), psi=psi)
    for hb, s in spot_points(cfg, psi, H_list):
        pt = _plate(cfg, s, hb, psi=psi)
        reg, info = regime_of_run(runs, pt)
        lr = P_REG[int(lum["regime"].sel(H_bar=hb, sigma_bar=s).item())]
        sm = runs.summary(pt) or {}
        spots.append({"H_bar": hb, "sigma_bar": s, "regime": reg, "lumped": lr,
                      "eps_c_max_over_eps_D": sm.get("eps_c_max_over_eps_D", np.nan),
                      **{k: (np.nan if v is None else v) for k, v in info.items()}})
    done = [s for s in spots if s["regime"] is not None]
    agree = [s for s in done if s["regime"] == s["lumped"]]
    png, nc = out / f"fig{fig}.png", out / f"fig{fig}.nc"
    plots.regime_map_figure(ds, png, reference=ref, spots=done,
                            title=(f"Fig. {fig}: regime map, ψ = {psi:g} (lumped), with "
                                   f"{len(done)} coupled spot runs"))
    import xarray as xr

    sd = {}
    if spots:
        sd = {"spot_H_bar": ("spot", [s["H_bar"] for s in spots]),
              "spot_sigma_bar": ("spot", [s["sigma_bar"] for s in spots]),
              "spot_regime_coupled": ("spot", [REG_N.get(s["regime"], 0) for s in spots]),
              "spot_regime_lumped": ("spot", [REG_N[s["lumped"]] for s in spots]),
              "spot_eps_c_max_over_eps_D": ("spot", [s["eps_c_max_over_eps_D"] for s in spots]),
              "spot_t_bar_core_densified": ("spot", [s.get("t_bar_core_densified", np.nan)
                                                     for s in spots]),
              "spot_t_bar_slug_densified": ("spot", [s.get("t_bar_slug_densified", np.nan)
                                                     for s in spots])}
    ds2 = ds.assign(**{k: xr.DataArray(np.asarray(v[1], float), dims=v[0]) for k, v in sd.items()})
    ds2.attrs.update({"psi": psi, "spot_rule": "see sandslug.reproduce.classify_regime"})
    io.write_dataset(nc, ds2)
    dis = [s for s in done if s["regime"] != s["lumped"]]
    rows = [_row("coupled spot runs near the boundaries", "≈ 40", len(done), tol=None),
             _row("spots whose coupled regime equals the lumped one",
                  "nearly indistinguishable boundaries", f"{len(agree)} of {len(done)}",
                  tol=None,
                  note=("disagreeing: " + "; ".join(
                      f"H̄={s['H_bar']:g}, σ̄={s['sigma_bar']:g}: lumped {s['lumped']}, "
                      f"coupled {s['regime']} (ε_c^pl,max/ε_D = "
                      f"{s['eps_c_plastic_max_over_eps_D']:.3f})" for s in dis))
                  if dis else "")]
    above = [s for s in done if s["sigma_bar"] > 1.0]
    if above:
        epl = [s["eps_c_plastic_max_over_eps_D"] for s in above]
        rows.append(_row("σ̄_c > 1 (lumped IV): plastic core strain ε_c^pl,max/ε_D of the coupled "
                         "runs", 0.0, f"{min(epl):.3f} – {max(epl):.3f}", tol=None,
                         note=f"the first-contact pressure transient (peak p̄_f "
                         f"{_early_peak(runs, cfg, above, psi)}, within t̄ < 0.05) exceeds σ_c and crushes a thin core a little; the lumped model has "
                         "no such transient. Rises with H̄: "
                         + ", ".join(f"H̄={s['H_bar']:g}: {s['eps_c_plastic_max_over_eps_D']:.3f}"
                                     for s in sorted(above, key=lambda q: q["H_bar"]))))
    if fig == "5a":
        for name, g in P.REFERENCE_GEOMETRIES.items():
            lr = regime_map(sigma_bar=[g["sigma_bar"]], H_bar=[g["H_bar"]])
            rows.append(_row(f"{name} (σ̄_c = {g['sigma_bar']:g}, H̄ = {g['H_bar']:g}): lumped "
                             "regime", ["I", "II", "III", "IV"][GEOMS.index(name)],
                             P_REG[int(lr["regime"].item())], tol=None))
    caption = (f"Lumped regime map (shaded; ε_c^max/ε_D contours in regime III) with coupled "
               f"spot calculations near the boundaries, each marked by the regime the coupled "
               f"run showed (unattached, W = {cfg.width * 1e3:g} mm). Rule: IV if ε_c^plastic "
               "< 1 % ε_D; I/II if ε_c ≥ 0.95 ε_D, I when before the slug densified "
               "(∫(v_0 − v_f)dt = ε_s H), II after; else III.")
    if fig == "5b":
        caption += " Dashed: the ψ = 0.7 boundaries."
    f = _write_facts(out, fig, f"Fig. {fig}: regime map, ψ = {psi:g}", caption, rows, cfg)
    return [png, nc, f]


def _early_peak(runs, cfg, spots, psi) -> str:
    pk = []
    for s in spots:
        h = runs.history(_plate(cfg, s["sigma_bar"], s["H_bar"], psi=psi))
        if h is not None:
            m = h["t_bar"] < 0.05
            pk.append(float(np.max(h["p_f_bar"][m])) if m.any() else np.nan)
    return f"{np.nanmin(pk):.2g} – {np.nanmax(pk):.2g}" if pk else "?"


P_REG = {1: "I", 2: "II", 3: "III", 4: "IV"}
REG_N = {"I": 1, "II": 2, "III": 3, "IV": 4}


def _fig6a(out, cfg, runs):
    from . import figures
    from .lumped import solve

    lumped = {g: solve(**P.REFERENCE_GEOMETRIES[g]) for g in GEOMS[:3]}
    coupled, curves, rows = {}, {}, []
    for g, r in lumped.items():
        curves[f"lumped_{_safe(g)}"] = {"x": ("t_bar", r.t_bar),
                                       "eps_c_over_eps_D": r.eps_c_over_eps_D}
    cmax = {}
    for g in GEOMS[:3]:
        for a in ("unattached", "attached"):
            h = runs.history(_geom(cfg, g, a))
            if h is None:
                continue
            coupled[(g, a)] = (h["t_bar"], h["eps_c_over_eps_D"])
            curves[f"coupled_{_safe(g)}_{a}"] = {"x": ("t_bar", h["t_bar"]),
                                                "eps_c_over_eps_D": h["eps_c_over_eps_D"]}
            cmax[(g, a)] = (float(np.max(h["eps_c_over_eps_D"])),
                            _first_time(h["t_bar"], h["eps_c_over_eps_D"] >= 0.95),
                            slap_time(h["t_bar"], h["p_t_bar"]))
    png, nc = out / "fig6a.png", out / "fig6a.nc"
    figures.fig6a({g: (r.t_bar, r.eps_c_over_eps_D) for g, r in lumped.items()}, coupled, png)
    io.write_dataset(nc, _curves_dataset(curves))
    L = lumped
    rows.append(_row("G-I: core fully densified (slap) at t̄, lumped", 0.3,
                     _fmt(L["G-I"].t_bar_core_densified), tol=0.15))
    rows.append(_row("G-II: slap at t̄, lumped", 3.0, _fmt(L["G-II"].t_bar_core_densified),
                     tol=0.15))
    rows.append(_row("G-III: ε_c^max/ε_D, lumped", 0.35, _fmt(L["G-III"].eps_c_max_over_eps_D),
                     tol=0.1))
    for a in ("unattached", "attached"):
        if ("G-I", a) in cmax:
            rows.append(_row(f"G-I: slap at t̄, coupled {a}", 0.3, _fmt(cmax[("G-I", a)][2]),
                             tol=0.15, note=SLAP_NOTE.format(_fmt(cmax[("G-I", a)][1]))))
        if ("G-II", a) in cmax:
            rows.append(_row(f"G-II: slap at t̄, coupled {a}", 3.0, _fmt(cmax[("G-II", a)][2]),
                             tol=0.15, note=SLAP_NOTE.format(_fmt(cmax[("G-II", a)][1]))))
        if ("G-III", a) in cmax:
            rows.append(_row(f"G-III: ε_c^max/ε_D, coupled {a}", 0.35,
                             _fmt(cmax[("G-III", a)][0]), tol=0.1,
                             note="ε_c includes the elastic part"))
    for g in GEOMS[:3]:
        if (g, "unattached") in coupled and (g, "attached") in coupled:
            tu, eu = coupled[(g, "unattached")]
            ta, ea = coupled[(g, "attached")]
            tt = np.linspace(0, min(tu[-1], ta[-1], 4.0), 400)
            d = float(np.max(np.abs(np.interp(tt, tu, eu) - np.interp(tt, ta, ea))))
            rows.append(_row(f"{g}: max |Δ(ε_c/ε_D)| attached vs unattached (t̄ ≤ 4)",
                             "indistinguishable", _fmt(d), tol=None))
    caption = ("ε_c/ε_D against t̄ for G-I, G-II, G-III: lumped model (thick pale lines) and "
               f"coupled runs, unattached (solid) and attached (dashed), W = {cfg.width * 1e3:g} "
               "mm.")
    f = _write_facts(out, "6a", "Fig. 6a: core compression histories", caption, rows, cfg)
    return [png, nc, f]


def _fig6b(out, cfg, runs):
    from . import figures
    from .lumped import regime_map

    sig = np.logspace(-2, np.log10(2.5), 300)
    ds = regime_map(sigma_bar=sig, H_bar=np.array(SLICE_H))
    slices = {h: (sig, ds["eps_c_max_over_eps_D"].sel(H_bar=h).values) for h in SLICE_H}
    coupled, rows = {}, []
    curves = {f"lumped_H{_safe(f'{h:g}')}": {"x": ("sigma_bar", sig),
                                             "eps_c_max_over_eps_D": slices[h][1]}
              for h in SLICE_H}
    for h in SLICE_H:
        lum = regime_map(sigma_bar=np.array(cfg.sigma17), H_bar=[h])["eps_c_max_over_eps_D"]
        for a in ("unattached", "attached"):
            ss, ee = [], []
            for s in cfg.sigma17:
                sm = runs.summary(_fig17_point(cfg, s, h, a))
                if sm:
                    ss.append(s)
                    ee.append(sm["eps_c_max_over_eps_D"])
            if ss:
                coupled[(h, a)] = (np.array(ss), np.array(ee))
                curves[f"coupled_H{_safe(f'{h:g}')}_{a}"] = {"x": ("sigma_bar", ss),
                                                             "eps_c_max_over_eps_D": ee}
                lv = np.array([float(lum.sel(sigma_bar=s).item()) for s in ss])
                d = np.abs(np.array(ee) - lv)
                k = int(np.argmax(d))
                rows.append(_row(f"H̄ = {h:g}, {a}: mean |coupled − lumped| of ε_c^max/ε_D "
                                 f"over {len(ss)} σ̄_c", "excellent agreement",
                                 _fmt(float(d.mean())), tol=None,
                                 note=f"largest {d[k]:.3f} at σ̄_c = {ss[k]:g}"))
    png, nc = out / "fig6b.png", out / "fig6b.nc"
    figures.fig6b(slices, coupled, png)
    io.write_dataset(nc, _curves_dataset(curves))
    s10 = slices[10.0]
    steep = float(np.interp(0.5, s10[0], s10[1]) - np.interp(1.0 - 1e-9, s10[0], s10[1]))
    rows.insert(0, _row("H̄ = 10: lumped rise of ε_c^max/ε_D from σ̄_c → 1 to σ̄_c = 0.5",
                        "steep", _fmt(steep), tol=None))
    caption = ("ε_c^max/ε_D against σ̄_c at H̄ = 0.2, 1, 10 (ψ = 0.7): lumped (lines) and "
               "coupled runs (filled: unattached, open: attached), the runs of Fig. 17. "
               "Coupled ε_c includes the elastic strain (≈ 1 % at σ̄_c ≥ 1).")
    f = _write_facts(out, "6b", "Fig. 6b: maximum core compression", caption, rows, cfg)
    return [png, nc, f]


def _block_hist(runs, cfg, cb, a):
    h = runs.history(_block(cfg, cb, a))
    if h is None:
        return None
    es = 1.0 - P.RHO_BAR / P.RHO_MAX
    h["t_eps"] = h["t_bar"] / es
    return h


def _fig89(out, cfg, runs, fig):
    from . import figures

    att = "unattached" if fig == "8" else "attached"
    panels, curves, rows = {}, {}, []
    for cb, lab in ((0.4, "(a)"), (50.0, "(b)")):
        h = _block_hist(runs, cfg, cb, att)
        if h is None:
            continue
        panels[f"{lab} c_b/H = {cb:g}, {att}"] = (h["t_eps"], h["p_f_bar"], h["p_t_bar"])
        curves[f"cb{_safe(f'{cb:g}')}"] = {"x": ("t_over_eps_s", h["t_eps"]),
                                           "p_f_bar": h["p_f_bar"], "p_t_bar": h["p_t_bar"]}
        t = h["t_eps"]
        m = (t > 0.15) & (t < 0.85)
        curves[f"cb{_safe(f'{cb:g}')}"]["p_f_bar_smoothed"] = smooth(t, h["p_f_bar"])
        rows.append(_row(f"c_b/H = {cb:g}: mean p̄_f over 0.15 < t v_0/(ε_s H) < 0.85", 1.0,
                         _fmt(float(np.mean(h["p_f_bar"][m]))), tol=0.15))
        load_end = _last_time(t, smooth(t, h["p_f_bar"]) > 0.3)
        rows.append(_row(f"c_b/H = {cb:g}: end of the sand loading at t v_0/(ε_s H)", 1.0,
                         _fmt(load_end), tol=0.15,
                         note="last time the smoothed p̄_f exceeds 0.3"))
        if cb == 50.0:
            arr = _first_time(t, h["p_t_bar"] > 0.05)
            rows.append(_row("c_b/H = 50: elastic wave reaches the rear at t v_0/(ε_s H)", 4.3,
                             _fmt(arr), tol=0.1, note="first time p̄_t > 0.05 (plane strain)"))
            rows.append(_row("c_b/H = 50: peak p̄_t (the pulse doubles on reflection off the "
                             "foundation)", "—", _fmt(float(np.max(h["p_t_bar"]))), tol=None))
            if att == "attached":
                late = t > (arr or 0) + 2
                tens = _first_time(t, late & (smooth(t, h["p_t_bar"]) < -0.5))
                rows.append(_row("c_b/H = 50: the tensile return reaches the rear (p_t < 0) "
                                 "at t v_0/(ε_s H)", [13.0, 15.0], _fmt(tens), tol=0.1,
                                 note="first time the smoothed p̄_t < −0.5 after the "
                                 "compressive pulse; unattached, the block lifts off then"))
    png, nc = out / f"fig{fig}.png", out / f"fig{fig}.nc"
    figures.block_pressures(panels, png, f"Fig. {fig}: sand against a steel block, {att}, "
                            r"$v_0/\sqrt{E/\rho_m}$ = 0.08",
                            caps={k: (3.0 if "0.4" in k else 30.0) for k in panels})
    io.write_dataset(nc, _curves_dataset(curves, {"attachment": att}))
    caption = (f"p̄_f and p̄_t against t v_0/(ε_s H) (paper-notes C7) for the {att} steel block, "
               f"c_b/H = 0.4 (a) and 50 (b), v_0 = 400 m/s, W = {cfg.width * 1e3:g} mm; drawn to "
               "3 and 30 (the whole records are in the NetCDF).")
    f = _write_facts(out, fig, f"Fig. {fig}: block pressures, {att}", caption, rows, cfg)
    return [png, nc, f]


def _fig10(out, cfg, runs):
    from . import figures

    panels, curves, rows = {}, {}, []
    paper = {(0.4, "unattached"): 1.05, (0.4, "attached"): 1.05,
             (50.0, "unattached"): 2.0, (50.0, "attached"): 1.0}
    for cb, lab in ((0.4, "(a)"), (50.0, "(b)")):
        pc = {}
        for a in ("unattached", "attached"):
            h = _block_hist(runs, cfg, cb, a)
            sm = runs.summary(_block(cfg, cb, a))
            if h is None:
                continue
            pc[a] = (h["t_eps"], h["I_t_over_I0"])
            curves[f"cb{_safe(f'{cb:g}')}_{a}"] = {"x": ("t_over_eps_s", h["t_eps"]),
                                                   "I_t_over_I0": h["I_t_over_I0"]}
            rows.append(_row(f"c_b/H = {cb:g}, {a}: I_t^avg/I_0", paper[(cb, a)],
                             _fmt(sm["I_t_avg_over_I0"]), tol=0.1))
            if cb == 50.0:
                rows.append(_row(f"c_b/H = 50, {a}: I_t^max/I_0", 2.0,
                                 _fmt(sm["I_t_max_over_I0"]), tol=0.1))
                if a == "attached":
                    t = h["t_eps"]
                    late = t > 20
                    if late.any():
                        rows.append(_row("c_b/H = 50, attached: range of the I_t/I_0 "
                                         "oscillation (t v_0/(ε_s H) > 20)", "0 to 2",
                                         f"{h['I_t_over_I0'][late].min():.2f} to "
                                         f"{h['I_t_over_I0'][late].max():.2f}", tol=None))
        panels[f"{lab} c_b/H = {cb:g}"] = pc
    png, nc = out / "fig10.png", out / "fig10.nc"
    figures.block_momentum(panels, png, caps={k: (3.0 if "0.4" in k else 60.0) for k in panels})
    io.write_dataset(nc, _curves_dataset(curves))
    caption = ("I_t/I_0 against t v_0/(ε_s H) for the steel block, attached (dashed) and "
               f"unattached, c_b/H = 0.4 (a) and 50 (b); W = {cfg.width * 1e3:g} mm; drawn to 3 "
               "and 60 (the whole records are in the NetCDF).")
    f = _write_facts(out, "10", "Fig. 10: block transmitted momentum", caption, rows, cfg)
    return [png, nc, f]


def _fig11(out, cfg, runs):
    from . import figures

    curves, plot, rows = {}, {}, []
    for v0 in cfg.v0s:
        vr = round(v0 / _C_BAR, 2)
        for a in ("unattached", "attached"):
            tt, II = [], []
            for tau in cfg.tau:
                sm = runs.summary(_block(cfg, _cb_over_H(tau, v0), a, v0))
                if sm:
                    tt.append(tau)
                    II.append(sm["I_t_avg_over_I0"])
            if not tt:
                continue
            tt, II = np.array(tt), np.array(II)
            plot[(a, vr)] = (tt, II)
            curves[f"{a}_v{int(v0)}"] = {"x": ("tau_bar", tt), "I_t_avg_over_I0": II,
                                         "cb_over_H": _cb_over_H(tt, v0)}
            lab = f"{a}, v_0 = {v0:g} m/s (v_0/√(E/ρ_m) = {vr:g})"
            if a == "unattached":
                hi = II[tt >= 10]
                lo = II[tt < 1]
                if len(hi):
                    rows.append(_row(f"{lab}: I_t^avg/I_0 for τ̄ ≥ 10 (mean)", 1.0,
                                     _fmt(float(hi.mean())), tol=0.1))
                if len(lo):
                    rows.append(_row(f"{lab}: I_t^avg/I_0 for τ̄ < 1 (mean)", 2.0,
                                     _fmt(float(lo.mean())), tol=0.1))
            else:
                rows.append(_row(f"{lab}: I_t^avg/I_0 over all τ̄ (mean; range)", 1.0,
                                 _fmt(float(II.mean())), tol=0.1,
                                 note=f"range {II.min():.2f}–{II.max():.2f}"))
    png, nc = out / "fig11.png", out / "fig11.nc"
    figures.fig11(plot, png)
    io.write_dataset(nc, _curves_dataset(curves))
    caption = ("I_t^avg/I_0 against τ̄ = ε_s H √(E/ρ_m)/(c_b v_0) for the steel block, attached "
               "and unattached, v_0 = 400 m/s (v_0/√(E/ρ_m) = 0.08, paper-notes C6) and 200 m/s "
               f"(0.04); τ̄ = {', '.join(f'{t:g}' for t in cfg.tau)}; W = {cfg.width * 1e3:g} mm.")
    f = _write_facts(out, "11", "Fig. 11: I_t^avg/I_0 against τ̄", caption, rows, cfg)
    return [png, nc, f]


def _plate_fig(out, cfg, runs, fig):
    from . import figures

    g = PLATE_FIG[fig]
    pt = _geom(cfg, g)
    h, sm = runs.history(pt), runs.summary(pt)
    png, nc = out / f"fig{fig}.png", out / f"fig{fig}.nc"
    rows = []
    if h is None:
        rows.append(_row(f"{g} unattached run", "—", "failed or missing", tol=None))
        f = _write_facts(out, fig, f"Fig. {fig}: {g}, unattached", "run missing", rows, cfg)
        return [f]
    t, pf, pt_ = h["t_bar"], h["p_f_bar"], h["p_t_bar"]
    frames = runs.frames(_snap(cfg, g))[1:]
    snaps = runs.snapshots(_snap(cfg, g))[1:]
    sp = json.loads(h["attrs"]["spec"])
    from .spec import spec_from_dict

    spec = spec_from_dict(sp)
    for sn in snaps:
        sn["t_bar"] = sn["t"] / spec.sand.time_unit
    h_face = spec.target.face_thickness_for(spec.sand)
    figures.plate_figure(g, t, pf, pt_, snaps, png,
                         f"Fig. {fig}: buffer plate {g} (σ̄_c = "
                         f"{P.REFERENCE_GEOMETRIES[g]['sigma_bar']:g}, H̄ = "
                         f"{P.REFERENCE_GEOMETRIES[g]['H_bar']:g}), unattached",
                         h_face=h_face, v0=spec.sand.velocity, eps_D=spec.target.eps_D)
    ds = _curves_dataset({"run": {"x": ("t_bar", t), "p_f_bar": pf, "p_t_bar": pt_,
                                  "eps_c_over_eps_D": h["eps_c_over_eps_D"],
                                  "I_t_over_I0": h["I_t_over_I0"]}},
                         {"geometry": g, "frames": [str(p.relative_to(out)) for p in frames]})
    io.write_dataset(nc, ds)
    sb = P.REFERENCE_GEOMETRIES[g]["sigma_bar"]
    reg, info = regime_of_run(runs, pt)
    rows.append(_row("regime shown by the coupled run", ["I", "II", "III", "IV"][GEOMS.index(g)],
                     reg, tol=None))
    td, ts = info.get("t_bar_core_densified"), info.get("t_bar_slug_densified")
    if g == "G-I":
        m = (t > 0.08) & (t < 0.25)
        rows.append(_row("mean p̄_f for 0.08 < t̄ < 0.25", 1.0, _fmt(float(pf[m].mean())),
                         tol=0.15))
        rows.append(_row("slap at t̄", 0.3, _fmt(slap_time(t, pt_)), tol=0.15,
                         note=SLAP_NOTE.format(_fmt(td))))
        rows.append(_row("peak p̄_t after the slap (paper: well above 1)", "> 1",
                         _fmt(float(pt_.max())), tol=None))
    elif g == "G-II":
        rows.append(_row("slug densified (p_f drop) at t̄", 1.0, _fmt(ts), tol=0.2))
        rows.append(_row("slap at t̄", 3.0, _fmt(slap_time(t, pt_)), tol=0.15,
                         note=SLAP_NOTE.format(_fmt(td))))
    elif g == "G-III":
        rows.append(_row("slug densified (p_f drop) at t̄", 1.0, _fmt(ts), tol=0.2))
        m = (t > 0.3) & (t < 2.0)
        rows.append(_row("p̄_t ≈ σ̄_c during the crush (median, 0.3 < t̄ < 2)", sb,
                         _fmt(float(np.median(pt_[m]))), tol=0.2))
        rows.append(_row("ε_c^max/ε_D", 0.35, _fmt(sm["eps_c_max_over_eps_D"]), tol=0.1))
    else:
        m = (t > 0.1) & (t < 0.7)
        rows.append(_row("mean p̄_f for 0.1 < t̄ < 0.7", 1.0, _fmt(float(pf[m].mean())),
                         tol=0.15))
        rows.append(_row("end of the sand loading at t̄", 1.0,
                         _fmt(_last_time(t, smooth(t, pf) > 0.3)), tol=0.25,
                         note="last time the smoothed p̄_f exceeds 0.3; on a stationary face "
                         "the loading lasts until t̄ = ε_s = 0.78 (paper-notes C4)"))
        rows.append(_row("max core strain ε_c (elastic only)", "< 0.01",
                         _fmt(float(np.max(h["eps_c"])), 4), tol=None))
        rows.append(_row("max plastic core strain / ε_D", 0.0,
                         _fmt(info.get("eps_c_plastic_max_over_eps_D"), 4), tol=None))
    caption = (f"(a) p̄_f, p̄_t against t̄ for the unattached {g}; (b) {len(frames)} snapshots "
               f"from a run of the same spec to t̄ = {SNAP_T_END[g]:g}: discs coloured by speed, the "
               f"core by its compressive plastic strain −ε_p,22/ε_D, the face sheet hatched; "
               f"W = {cfg.width * 1e3:g} mm.")
    f = _write_facts(out, fig, f"Fig. {fig}: {g}, unattached", caption, rows, cfg)
    return [png, nc, f]


def _fig13(out, cfg, runs):
    from . import figures

    paper = {"G-I": 1.1, "G-II": 1.5, "G-III": 1.0, "G-IV": 1.15}
    panels, curves, rows, extra = {}, {}, [], {}
    Imax = {}
    for a in ("unattached", "attached"):
        panels[a] = {}
        for g in GEOMS:
            pt = _geom(cfg, g, a)
            h, sm = runs.history(pt), runs.summary(pt)
            if h is None:
                continue
            panels[a][g] = (h["t_bar"], h["I_t_over_I0"])
            curves[f"{_safe(g)}_{a}"] = {"x": ("t_bar", h["t_bar"]),
                                         "I_t_over_I0": h["I_t_over_I0"]}
            Imax[(g, a)] = sm["I_t_max_over_I0"]
            if a == "unattached":
                note = ""
                if g == "G-I":
                    note = "§3.4 text says ≈ 1 for G-I, paper-notes §3 ≈ 1.1"
                if g == "G-II":
                    note = ("default E_t = 0.1 E_c = 2 GPa; see the E_t = 19 GPa row "
                            "(paper-notes C10)")
                rows.append(_row(f"{g}, unattached: I_t^max/I_0", paper[g],
                                 _fmt(sm["I_t_max_over_I0"]), tol=0.1, note=note))
    pt = _geom(cfg, "G-II", hardening_modulus=E_T_NEAR_ELASTIC)
    h, sm = runs.history(pt), runs.summary(pt)
    if h is not None:
        extra["G-II, E_t = 19 GPa"] = (h["t_bar"], h["I_t_over_I0"])
        curves["G_II_Et19GPa_unattached"] = {"x": ("t_bar", h["t_bar"]),
                                             "I_t_over_I0": h["I_t_over_I0"]}
        rows.append(_row("G-II, unattached, E_t = 19 GPa (nearly elastic densified core): "
                         "I_t^max/I_0", 1.5, _fmt(sm["I_t_max_over_I0"]), tol=0.1,
                         note="E_t = 0.1 E read as 0.1 E_steel = 21 GPa ≥ E_c (C10)"))
    for g in GEOMS:
        if (g, "attached") in Imax and (g, "unattached") in Imax:
            rows.append(_row(f"{g}: I_t^max/I_0 attached (unattached {Imax[(g, 'unattached')]:.3f})",
                             "≈ unattached", _fmt(Imax[(g, "attached")]), tol=None))
    for k in cfg.rigid_kn:
        sm = runs.summary(_rigid(cfg, k))
        if sm:
            rows.append(_row(f"rigid target, K_n = {k:g} × K_n(C12): I_t/I_0 (final)",
                             [1.05, 1.1] if k == 1.0 else "—", _fmt(sm["I_t_final_over_I0"]),
                             tol=0.05 if k == 1.0 else None,
                             note="I_t/I_0 − 1 falls roughly as K_n^−1/2 (paper-notes §4)"
                             if k == 1.0 else "K_n dependence"))
    sm0, sm7 = runs.summary(_rigid(cfg)), runs.summary(_rigid(cfg, lateral_friction=0.7))
    if sm0 and sm7:
        rows.append(_row("rigid target: I_t/I_0 lost to lateral walls with μ = 0.7 on them "
                         "(frictionless by default)", "—",
                         _fmt(sm0["I_t_final_over_I0"] - sm7["I_t_final_over_I0"]), tol=None,
                         note=f"I_t/I_0 = {sm7['I_t_final_over_I0']:.3f} with μ_wall = 0.7"))
    png, nc = out / "fig13.png", out / "fig13.nc"
    figures.fig13(panels, png, extra)
    io.write_dataset(nc, _curves_dataset(curves))
    caption = ("I_t/I_0 against t̄ for G-I … G-IV, unattached (a) and attached (b); dotted: "
               f"G-II with E_t = 19 GPa. W = {cfg.width * 1e3:g} mm. Rigid-target rows: the "
               "same slug on a rigid face at three contact stiffnesses.")
    f = _write_facts(out, "13", "Fig. 13: transmitted momentum of G-I … G-IV", caption, rows,
                     cfg)
    return [png, nc, f]


def _fig17(out, cfg, runs):
    from . import figures

    panels, curves, rows = {}, {}, []
    sm = runs.summary(_rigid(cfg))
    rigid = sm["I_t_avg_over_I0"] if sm else None
    if rigid is not None:
        rows.append(_row("rigid stationary target: I_t^avg/I_0", [1.05, 1.1], _fmt(rigid),
                         tol=0.05, note="C12 stiffness; notes §4 expect the low end"))
    allv = []
    for a in ("unattached", "attached"):
        panels[a] = {}
        for h in SLICE_H:
            ss, II = [], []
            for s in cfg.sigma17:
                smp = runs.summary(_fig17_point(cfg, s, h, a))
                if smp:
                    ss.append(s)
                    II.append(smp["I_t_avg_over_I0"])
            if not ss:
                continue
            ss, II = np.array(ss), np.array(II)
            allv += list(II)
            panels[a][h] = (ss, II)
            curves[f"{a}_H{_safe(f'{h:g}')}"] = {"x": ("sigma_bar", ss), "I_t_avg_over_I0": II}
            k = int(np.argmin(II))
            inner = 0 < k < len(ss) - 1
            rows.append(_row(f"{a}, H̄ = {h:g}: σ̄_c of the minimum of I_t^avg/I_0",
                             "intermediate σ̄_c", f"{ss[k]:g} ({II[k]:.3f})"
                             + ("" if inner else " — at the end of the range"), tol=None))
            if a == "unattached":
                rows.append(_row(f"unattached, H̄ = {h:g}: I_t^avg/I_0 at σ̄_c = {ss[0]:g} and "
                                 f"{ss[-1]:g}", "rising towards 2",
                                 f"{II[0]:.3f}, {II[-1]:.3f}", tol=None))
            elif rigid is not None:
                rows.append(_row(f"attached, H̄ = {h:g}: I_t^avg/I_0 at σ̄_c = {ss[-1]:g}",
                                 "rigid-target value", _fmt(II[-1]), tol=None,
                                 note=f"rigid {rigid:.3f}"))
    if allv:
        rows.insert(1 if rigid is not None else 0,
                    _row("min I_t^avg/I_0 over every point", "≥ 1", _fmt(float(min(allv))),
                         tol=None))
    for a in ("unattached", "attached"):
        means = {h: float(np.mean(v[1])) for h, v in panels.get(a, {}).items()}
        if len(means) == 3:
            rows.append(_row(f"{a}: mean I_t^avg/I_0 at H̄ = 0.2, 1, 10", "higher for lower H̄",
                             ", ".join(f"{means[h]:.3f}" for h in SLICE_H), tol=None))
    png, nc = out / "fig17.png", out / "fig17.nc"
    figures.fig17(panels, rigid, png)
    io.write_dataset(nc, _curves_dataset(curves, {"rigid_I_t_avg_over_I0": rigid or np.nan}))
    caption = ("I_t^avg/I_0 against σ̄_c for H̄ = 0.2, 1, 10 (ψ = 0.7, m̄ = 1, ρ̄ = 0.2), "
               "unattached (a) and attached (b); dashed: the rigid stationary target. "
               f"W = {cfg.width * 1e3:g} mm.")
    f = _write_facts(out, "17", "Fig. 17: I_t^avg/I_0 against σ̄_c", caption, rows, cfg)
    return [png, nc, f]


def make_figure(fig: str, out: Path, cfg: Config, runs: Runs) -> list[Path]:
    if fig in ("5a", "5b"):
        return _fig5(out, cfg, runs, fig)
    if fig == "6a":
        return _fig6a(out, cfg, runs)
    if fig == "6b":
        return _fig6b(out, cfg, runs)
    if fig in ("8", "9"):
        return _fig89(out, cfg, runs, fig)
    if fig == "10":
        return _fig10(out, cfg, runs)
    if fig == "11":
        return _fig11(out, cfg, runs)
    if fig in PLATE_FIG:
        return _plate_fig(out, cfg, runs, fig)
    if fig == "13":
        return _fig13(out, cfg, runs)
    if fig == "17":
        return _fig17(out, cfg, runs)
    raise SandslugError(f"unknown figure {fig!r}; valid: {', '.join(FIGURES)}", "figs")


def reproduce(figs: list[str], out: Path, quick: bool = False, workers: int = 2,
              scheduler: str | None = None, progress: bool = True,
              coupled: bool = True) -> list[Path]:
    """Make the figures ``figs`` (names as in :data:`FIGURES`, or ``all``) into ``out``.

    ``coupled=False`` draws only what needs no coupled run (the lumped parts; for tests).
    """
    from . import report

    names = parse_figs(list(figs))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = Config.make(quick)
    runs = Runs(out)
    t0 = time.perf_counter()
    pts = needed_points(names, cfg) if coupled else []
    stats = runs.run(pts, workers, scheduler, progress=progress) if pts else {"points": 0}
    t_runs = time.perf_counter() - t0
    files: list[Path] = []
    broken: dict[str, str] = {}
    for f in names:
        try:
            files += make_figure(f, out, cfg, runs)
        except Exception as err:  # noqa: BLE001 — one figure's failure leaves the others
            broken[f] = f"{type(err).__name__}: {err}"
            files.append(_write_facts(out, f, f"Fig. {f}: not drawn", "drawing this figure "
                                      f"failed: {broken[f]}", [_row(
                                          "figure", "—", "failed", tol=None, note=broken[f])],
                                      cfg, {"failed": True}))
    meta = {"figs": names, "quick": quick, "width_m": cfg.width, "workers": workers,
            "coupled_points": len(pts), "ran": stats.get("ran", 0),
            "failed": stats.get("failed", 0), "failures": stats.get("failures", {}),
            "figures_failed": broken,
            "runs_wall_s": round(t_runs, 1),
            "total_wall_s": round(time.perf_counter() - t0, 1)}
    io.write_json(out / "facts" / "meta.json", meta)
    files.append(out / "facts" / "meta.json")
    files.append(report.write_report(out))
    if broken:
        raise SandslugError(f"figure(s) {', '.join(broken)} could not be drawn ("
                            + "; ".join(f"{k}: {v}" for k, v in broken.items()).replace("\n", " ")
                            + f"); the others and {out / 'report.html'} were written")
    return files
