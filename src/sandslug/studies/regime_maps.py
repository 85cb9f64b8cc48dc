"""Figs 5a, 5b: the lumped regime maps (ψ = 0.7, 10) with coupled spot runs near the boundaries.

The regime a spot run showed is :func:`sandslug.diagnostics.classify_regime`'s. :func:`write_map`
is the lumped map alone (``sandslug map`` and the demo).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from scipy.ndimage import distance_transform_edt

from .. import io, params as P
from ..diagnostics import early_peak
from ..lumped import regime_map
from ..plots import REGIME_COLOURS
from .facts import row
from .figure import Context, Figure, Made
from .paper import paper_value
from .points import Config, plate, spot_points
from .style import finish, plt

REGIME_LABELS = ["I", "II", "III", "IV"]
P_REG = {1: "I", 2: "II", 3: "III", 4: "IV"}
REG_N = {"I": 1, "II": 2, "III": 3, "IV": 4}


def _boundaries(ax, ds, **kw):
    """Regime boundaries: contours between regime numbers."""
    x, y = ds["H_bar"].values, ds["sigma_bar"].values
    r = ds["regime"].values.T.astype(float)  # (sigma, H)
    return ax.contour(x, y, r, levels=[1.5, 2.5, 3.5], **kw)


# the regimes in the paper's words (§2.2): the order in which the slug and the core densify
REGIME_MEANINGS = {
    "I": "core fully densified before the slug",
    "II": "slug densified, then the core (slap)",
    "III": "slug densified, core crush arrests (soft catch)",
    "IV": "no core crush (no plastic shock)",
}
CONTOUR_LEVELS = (0.2, 0.4, 0.6, 0.8)


def _contour_label_spots(cs, x, y, others: list[np.ndarray],
                         H_max: float = 3.0) -> list[tuple[float, float]]:
    """One label position per ε_c^max/ε_D contour of ``cs``: the point of its line (with H̄ ≤
    ``H_max`` and off the plot's edges) farthest, on the log axes, from the other contours and
    the lines ``others`` (arrays of (H̄, σ̄) vertices, e.g. the regime boundaries): there the
    labels stand clear, whereas the contours crowd together towards σ̄_c = 1 at large H̄."""
    lo_x, hi_x = np.log10(x[0]) + 0.06, min(np.log10(x[-1]), np.log10(H_max))
    lo_y, hi_y = np.log10(y[0]) + 0.06, np.log10(y[-1]) - 0.06
    lines = []
    for segs in cs.allsegs:
        sg = [a for a in segs if len(a)]
        lines.append(np.log10(np.concatenate(sg)) if sg else np.empty((0, 2)))
    extra = [np.log10(o) for o in others if len(o)]
    spots = []
    for i, lp in enumerate(lines):
        inside = ((lp[:, 0] > lo_x) & (lp[:, 0] < hi_x) & (lp[:, 1] > lo_y) & (lp[:, 1] < hi_y))
        cand = lp[inside]
        if not len(cand):
            continue
        rest = [m for j, m in enumerate(lines) if j != i and len(m)] + extra
        if rest:
            q = np.concatenate(rest)
            d = np.min(np.hypot(cand[:, None, 0] - q[None, :, 0],
                                cand[:, None, 1] - q[None, :, 1]), axis=1)
            # clear of the left edge too (the label's own half width, ~0.12 decade)
            d = np.minimum(d, 2.0 * (cand[:, 0] - lo_x + 0.06))
        else:
            d = np.zeros(len(cand))
        k = int(np.argmax(d))
        spots.append((float(10 ** cand[k, 0]), float(10 ** cand[k, 1])))
    return spots


def _edge_cells(r: np.ndarray) -> np.ndarray:
    """Cells of the grid ``r`` where the regime changes (a boundary passes)."""
    e = np.zeros(r.shape, bool)
    e[1:, :] |= r[1:, :] != r[:-1, :]
    e[:, 1:] |= r[:, 1:] != r[:, :-1]
    return e


def _label_spots(r: np.ndarray, x, y, avoid: list[tuple[float, float]],
                 avoid_cells: np.ndarray | None = None) -> dict[int, tuple]:
    """Where to write each regime's numeral: the point of its region farthest from the region's
    edge, away from the markers ``avoid`` [(H̄, σ̄), …] and the cells ``avoid_cells`` (the grid
    is on log axes, so index distance is log distance)."""
    lx, ly = np.log10(x), np.log10(y)
    dx = (lx[-1] - lx[0]) / max(len(lx) - 1, 1)
    dy = (ly[-1] - ly[0]) / max(len(ly) - 1, 1)
    LX, LY = np.meshgrid(lx, ly)
    near = np.zeros(r.shape, bool)
    for hx, sy in avoid:
        near |= np.hypot((LX - np.log10(hx)) / 0.22, (LY - np.log10(sy)) / 0.14) < 1.0
    if avoid_cells is not None and avoid_cells.any():
        near |= distance_transform_edt(~avoid_cells, sampling=(dy, dx)) < 0.1
    out = {}
    for k in range(1, 5):
        m = np.pad(r == k, 1)  # the plot's edge counts as an edge
        if m.sum() <= 20:
            continue
        d = distance_transform_edt(m, sampling=(dy, dx))[1:-1, 1:-1]
        d = np.where(near, 0.0, d)
        if d.max() <= 0:
            continue
        i, j = np.unravel_index(int(np.argmax(d)), d.shape)
        out[k] = (float(x[j]), float(y[i]))
    return out


def regime_map_figure(ds, path: str | Path, reference=None,
                      spots: list[dict] | None = None, title: str | None = None,
                      marks: list[tuple[str, float, float]] | None = None):
    """Fig. 5: the four regimes shaded, boundaries, ε_c^max/ε_D contours in regime III, G-I…G-IV.

    ``reference``: a map (ψ = 0.7) whose boundaries are drawn dashed (Fig. 5b).
    ``spots``: coupled-run results ``{"H_bar", "sigma_bar", "regime"}`` drawn as labelled markers.
    ``marks``: ``[(label, sigma_bar, H_bar), …]``, points of the user's own (a plate of theirs),
    each drawn as a star with its label. The legend beside the map names the regimes (§2.2).
    """
    fig, ax = plt.subplots(figsize=(6.6, 6.9))
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.33, top=0.95)
    x, y = ds["H_bar"].values, ds["sigma_bar"].values
    r = ds["regime"].values.T
    cmap = ListedColormap(REGIME_COLOURS)
    ax.pcolormesh(x, y, r, cmap=cmap, norm=BoundaryNorm([0.5, 1.5, 2.5, 3.5, 4.5], 4),
                  shading="nearest", rasterized=True)
    _boundaries(ax, ds, colors="k", linewidths=1.2)
    handles = [Patch(facecolor=c, edgecolor="0.4", lw=0.5,
                     label=f"{lab}: {REGIME_MEANINGS[lab]}")
               for c, lab in zip(REGIME_COLOURS, REGIME_LABELS)]
    eps = np.where(r == 3, ds["eps_c_max_over_eps_D"].values.T, np.nan)
    cs = ax.contour(x, y, eps, levels=list(CONTOUR_LEVELS), colors="#2b5d7d",
                    linewidths=0.7, linestyles=":")
    bounds = [sg for segs in _boundaries(ax, ds, colors="none").allsegs for sg in segs]
    at = _contour_label_spots(cs, x, y, bounds)
    if at:
        # not inline: matplotlib's inline cut takes out long pieces of a line on log axes
        for t in ax.clabel(cs, fmt="%.1f", fontsize=7, manual=at, inline=False):
            t.set_bbox({"boxstyle": "square,pad=0.05", "fc": REGIME_COLOURS[2], "ec": "none"})
    handles.append(Line2D([], [], color="#2b5d7d", lw=0.7, ls=":",
                          label=r"$\varepsilon_c^{max}/\varepsilon_D$ in regime III (labelled)"))
    if reference is not None:
        _boundaries(ax, reference, colors="k", linewidths=1.0, linestyles="--")
        handles.append(Line2D([], [], color="k", ls="--", lw=1.0,
                              label=f"boundaries, ψ = {reference.attrs.get('psi', 0.7):g}"))
    psi = ds.attrs.get("psi", P.PSI)
    avoid = list(at)
    if abs(psi - P.PSI) < 1e-12:
        for name, g in P.REFERENCE_GEOMETRIES.items():
            ax.plot(g["H_bar"], g["sigma_bar"], "o", mfc="white", mec="k", ms=7)
            ax.annotate(name, (g["H_bar"], g["sigma_bar"]), xytext=(5, 4),
                        textcoords="offset points", fontsize=8)
            avoid.append((g["H_bar"], g["sigma_bar"]))
        handles.append(Line2D([], [], marker="o", ls="none", mfc="white", mec="k", ms=7,
                              label="reference geometries G-I … G-IV"))
    if spots:
        markers = {"I": "s", "II": "^", "III": "D", "IV": "v"}
        for reg, m in markers.items():
            pts = [s for s in spots if s.get("regime") == reg]
            if pts:
                ax.plot([s["H_bar"] for s in pts], [s["sigma_bar"] for s in pts], m, ms=5,
                        mfc="none", mec="#7a0019")
                handles.append(Line2D([], [], marker=m, ls="none", ms=5, mfc="none",
                                      mec="#7a0019", label=f"coupled run: regime {reg}"))
    for label, sb, hb in marks or []:
        ax.plot(hb, sb, "*", ms=13, mfc="#d4148c", mec="k", mew=0.8, zorder=5)
        ax.annotate(label, (hb, sb), xytext=(7, -3), textcoords="offset points", fontsize=8,
                    weight="bold", zorder=5,
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "#d4148c",
                          "lw": 0.6, "alpha": 0.9})
        avoid.append((hb, sb))
    if marks:
        handles.append(Line2D([], [], marker="*", ls="none", ms=11, mfc="#d4148c", mec="k",
                              mew=0.8, label="your point(s)"))
    ref_cells = None
    if reference is not None and reference["regime"].shape == ds["regime"].shape:
        ref_cells = _edge_cells(reference["regime"].values.T)
    for k, (lx, ly) in _label_spots(r, x, y, avoid, ref_cells).items():
        ax.text(lx, ly, REGIME_LABELS[k - 1], fontsize=14, ha="center", va="center",
                weight="bold", color="#333333")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel(r"$\bar H = H/c$")
    ax.set_ylabel(r"$\bar\sigma_c = \sigma_c\varepsilon_s/(\bar\rho\rho_s v_0^2)$")
    ax.set_title(title or (f"Regime map, ψ = {psi:g}, m̄ = {ds.attrs.get('m_bar', 1):g}, "
                           f"ρ̄ = {ds.attrs.get('rho_bar', 0.2):g}"), fontsize=10)
    # under the map (it is shaded to its edges): the regimes and lines, then the markers
    n_lines = 4 + 1 + (reference is not None)
    first = ax.legend(handles=handles[:n_lines], loc="upper left", bbox_to_anchor=(-0.14, -0.1),
                      fontsize=7.5, frameon=False, title="regimes (lumped model, §2.2)",
                      title_fontsize=8, alignment="left", borderaxespad=0.0)
    if len(handles) > n_lines:
        ax.add_artist(first)
        ax.legend(handles=handles[n_lines:], loc="upper left", bbox_to_anchor=(0.63, -0.1),
                  fontsize=7.5, frameon=False, title="markers", title_fontsize=8,
                  alignment="left", borderaxespad=0.0)
    finish(fig, path)


def write_map(out: Path, psi: float = P.PSI, m_bar: float = P.M_BAR, rho_bar: float = P.RHO_BAR,
              eps_D: float = P.EPS_D, rho_max: float = P.RHO_MAX, n: int = 400,
              stem: str = "regime_map",
              marks: list[tuple[str, float, float]] | None = None,
              title: str | None = None) -> list[Path]:
    """``stem``.nc and ``stem``.png, the lumped map; for ψ ≠ 0.7 the ψ = 0.7 boundaries are
    dashed (Fig. 5b). ``marks``: ``[(label, sigma_bar, H_bar), …]`` drawn as labelled stars (and
    kept in the NetCDF file on a ``mark`` dimension). ``title``: the plot's, instead of the
    default."""
    ds = regime_map(psi=psi, m_bar=m_bar, rho_bar=rho_bar, eps_D=eps_D, rho_max=rho_max, n=n)
    ref = None
    if abs(psi - P.PSI) > 1e-12:
        ref = regime_map(psi=P.PSI, m_bar=m_bar, rho_bar=rho_bar, eps_D=eps_D, rho_max=rho_max,
                         n=n)
    nc, png = out / f"{stem}.nc", out / f"{stem}.png"
    io.write_dataset(nc, _with_marks(ds, marks) if marks else ds)
    regime_map_figure(ds, png, reference=ref, marks=marks, title=title)
    return [nc, png]


def _with_marks(ds, marks: list[tuple[str, float, float]]):
    """The map with the marked points on a ``mark`` dimension: label, σ̄_c, H̄."""
    return ds.assign(
        mark_label=("mark", np.array([m[0] for m in marks], dtype=str)),
        mark_sigma_bar=("mark", np.array([m[1] for m in marks], float),
                        {"long_name": "sigma_bar of a marked plate"}),
        mark_H_bar=("mark", np.array([m[2] for m in marks], float),
                    {"long_name": "H_bar of a marked plate"}))


class RegimeMapFigure(Figure):
    """Fig. 5a (ψ = 0.7, with G-I … G-IV) or 5b (ψ = 10, the ψ = 0.7 boundaries dashed)."""

    def __init__(self, name: str, psi: float):
        self.name, self.psi = name, psi
        self.title = f"Fig. {name}: regime map, ψ = {psi:g}"

    def spot_H(self, cfg: Config) -> tuple:
        return cfg.spot_H_a if self.psi == P.PSI else cfg.spot_H_b

    def points(self, cfg: Config):
        return [plate(cfg, s, h, psi=self.psi)
                for h, s in spot_points(cfg, self.psi, self.spot_H(cfg))]

    def draw(self, path: Path, ds, reference=None, spots=None, title=None):
        regime_map_figure(ds, path, reference=reference, spots=spots, title=title)

    def lumped_files(self, out: Path, stem: str, map_n: int = 400) -> list[Path]:
        """The lumped map alone, as ``stem``.nc/.png (the demo)."""
        return write_map(out, psi=self.psi, n=map_n, stem=stem)

    def compute(self, ctx: Context) -> Made:
        cfg, runs, psi, fig = ctx.cfg, ctx.runs, self.psi, self.name
        ds = regime_map(psi=psi, n=cfg.map_n)
        ref = regime_map(psi=P.PSI, n=cfg.map_n) if psi != P.PSI else None
        H_list = self.spot_H(cfg)
        spots = []
        sp = spot_points(cfg, psi, H_list)
        lum = regime_map(sigma_bar=np.array(sorted({s for _, s in sp})),
                         H_bar=np.array(sorted(set(H_list)), float), psi=psi)
        for hb, s in sp:
            pt = plate(cfg, s, hb, psi=psi)
            reg, info = runs.regime(pt)
            lr = P_REG[int(lum["regime"].sel(H_bar=hb, sigma_bar=s).item())]
            sm = runs.summary(pt) or {}
            spots.append({"H_bar": hb, "sigma_bar": s, "regime": reg, "lumped": lr,
                          "eps_c_max_over_eps_D": sm.get("eps_c_max_over_eps_D", np.nan),
                          **{k: (np.nan if v is None else v) for k, v in info.items()}})
        done = [s for s in spots if s["regime"] is not None]
        agree = [s for s in done if s["regime"] == s["lumped"]]
        plot = {"ds": ds, "reference": ref, "spots": done,
                "title": (f"Fig. {fig}: regime map, ψ = {psi:g} (lumped), with "
                          f"{len(done)} coupled spot runs")}
        sd = {}
        if spots:
            sd = {"spot_H_bar": ("spot", [s["H_bar"] for s in spots]),
                  "spot_sigma_bar": ("spot", [s["sigma_bar"] for s in spots]),
                  "spot_regime_coupled": ("spot", [REG_N.get(s["regime"], 0) for s in spots]),
                  "spot_regime_lumped": ("spot", [REG_N[s["lumped"]] for s in spots]),
                  "spot_eps_c_max_over_eps_D": ("spot", [s["eps_c_max_over_eps_D"]
                                                         for s in spots]),
                  "spot_t_bar_core_densified": ("spot", [s.get("t_bar_core_densified", np.nan)
                                                         for s in spots]),
                  "spot_t_bar_slug_densified": ("spot", [s.get("t_bar_slug_densified", np.nan)
                                                         for s in spots])}
        ds2 = ds.assign(**{k: xr.DataArray(np.asarray(v[1], float), dims=v[0])
                           for k, v in sd.items()})
        ds2.attrs.update({"psi": psi, "spot_rule": "see sandslug.diagnostics.classify_regime"})
        dis = [s for s in done if s["regime"] != s["lumped"]]
        rows = [row("coupled spot runs near the boundaries", paper_value("maps.spot_runs"),
                    len(done), tol=None),
                row("spots whose coupled regime equals the lumped one",
                    paper_value("maps.boundaries"), f"{len(agree)} of {len(done)}", tol=None,
                    note=("disagreeing: " + "; ".join(
                        f"H̄={s['H_bar']:g}, σ̄={s['sigma_bar']:g}: lumped {s['lumped']}, "
                        f"coupled {s['regime']} (ε_c^pl,max/ε_D = "
                        f"{s['eps_c_plastic_max_over_eps_D']:.3f})" for s in dis))
                    if dis else "")]
        above = [s for s in done if s["sigma_bar"] > 1.0]
        if above:
            epl = [s["eps_c_plastic_max_over_eps_D"] for s in above]
            rows.append(row("σ̄_c > 1 (lumped IV): plastic core strain ε_c^pl,max/ε_D of the "
                            "coupled runs", paper_value("maps.regime_IV_plastic_strain"),
                            f"{min(epl):.3f} – {max(epl):.3f}", tol=None,
                            note=f"the first-contact pressure transient (peak p̄_f "
                            f"{self._early_peak(ctx, above)}, within t̄ < 0.05) exceeds σ_c and "
                            "crushes a thin core a little; the lumped model has "
                            "no such transient. Rises with H̄: "
                            + ", ".join(f"H̄={s['H_bar']:g}: "
                                        f"{s['eps_c_plastic_max_over_eps_D']:.3f}"
                                        for s in sorted(above, key=lambda q: q["H_bar"]))))
        if psi == P.PSI:
            for name, g in P.REFERENCE_GEOMETRIES.items():
                lr = regime_map(sigma_bar=[g["sigma_bar"]], H_bar=[g["H_bar"]])
                rows.append(row(f"{name} (σ̄_c = {g['sigma_bar']:g}, H̄ = {g['H_bar']:g}): "
                                "lumped regime", paper_value(f"{name}.regime"),
                                P_REG[int(lr["regime"].item())], tol=None))
        caption = ("Lumped regime map (shaded; ε_c^max/ε_D contours in regime III). The regimes "
                   "(§2.2), by the order in which the slug and the core densify: I, the core "
                   "fully densifies before the slug; II, the slug densifies, then the core (the "
                   "face slaps into the foundation); III, the slug densifies and the core crush "
                   "arrests short of full densification (soft catch); IV, no plastic shock, the "
                   "core does not crush. Markers: coupled "
                   f"spot calculations near the boundaries, each marked by the regime the coupled "
                   f"run showed (unattached, W = {cfg.width * 1e3:g} mm), by the events of §2.1 in the order of "
                   "§2.2 (docs/regimes.md): IV if no plastic shock started (the core's row under "
                   "the face yields < 1 %); I/II if the core densified to its rear face (its row "
                   "on the foundation ≥ 0.95 ε_D), I when before the slug densified (∫(v_0 − "
                   "v_f)dt = ε_s H), II after; else III (the crush stopped short of the rear).")
        if ref is not None:
            caption += " Dashed: the ψ = 0.7 boundaries."
        return Made(plot, ds2, rows, caption)

    def _early_peak(self, ctx: Context, spots) -> str:
        pk = []
        for s in spots:
            h = ctx.runs.history(plate(ctx.cfg, s["sigma_bar"], s["H_bar"], psi=self.psi))
            if h is not None:
                pk.append(early_peak(h["t_bar"], h["p_f_bar"]))
        return f"{np.nanmin(pk):.2g} – {np.nanmax(pk):.2g}" if pk else "?"
