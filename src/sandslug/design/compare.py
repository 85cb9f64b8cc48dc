"""``sandslug compare DIR1 DIR2 … --out DIR``: finished runs side by side.

Each DIR is a run folder (``summary.json``, ``history.csv``: from ``simulate``, a sweep's or a
design's ``points/<key>/``) or a design folder (``designs.csv`` and ``best.toml``: its best
design's run is taken). Writes ``DIR/compare.csv`` (one row per run: the dimensional results
and the paper's ratios, then a column for every spec key whose value differs between the runs
and their warning codes) and ``DIR/compare.png`` (p_t, I_t and ε_c against t, overlaid). Runs
whose folders or names are alike are labelled by the keys that tell them apart.
"""

from __future__ import annotations

import csv
import io as _io
import json
from pathlib import Path

from .. import io
from ..errors import SandslugError
from ..spec import spec_from_dict
from .evaluate import summary_values
from .outputs import csv_cell
from .report import fig_histories

COLUMNS = ("run", "name", "areal_mass", "I0", "I_t_max", "I_t_avg", "I_t_final", "p_t_max",
           "stroke_max", "regime", "I_t_avg_over_I0", "I_t_max_over_I0", "p_t_bar_max",
           "eps_c_max_over_eps_D", "complete", "folder")
UNITS = {"areal_mass": "kg/m^2", "I0": "N s/m^2", "I_t_max": "N s/m^2", "I_t_avg": "N s/m^2",
         "I_t_final": "N s/m^2", "p_t_max": "Pa", "stroke_max": "m"}


def run_folder(d: Path) -> Path:
    """The run folder a DIR argument names (a design folder gives its best design's run)."""
    d = Path(d)
    if (d / "summary.json").exists():
        return d
    if (d / "designs.csv").exists():
        with open(d / "designs.csv", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        best = d / "best.toml"
        if not best.exists() or not rows:
            raise SandslugError(f"{str(d)!r} is a design folder without a best design "
                                "(no best.toml)", "DIR")
        for line in best.read_text().splitlines():
            if "its run: " in line:
                return d / line.split("its run: ", 1)[1].split()[0]
        raise SandslugError(f"{str(d)!r}: best.toml does not name its run", "DIR")
    if not d.exists():
        raise SandslugError(f"{str(d)!r} does not exist", "DIR")
    raise SandslugError(f"{str(d)!r} is not a sandslug run folder (no summary.json) nor a design "
                        "folder (no designs.csv)", "DIR")


def row_of(d: Path, label: str) -> dict:
    folder = run_folder(d)
    sm = json.loads((folder / "summary.json").read_text())
    spec_path = folder / "spec.json"
    if not spec_path.exists():
        raise SandslugError(f"{str(folder)!r} has no spec.json", "DIR")
    spec = spec_from_dict(json.loads(spec_path.read_text()), source=str(spec_path))
    v = summary_values(sm, spec)
    r = {"run": label, "name": spec.name, "folder": str(folder),
         "warnings": ";".join(sm.get("warning_codes") or []) or
         (f"{len(sm['warnings'])} (summary.json)" if sm.get("warnings") else ""),
         "_spec": _flat(spec.model_dump(exclude_none=True))}
    for k in COLUMNS:
        if k not in r:
            r[k] = v.get(k)
    return r


def _flat(d: dict, pre: str = "") -> dict:
    """A spec dict as {"section.key": value}."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{pre}{k}."))
        elif k not in ("name", "base"):
            out[f"{pre}{k}"] = v
    return out


def differing_keys(rows: list[dict]) -> list[str]:
    """The spec keys whose values differ between the runs (a key some run lacks counts)."""
    keys = dict.fromkeys(k for r in rows for k in r["_spec"])
    return [k for k in keys if len({json.dumps(r["_spec"].get(k)) for r in rows}) > 1]


def _distinct(rows: list[dict], diff: list[str]) -> None:
    """Give runs whose labels (or names) are alike the differing keys' values as well."""
    for col in ("run", "name"):
        if len({r[col] for r in rows}) < len(rows) and diff:
            for r in rows:
                r[col] = f"{r[col]} (" + ", ".join(f"{k}={r['_spec'].get(k)}" for k in diff) + ")"


def _labels(dirs: list[Path]) -> list[str]:
    names = [Path(d).name or str(d) for d in dirs]
    if len(set(names)) == len(names):
        return names
    return [str(d) for d in dirs]


def compare(dirs: list[str | Path], out: str | Path) -> tuple[list[dict], list[Path]]:
    """Write compare.csv and compare.png; return the rows and the files."""
    if len(dirs) < 1:
        raise SandslugError("compare needs at least one DIR", "DIR")
    dirs = [Path(d) for d in dirs]
    rows = [row_of(d, lab) for d, lab in zip(dirs, _labels(dirs))]
    diff = differing_keys(rows)
    _distinct(rows, diff)
    for r in rows:
        r.update({k: r["_spec"].get(k) for k in diff})
    cols = list(COLUMNS) + diff + ["warnings"]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    buf = _io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([csv_cell(r.get(c)) for c in cols])
    io.write_text(out / "compare.csv", buf.getvalue())
    png = plot(rows, out / "compare.png")
    return rows, [out / "compare.csv"] + ([png] if png is not None else [])


def plot(rows: list[dict], path: Path) -> Path | None:
    """p_t, I_t and ε_c of the compared runs overlaid (the design report's figure)."""
    return fig_histories({r["run"]: Path(r["folder"]) for r in rows}, path)


def table_lines(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Header (with units) and cells of the printed table."""
    cols = ("run", "areal_mass", "I_t_max", "I_t_avg", "p_t_max", "stroke_max", "regime",
            "I_t_avg_over_I0")
    extra = [k for k in rows[0] if "." in k] if rows else []  # the differing spec keys
    cols = cols + tuple(extra) + ("warnings",)
    head = [f"{c} ({UNITS[c]})" if c in UNITS else c for c in cols]
    cells = []
    for r in rows:
        line = []
        for c in cols:
            v = r.get(c)
            line.append("—" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v)))
        cells.append(line)
    return head, cells
