"""report.html of a design search: objective against each variable, the Pareto front, the designs
on the lumped regime map, the best design's histories beside the rigid target and the paper's
G-III, and the table of designs. Figures go to ``DIR/figures/`` (PNG)."""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from .. import io  # noqa: E402
from ..diagnostics import smooth  # noqa: E402
from ..errors import SandslugError  # noqa: E402
from ..lumped import regime_map  # noqa: E402
from ..plots import REGIME_COLOURS  # noqa: E402
from .outputs import best_flags, columns, labelled, read_history_csv  # noqa: E402
from .problem import Design  # noqa: E402

STYLE = """body{font-family:system-ui,sans-serif;margin:0;background:#f6f6f4;color:#222}
header{background:#1f3b57;color:#fff;padding:16px 26px}header h1{margin:0;font-size:21px}
header p{margin:3px 0;font-size:13px;opacity:.9}main{padding:8px 26px 30px;max-width:1400px}
section{background:#fff;border:1px solid #ddd;border-radius:6px;margin:16px 0;padding:12px 16px}
h2{margin:0 0 6px;font-size:17px;color:#1f3b57}.cap{font-size:13px;color:#555}
img{max-width:100%;border:1px solid #eee}table{border-collapse:collapse;font-size:12px}
th,td{border-bottom:1px solid #e4e4e4;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#f0f3f6}td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.best td{background:#fff3c4}tr.screened td{color:#888}"""


def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _save(fig, path: Path) -> Path:
    io.savefig(fig, path)
    plt.close(fig)
    return path


def _xvals(var, rs):
    if var.kind == "choice":
        idx = {str(c): i for i, c in enumerate(var.choices)}
        return np.array([idx.get(str(r[var.name]), np.nan) for r in rs], float)
    return np.array([float(r[var.name]) if _num(r[var.name]) else np.nan for r in rs])


def fig_objectives(design: Design, rs: list[dict], best, path: Path) -> Path:
    nv, no = len(design.variables), len(design.objectives)
    w = 6.0 if nv == 1 else 4.2
    fig, axes = plt.subplots(no, nv, figsize=(w * nv, 3.4 * no), squeeze=False)
    done = [r for r in rs if r["status"] == "done"]
    scr = [r for r in rs if r["status"] == "screened"]
    for i, obj in enumerate(design.objectives):
        for j, var in enumerate(design.variables):
            ax = axes[i][j]
            for sub, style, lab in (([r for r in done if r["feasible"]],
                                     dict(marker="o", color="C0", ls=""), "feasible"),
                                    ([r for r in done if not r["feasible"]],
                                     dict(marker="o", mfc="none", color="C1", ls=""),
                                     "violates a constraint")):
                if sub:
                    x = _xvals(var, sub)
                    y = np.array([r[obj] if _num(r[obj]) else np.nan for r in sub])
                    o = np.argsort(x)
                    ax.plot(x[o], y[o], ms=5, label=lab, **style)
            if len(done) > 1 and var.kind != "choice" and nv == 1:
                x = _xvals(var, done)
                y = np.array([r[obj] if _num(r[obj]) else np.nan for r in done])
                o = np.argsort(x)
                ax.plot(x[o], y[o], "-", color="C0", lw=0.8, alpha=0.5)
            if scr:
                ax.plot(_xvals(var, scr), np.zeros(len(scr)), "|", color="0.5", ms=12,
                        transform=ax.get_xaxis_transform(), label="screened (lumped)")
            if best is not None:
                ax.plot(_xvals(var, [best]), [best[obj]], "*", color="C3", ms=13, label="best")
            if var.kind == "choice":
                ax.set_xticks(range(len(var.choices)))
                ax.set_xticklabels([str(c) for c in var.choices], rotation=30, ha="right",
                                   fontsize=7)
            else:
                if var.log:
                    ax.set_xscale("log")
                    ax.xaxis.set_minor_formatter(NullFormatter())
                pad = (var.high / var.low) ** 0.03 if var.log else 0.03 * (var.high - var.low)
                ax.set_xlim(*((var.low / pad, var.high * pad) if var.log
                              else (var.low - pad, var.high + pad)))
            ax.set_xlabel(labelled(var.name))
            ax.set_ylabel(labelled(obj))
            ax.grid(alpha=0.3)
    axes[0][-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.suptitle(f"{design.name}: objective against each variable", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def fig_pareto(design: Design, rs: list[dict], best, path: Path) -> Path:
    a, b = design.objectives[:2]
    fig, ax = plt.subplots(figsize=(5.6, 4.4))
    done = [r for r in rs if r["status"] == "done" and _num(r.get(a)) and _num(r.get(b))]
    for r in done:
        ax.plot(r[a], r[b], "o", color="C0" if r["feasible"] else "C1",
                mfc="C0" if r["feasible"] else "none", ms=5)
    front = sorted([r for r in done if r.get("pareto")], key=lambda r: r[a])
    if front:
        ax.plot([r[a] for r in front], [r[b] for r in front], "-", color="C3", lw=1.2,
                label="Pareto front (feasible)")
    if best is not None:
        ax.plot(best[a], best[b], "*", color="C3", ms=13, label="best.toml")
    ax.set_xlabel(f"{labelled(a)}, {design.directions[0]}")
    ax.set_ylabel(f"{labelled(b)}, {design.directions[1]}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def design_groups(design: Design, rs: list[dict]) -> list[dict]:
    """(H̄, σ̄_c, ψ, m̄) of each design's plate (empty where the target is not a plate)."""
    out = []
    for r in rs:
        try:
            sp = design.spec_for({v.name: r[v.name] for v in design.variables})
        except SandslugError:
            continue
        d = sp.target.lumped_plate(sp.sand)
        if d is None:
            return []
        g = d.groups()
        out.append({"row": r, "H_bar": g.H_bar, "sigma_bar": g.sigma_bar, "psi": g.psi,
                    "m_bar": g.m_bar, "rho_bar": g.rho_bar, "eps_D": g.eps_D,
                    "rho_max": g.rho_max})
    return out


def fig_regime_map(design: Design, groups: list[dict], best, path: Path) -> tuple[Path, str]:
    ref = next((g for g in groups if best is not None and g["row"] is best), groups[0])
    H = [g["H_bar"] for g in groups]
    S = [max(g["sigma_bar"], 1e-4) for g in groups]
    h_ax = np.logspace(math.log10(min(0.1, min(H) / 2)), math.log10(max(50.0, max(H) * 2)), 160)
    s_ax = np.logspace(math.log10(min(0.01, min(S) / 2)), math.log10(max(5.0, max(S) * 2)), 160)
    ds = regime_map(sigma_bar=s_ax, H_bar=h_ax, psi=ref["psi"], m_bar=ref["m_bar"],
                    rho_bar=ref["rho_bar"], eps_D=ref["eps_D"], rho_max=ref["rho_max"])
    fig, ax = plt.subplots(figsize=(6.2, 4.8))
    r = ds["regime"].values.T
    ax.pcolormesh(h_ax, s_ax, r, cmap=ListedColormap(REGIME_COLOURS),
                  norm=BoundaryNorm([0.5, 1.5, 2.5, 3.5, 4.5], 4), shading="nearest",
                  rasterized=True)
    ax.contour(h_ax, s_ax, r.astype(float), levels=[1.5, 2.5, 3.5], colors="k", linewidths=1)
    labels = []
    for g in groups:
        row = g["row"]
        st = row["status"]
        mk = {"done": "o", "failed": "x", "screened": "s", "invalid": "x"}.get(st, "o")
        ax.plot(g["H_bar"], max(g["sigma_bar"], 1e-4), mk, ms=6,
                mfc="none" if st != "done" else "#1f3b57", mec="#1f3b57" if st == "done"
                else "0.4")
        if st == "done" and row.get("regime"):
            labels.append((g["H_bar"], max(g["sigma_bar"], 1e-4), row["regime"]))
    for x, y, lab in _spread_labels(labels):  # never one label over another
        ax.annotate(lab, (x, y), xytext=(4, 3), textcoords="offset points", fontsize=7,
                    color="#7a0019")
    if best is not None:
        ax.plot(ref["H_bar"], ref["sigma_bar"], "*", color="C3", ms=15, label="best")
    ax.plot([], [], "o", color="#1f3b57", label="coupled run (its regime)")
    ax.plot([], [], "s", mfc="none", mec="0.4", label="screened (lumped)")
    for k, lab in enumerate(["I", "II", "III", "IV"], start=1):
        m = r == k
        if m.sum() > 30:
            yy, xx = np.nonzero(m)
            ax.text(10 ** np.log10(h_ax[xx]).mean(), 10 ** np.log10(s_ax[yy]).mean(), lab,
                    fontsize=13, weight="bold", color="#333", ha="center", va="center")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\bar H = H/c$")
    ax.set_ylabel(r"$\bar\sigma_c$")
    ax.legend(fontsize=7, loc="lower left")
    psis = sorted({round(g["psi"], 3) for g in groups})
    mbs = sorted({round(g["m_bar"], 3) for g in groups})
    ax.set_title(f"lumped regime map at ψ = {ref['psi']:.3g}, m̄ = {ref['m_bar']:.3g}", fontsize=9)
    note = (f"The map is drawn at the best design's ψ = {ref['psi']:.3g} and m̄ = "
            f"{ref['m_bar']:.3g}.")
    if len(psis) > 1 or len(mbs) > 1:
        note += (f" The designs span ψ = {psis[0]:g} … {psis[-1]:g} and m̄ = {mbs[0]:g} … "
                 f"{mbs[-1]:g}, so the boundaries hold exactly for the best design only.")
    return _save(fig, path), note


def _spread_labels(labels, min_sep: float = 0.06):
    """The (x, y, text) labels of a log–log plot that keep apart: a label within ``min_sep``
    decades of one already placed is dropped where it says the same and merged (``II/III``)
    where it says something else, so no label covers another."""
    placed: list[list] = []
    for x, y, lab in labels:
        lx, ly = math.log10(x), math.log10(y)
        near = next((p for p in placed if abs(p[3] - lx) < min_sep * 3 and
                     abs(p[4] - ly) < min_sep), None)
        if near is None:
            placed.append([x, y, lab, lx, ly])
        elif lab not in near[2].split("/"):
            near[2] = "/".join(sorted(set(near[2].split("/")) | {lab}))
    return [(p[0], p[1], p[2]) for p in placed]


P_T_SMOOTH_US = 1.0  # moving average of p_t for the figure (µs): a disc's contact is a spike


def fig_histories(runs: dict[str, Path], path: Path) -> Path | None:
    """p_t, I_t and ε_c against t (dimensional) of the runs in ``runs`` {label: folder}."""
    hs = {lab: read_history_csv(d / "history.csv") for lab, d in runs.items()}
    hs = {k: v for k, v in hs.items() if v is not None}
    I0 = {}  # each run's own I_0: the momentum axis is I_t/I_0, so slugs of any H compare
    for lab, d in runs.items():
        try:
            I0[lab] = float(json.loads((d / "summary.json").read_text())["I0"])
        except (OSError, KeyError, ValueError, TypeError):
            I0[lab] = None
    if not hs:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for i, (lab, h) in enumerate(hs.items()):
        t = h["t"] * 1e6
        st = dict(color=f"C{i}", lw=1.2 if i == 0 else 0.9)
        axes[0].plot(t, smooth(t, h["p_t"] / 1e6, P_T_SMOOTH_US), label=lab, **st)
        if I0.get(lab):
            axes[1].plot(t, h["I_t"] / I0[lab], label=lab, **st)
        if "eps_c" in h:
            axes[2].plot(t, h["eps_c"], label=lab, **st)
    for ax, yl in zip(axes, ("p_t (MPa)", "I_t/I_0 (each run's own I_0)", "ε_c")):
        ax.set_xlabel("t (µs)")
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axes[2].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    return _save(fig, path)


def _td(v) -> str:
    if v is None or v == "":
        return "<td></td>"
    if isinstance(v, bool):
        return f"<td>{'yes' if v else 'no'}</td>"
    if isinstance(v, float):
        return f"<td class=num>{v:.5g}</td>" if math.isfinite(v) else "<td></td>"
    return f"<td>{html.escape(str(v))}</td>"


def write_report(out: Path, design: Design, rs: list[dict], best, refs: dict[str, str],
                 stats: dict) -> Path:
    figs = out / "figures"
    figs.mkdir(exist_ok=True)
    parts = []

    def section(title, body, img=None, cap=""):
        im = f'<p><img src="figures/{img.name}" alt="{html.escape(title)}"></p>' if img else ""
        c = f'<p class="cap">{cap}</p>' if cap else ""
        parts.append(f"<section><h2>{html.escape(title)}</h2>{c}{im}{body}</section>")

    obj = ", ".join(f"{d} {k}" for k, d in zip(design.objectives, design.directions))
    cons = "; ".join(c.describe() for c in design.constraints) or "none"
    summ = (f"<ul><li>objective: {html.escape(obj)}; constraints: {html.escape(cons)}</li>"
            f"<li>{stats['evaluated']} evaluations ({stats['done']} done, {stats['failed']} "
            f"failed), {stats['screened']} designs screened out by the lumped model, "
            f"{stats['invalid']} invalid; {stats['ran']} coupled runs in this session, "
            f"{stats['reused']} reused</li>")
    if best is not None:
        vals = ", ".join(f"{v.name} = {best[v.name]:.5g}" if isinstance(best[v.name], float)
                         else f"{v.name} = {best[v.name]}" for v in design.variables)
        objs = ", ".join(f"{k} = {best[k]:.5g}" for k in design.objectives)
        summ += (f"<li><b>best</b> (trial {best['trial']}, <code>best.toml</code>): "
                 f"{html.escape(vals)} → {html.escape(objs)}; regime {best.get('regime')} "
                 f"(lumped {best.get('lumped_regime')})</li>")
    else:
        summ += "<li>no feasible design finished: no best.toml</li>"
    for line in best_flags(design, rs, best):
        summ += f"<li><b>{html.escape(line)}</b></li>"
    section("Summary", summ + "</ul>")
    if rs:
        p = fig_objectives(design, rs, best, figs / "objectives.png")
        section("Objective against each variable", "", p,
                "Filled: feasible; open: violates a constraint; ticks on the axis: designs the "
                "lumped screen excluded (no coupled run); star: the best design.")
    if design.multi and rs:
        p = fig_pareto(design, rs, best, figs / "pareto.png")
        section("Pareto front", "", p, "The feasible designs no other feasible design beats "
                "in every objective.")
    groups = design_groups(design, rs)
    if groups:
        p, note = fig_regime_map(design, groups, best, figs / "regime_map.png")
        section("The designs on the regime map", "", p,
                "Each design's (H̄, σ̄_c) on the lumped model's map (Fig. 5); labels: the regime "
                "the coupled run showed. " + note)
    if best is not None and best.get("keys"):
        runs = {f"best (trial {best['trial']})": out / best["point"].split(";")[0]}
        for lab, k in refs.items():
            runs[{"rigid": "rigid target", "G-III": "paper's G-III"}.get(lab, lab)] = \
                out / "points" / k
        p = fig_histories(runs, figs / "histories.png")
        if p is not None:
            section("The best design's histories", "", p,
                    "Transmitted pressure (moving average over 1 µs), transmitted momentum and "
                    "core compression of the best "
                    "design beside the same slug on a rigid target and the paper's G-III "
                    "(σ̄_c = 0.35, H̄ = 1, its own slug H = 10.37 mm, the base's width): the "
                    "momentum is each run's over its own I_0, so a slug of another height "
                    "compares.")
    cols = [c for c in columns(design) if c not in ("point",)]
    head = "".join(f"<th>{html.escape(labelled(c))}</th>" for c in cols)
    body = "".join(
        f'<tr class="{"best" if best is not None and r["trial"] == best["trial"] else r["status"]}'
        f'">' + "".join(_td(r.get(c)) for c in cols) + "</tr>" for r in rs)
    section("Designs", f'<div style="overflow-x:auto"><table><tr>{head}</tr>{body}</table></div>',
            cap="Also in designs.csv and designs.nc.")
    doc = (f"<!doctype html><html><head><meta charset=utf-8><title>design {html.escape(design.name)}"
           f"</title><style>{STYLE}</style></head><body><header><h1>sandslug design: "
           f"{html.escape(design.name)}</h1><p>base {html.escape(design.base.name)}; "
           f"{len(design.variables)} variable(s); sampler {design.search.sampler}, seed "
           f"{design.search.seed}</p></header><main>{''.join(parts)}</main></body></html>\n")
    io.write_text(out / "report.html", doc)
    return out / "report.html"
