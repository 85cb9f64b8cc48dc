"""The files of a design search: designs.csv, designs.nc, best.toml (and pareto/), from the study.

designs.csv / designs.nc hold one row per evaluated design (docs/contracts.md lists the
columns): ``trial``, ``status`` (done, failed, screened, invalid), ``feasible``, the variables,
the objective(s) (and ``<objective>_std`` over the seeds where ``seeds`` > 1), the constrained
keys, ``pareto`` (several objectives), ``regime`` (the coupled run's) and ``lumped_regime``, the
dimensional keys of summary.json (``areal_mass``, ``I0``, ``I_t_max``, ``I_t_avg``,
``I_t_final``, ``p_t_max``, ``p_f_max``, ``stroke_max``), ``eps_c_max_over_eps_D``, the lumped
model's ``lumped_stroke_max`` and ``lumped_eps_c_max_over_eps_D``, ``complete``, ``point`` (the
point folder(s), ``points/<key>`` relative to DIR) and ``reason`` (why a design was screened out
or failed). A screened design has only the exact keys (areal mass, I_0) and the lumped ones.
"""

from __future__ import annotations

import csv
import io as _io
import json
import math
from pathlib import Path

import numpy as np

from .. import io
from ..spec import Spec
from .evaluate import DIMENSIONAL
from .problem import Design

STATUSES = ("done", "failed", "screened", "invalid")
# CF units of the columns (UDUNITS spelling)
UNITS = {"areal_mass": "kg m-2", "I0": "N s m-2", "I_t_max": "N s m-2", "I_t_avg": "N s m-2",
         "I_t_final": "N s m-2", "p_t_max": "Pa", "p_f_max": "Pa", "p0": "Pa", "stroke_max": "m",
         "lumped_stroke_max": "m", "wall_time_s": "s"}
LONG_NAMES = {
    "trial": "trial number of the search (Optuna)",
    "status": "done, failed, screened (excluded by the lumped screen) or invalid",
    "feasible": "1 if the design meets every constraint",
    "pareto": "1 if the design is on the Pareto front of the feasible designs",
    "regime": "regime I-IV the coupled run showed (Fig. 5)",
    "lumped_regime": "regime I-IV of the lumped model (section 2)",
    "areal_mass": "mass of the structure per unit area of face",
    "I0": "areal momentum of the slug rho_bar rho_s H v_0",
    "I_t_max": "maximum transmitted momentum per unit area",
    "I_t_avg": "time-averaged transmitted momentum per unit area (10 periods, section 3.3)",
    "I_t_final": "transmitted momentum per unit area at the end",
    "p_t_max": "maximum transmitted pressure", "p_f_max": "maximum face pressure",
    "stroke_max": "maximum core crush eps_c_max c",
    "eps_c_max_over_eps_D": "maximum core compression over eps_D",
    "lumped_stroke_max": "core crush of the lumped model eps_c_max c",
    "lumped_eps_c_max_over_eps_D": "core compression of the lumped model over eps_D",
    "complete": "1 if every run of the design is complete (its summary.json's complete)",
    "final": ("1 if every run's answer is final for the design (complete, or incomplete only "
              "for ending at the design end: warning codes t_end_before_default, "
              "core_densified, pt_max_mesh_sensitive)"),
    "densified": "1 if a run's core densified (its answer depends on target.hardening_modulus)",
    "warnings": "the warning codes of the design's runs (docs/contracts.md), ';'-separated",
    "point": "point folder(s) of the design's runs, relative to the design folder",
    "reason": "why the design was screened out or failed",
    "I_t_avg_over_I0": "time-averaged transmitted momentum I_t^avg/I_0",
    "I_t_max_over_I0": "maximum transmitted momentum I_t^max/I_0",
    "I_t_final_over_I0": "transmitted momentum at the end I_t/I_0",
    "p_t_bar_max": "maximum transmitted pressure p_t/p_0",
}


# the units a person reads (the table's header, the axes, the console), SI
_SHOWN_UNITS = {"kg m-2": "kg/m²", "N s m-2": "N s/m²", "Pa": "Pa", "m": "m", "s": "s"}
_FIELD_UNITS = (("thickness", "m"), ("width", "m"), ("height", "m"), ("span", "m"),
                ("lateral_size", "m"), ("diameter", "m"), ("density", "kg/m³"),
                ("strength", "Pa"), ("modulus", "Pa"), ("yield", "Pa"), ("velocity", "m/s"))


def unit_of(key: str) -> str:
    """The unit of a column or variable (``target.core_thickness`` → m), "" where it has none
    (normalised keys, flags, names)."""
    base = key[:-4] if key.endswith("_std") else key
    if base in UNITS:
        return _SHOWN_UNITS.get(UNITS[base], UNITS[base])
    if "." in base:
        field = base.split(".", 1)[1]
        return next((u for k, u in _FIELD_UNITS if k in field), "")
    return ""


def labelled(key: str) -> str:
    """``key (unit)``, or the key where it has none."""
    u = unit_of(key)
    return f"{key} ({u})" if u else key


def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def columns(design: Design) -> list[str]:
    cols = ["trial", "status", "feasible"] + [v.name for v in design.variables]
    cols += design.objectives
    if design.search.seeds > 1:
        cols += [f"{k}_std" for k in design.objectives]
    cols += [c.key for c in design.constraints]
    if design.multi:
        cols.append("pareto")
    cols += ["regime", "lumped_regime", *DIMENSIONAL, "eps_c_max_over_eps_D",
             "lumped_stroke_max", "lumped_eps_c_max_over_eps_D", "complete", "final",
             "densified", "warnings", "point", "reason"]
    return list(dict.fromkeys(cols))


def rows(design: Design, study) -> list[dict]:
    """One dict per evaluated design (trials lost in a kill or still in flight are left out)."""
    out = []
    for t in sorted(study.get_trials(deepcopy=False), key=lambda t: t.number):
        a = t.user_attrs
        st = a.get("status")
        if st not in STATUSES:
            continue
        scr = a.get("screen") or {}
        vals = dict(a.get("values") or {}) if st in ("done", "failed") else {}
        for k in ("areal_mass", "I0"):  # exact, known for every design
            vals.setdefault(k, scr.get(k))
        r = {"trial": t.number, "status": st,
             "feasible": bool(a.get("feasible")) if st == "done" else False,
             **{v.name: t.params.get(v.name) for v in design.variables}}
        for k in design.objectives:
            r[k] = vals.get(k)
            if design.search.seeds > 1:
                r[f"{k}_std"] = (a.get("spread") or {}).get(k)
        for c in design.constraints:
            r[c.key] = vals.get(c.key) if c.key != "regime" else vals.get("regime")
        r.update({k: vals.get(k) for k in DIMENSIONAL})
        r["regime"] = vals.get("regime")
        r["lumped_regime"] = a.get("regime_lumped")
        r["eps_c_max_over_eps_D"] = vals.get("eps_c_max_over_eps_D")
        r["lumped_stroke_max"] = scr.get("stroke_max")
        r["lumped_eps_c_max_over_eps_D"] = scr.get("eps_c_max_over_eps_D")
        r["complete"] = vals.get("complete") if st == "done" else None
        r["final"] = vals.get("final", vals.get("complete")) if st == "done" else None
        r["densified"] = vals.get("densified") if st == "done" else None
        r["warnings"] = ";".join(vals.get("warning_codes") or []) if st == "done" else ""
        r["point"] = ";".join(f"points/{k}" for k in a.get("keys") or [])
        r["reason"] = a.get("reason", "")
        r["keys"] = list(a.get("keys") or [])
        out.append(r)
    if design.multi:
        front = pareto_front(design, out)
        for r in out:
            r["pareto"] = r["trial"] in front
    return out


def _signed(design: Design, r: dict) -> list[float]:
    """The objectives of a row as values to minimise."""
    return [(r[k] if d == "minimize" else -r[k]) for k, d in zip(design.objectives,
                                                                   design.directions)]


def pareto_front(design: Design, rs: list[dict]) -> set[int]:
    """Trial numbers of the feasible designs no other feasible design dominates."""
    cand = [r for r in rs if r["status"] == "done" and r["feasible"]
            and all(_num(r.get(k)) for k in design.objectives)]
    pts = {r["trial"]: _signed(design, r) for r in cand}
    front = set()
    for i, a in pts.items():
        if not any(all(x <= y for x, y in zip(b, a)) and any(x < y for x, y in zip(b, a))
                   for j, b in pts.items() if j != i):
            front.add(i)
    return front


def best_row(design: Design, rs: list[dict]) -> dict | None:
    """The best feasible design: the extreme of the objective (with several, the Pareto design
    best in the first objective); complete runs are preferred over incomplete ones."""
    cand = [r for r in rs if r["status"] == "done" and r["feasible"]
            and all(_num(r.get(k)) for k in design.objectives)]
    if design.multi:
        front = pareto_front(design, rs)
        cand = [r for r in cand if r["trial"] in front]
    if not cand:
        return None
    return min(cand, key=lambda r: (r.get("final") is False, _signed(design, r)[0]))


# ---------------------------------------------------------------------------------------------
# files
# ---------------------------------------------------------------------------------------------

def csv_cell(v) -> str:
    """One CSV cell: empty for None and non-finite floats, repr for floats (round-trips)."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def write_csv(path: Path, design: Design, rs: list[dict]) -> None:
    cols = columns(design)
    buf = _io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rs:
        w.writerow([csv_cell(r.get(c)) for c in cols])
    io.write_text(path, buf.getvalue())


def write_nc(path: Path, design: Design, rs: list[dict]) -> None:
    """designs.nc: the columns of designs.csv on the dimension ``trial``, with CF attributes."""
    import xarray as xr

    cols = [c for c in columns(design) if c != "trial"]
    data = {}
    for c in cols:
        vals = [r.get(c) for r in rs]
        attrs = {"long_name": LONG_NAMES.get(c, c)}
        base = c[:-4] if c.endswith("_std") else c
        if base in UNITS:
            attrs["units"] = UNITS[base]
        elif c not in ("status", "regime", "lumped_regime", "point", "reason", "warnings"):
            attrs["units"] = "1"
        var = next((v for v in design.variables if v.name == c), None)
        if c in ("feasible", "pareto", "complete", "final", "densified"):
            arr = np.array([-1 if v is None else int(bool(v)) for v in vals], dtype=np.int8)
            attrs.update({"flag_values": np.array([0, 1], dtype=np.int8),
                          "flag_meanings": "false true", "_FillValue": np.int8(-1)})
        elif (var is not None and var.kind == "choice") or c in (
                "status", "regime", "lumped_regime", "point", "reason", "warnings"):
            arr = np.array(["" if v is None else str(v) for v in vals], dtype=str)
            attrs.pop("units", None)
        else:
            arr = np.array([float(v) if _num(v) else np.nan for v in vals], dtype=float)
        if var is not None:
            attrs["long_name"] = f"design variable {c}"
            if var.kind != "choice":
                attrs.update({"valid_min": var.low, "valid_max": var.high,
                              "scale": "log" if var.log else "linear"})
        data[c] = xr.Variable(("trial",), arr, attrs=attrs)
    trial = np.array([r["trial"] for r in rs], dtype=np.int64)
    ds = xr.Dataset(data, coords={"trial": ("trial", trial, {"long_name": LONG_NAMES["trial"]})})
    ds.attrs.update({
        "Conventions": "CF-1.10", "title": f"sandslug design search: {design.name}",
        "source": "sandslug design", "objectives": json.dumps(design.objectives),
        "directions": json.dumps(design.directions),
        "constraints": json.dumps([c.describe() for c in design.constraints]),
        "design": design.source_text,
        "base_spec": json.dumps(design.base.model_dump(exclude_none=True)),
        "comment": "2D plane strain: pressures and momenta per unit area of face"})
    io.write_dataset(path, ds)


# --- TOML -------------------------------------------------------------------------------------

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def spec_toml(spec: Spec, header: str = "") -> str:
    """A spec as TOML that :func:`sandslug.spec.load_spec_file` reads back to the same spec."""
    data = spec.model_dump(exclude_none=True, exclude={"base"})
    lines = [f"# {ln}" if ln else "#" for ln in header.splitlines()]
    lines += [f"name = {_toml_value(data.pop('name', spec.name))}"]
    for sec, tbl in data.items():
        if not isinstance(tbl, dict):
            lines.append(f"{sec} = {_toml_value(tbl)}")
            continue
        lines.append(f"\n[{sec}]")
        for k, v in tbl.items():
            if isinstance(v, dict):
                continue
            lines.append(f"{k} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


def write_best(out: Path, design: Design, rs: list[dict]) -> dict | None:
    """best.toml (and pareto/trial-N.toml for each front design); returns the best row."""
    best = best_row(design, rs)
    target = out / "best.toml"
    if best is None:
        if target.exists():
            target.unlink()
        return None
    params = {v.name: best[v.name] for v in design.variables}
    spec = design.spec_for(params)
    objs = ", ".join(f"{k} = {best[k]:.6g}" for k in design.objectives)
    seeds = (f"\n(mean over {design.search.seeds} packings; this spec is the first, "
             f"sand.seed = {spec.sand.seed})" if design.search.seeds > 1 else "")
    ends = design.seed_specs(spec)[0].run.t_end_bar
    if ends is not None and spec.run.t_end_bar is None:
        seeds += (f"\n(its run stopped at the design end t_bar = {ends:g}, where its answer was "
                  "final; this spec runs to simulate's default end)")
    head = (f"best design of the search {design.name!r} (trial {best['trial']}): {objs}\n"
            f"regime {best.get('regime') or '-'}, areal mass {best.get('areal_mass') or float('nan'):.4g} "
            f"kg/m^2; its run: {best['point'].split(';')[0]}{seeds}\n"
            f"run it with: sandslug simulate best.toml --out DIR")
    io.write_text(target, spec_toml(spec.model_copy(update={"name": f"{design.name}-best"}),
                                    head))
    if design.multi:
        pdir = out / "pareto"
        pdir.mkdir(exist_ok=True)
        for r in rs:
            if r.get("pareto"):
                sp = design.spec_for({v.name: r[v.name] for v in design.variables})
                o = ", ".join(f"{k} = {r[k]:.6g}" for k in design.objectives)
                io.write_text(pdir / f"trial-{r['trial']}.toml",
                              spec_toml(sp.model_copy(update={"name": f"{design.name}-"
                                                              f"trial-{r['trial']}"}),
                                        f"Pareto design, trial {r['trial']}: {o}"))
    return best


def read_history_csv(path: Path) -> dict[str, np.ndarray] | None:
    """A run's history.csv as columns (None if it is missing)."""
    if not Path(path).exists():
        return None
    with open(path, encoding="utf-8") as f:
        head = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {k: data[:, i] for i, k in enumerate(head)}


ACTIVE = 0.02  # a constraint within 2 % of its bound at the best design is active
ON_BOUND = 0.01  # a variable within 1 % of its range (log range where log) sits on its bound


def best_flags(design: Design, rs: list[dict], best: dict | None) -> list[str]:
    """What an engineer judges the answer by, one line each: how many finished designs (and
    whether the best) densified, the constraints active at the best design, the variables that
    sit on a bound of their range."""
    out = []
    done = [r for r in rs if r["status"] == "done"]
    dens = [r for r in done if r.get("densified")]
    if dens:
        which = ("every" if len(dens) == len(done) else f"{len(dens)} of {len(done)}")
        also = (", the best too" if best is not None and best.get("densified") and
                len(dens) < len(done) else "")
        out.append(f"{which} finished design's core densified{also}: those answers depend on "
                   "target.hardening_modulus (E_t; docs/trust.md)")
    if best is None:
        return out
    for c in design.constraints:
        v = best.get(c.key)
        if c.key == "regime" or not _num(v):
            continue
        for bound, side in ((c.max, "max"), (c.min, "min")):
            if bound is not None and abs(v - bound) <= ACTIVE * max(abs(bound), 1e-300):
                out.append(f"active constraint at the best design: {c.key} = {v:.4g} "
                           f"{unit_of(c.key)} against its {side} {bound:g}".replace("  ", " "))
    for v in design.variables:
        x = best.get(v.name)
        if v.kind == "choice" or not _num(x):
            continue
        span = (math.log(v.high / v.low) if v.log else v.high - v.low) or 1.0
        for bound, side in ((v.low, "low"), (v.high, "high")):
            d = abs(math.log(x / bound)) if v.log else abs(x - bound)
            if d <= ON_BOUND * span:
                out.append(f"the best design sits on the {side} bound of {v.name} = {x:.4g} "
                           f"{unit_of(v.name)} (its range {v.low:g}–{v.high:g}): the optimum "
                           "may lie beyond it".replace("  ", " "))
    return out
