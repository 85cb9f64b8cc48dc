"""Figures, styled after the paper's axes and normalisations (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402

from . import params as P  # noqa: E402
from .io import savefig  # noqa: E402

REGIME_COLOURS = ["#f4c7a1", "#f7e7a6", "#bcd9ea", "#d6d6d6"]  # I, II, III, IV
REGIME_LABELS = ["I", "II", "III", "IV"]


def _boundaries(ax, ds, **kw):
    """Regime boundaries: contours between regime numbers."""
    x, y = ds["H_bar"].values, ds["sigma_bar"].values
    r = ds["regime"].values.T.astype(float)  # (sigma, H)
    return ax.contour(x, y, r, levels=[1.5, 2.5, 3.5], **kw)


def regime_map_figure(ds, path: str | Path, reference=None,
                      spots: list[dict] | None = None, title: str | None = None):
    """Fig. 5: the four regimes shaded, boundaries, ε_c^max/ε_D contours in regime III, G-I…G-IV.

    ``reference``: a map (ψ = 0.7) whose boundaries are drawn dashed (Fig. 5b).
    ``spots``: coupled-run results ``{"H_bar", "sigma_bar", "regime"}`` drawn as labelled markers.
    """
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    x, y = ds["H_bar"].values, ds["sigma_bar"].values
    r = ds["regime"].values.T
    cmap = ListedColormap(REGIME_COLOURS)
    ax.pcolormesh(x, y, r, cmap=cmap, norm=BoundaryNorm([0.5, 1.5, 2.5, 3.5, 4.5], 4),
                  shading="nearest", rasterized=True)
    _boundaries(ax, ds, colors="k", linewidths=1.2)
    eps = np.where(r == 3, ds["eps_c_max_over_eps_D"].values.T, np.nan)
    cs = ax.contour(x, y, eps, levels=[0.2, 0.4, 0.6, 0.8], colors="#2b5d7d",
                    linewidths=0.7, linestyles=":")
    ax.clabel(cs, fmt="%.1f", fontsize=7)
    if reference is not None:
        _boundaries(ax, reference, colors="k", linewidths=1.0, linestyles="--")
        ax.plot([], [], "k--", label=f"boundaries, ψ = {reference.attrs.get('psi', 0.7):g}")
    psi = ds.attrs.get("psi", P.PSI)
    if abs(psi - P.PSI) < 1e-12:
        for name, g in P.REFERENCE_GEOMETRIES.items():
            ax.plot(g["H_bar"], g["sigma_bar"], "o", mfc="white", mec="k", ms=7)
            ax.annotate(name, (g["H_bar"], g["sigma_bar"]), xytext=(5, 4),
                        textcoords="offset points", fontsize=8)
    if spots:
        markers = {"I": "s", "II": "^", "III": "D", "IV": "v"}
        for reg, m in markers.items():
            pts = [s for s in spots if s.get("regime") == reg]
            if pts:
                ax.plot([s["H_bar"] for s in pts], [s["sigma_bar"] for s in pts], m, ms=5,
                        mfc="none", mec="#7a0019", label=f"coupled run: regime {reg}")
    # regime labels at the centroid of each region (in log space)
    lx, ly = np.meshgrid(np.log10(x), np.log10(y))
    for k, lab in enumerate(REGIME_LABELS, start=1):
        m = r == k
        if m.sum() > 20:
            ax.text(10 ** lx[m].mean(), 10 ** ly[m].mean(), lab, fontsize=14, ha="center",
                    va="center", weight="bold", color="#333333")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\bar H = H/c$")
    ax.set_ylabel(r"$\bar\sigma_c = \sigma_c\varepsilon_s/(\bar\rho\rho_s v_0^2)$")
    ax.set_title(title or (f"Regime map, ψ = {psi:g}, m̄ = {ds.attrs.get('m_bar', 1):g}, "
                           f"ρ̄ = {ds.attrs.get('rho_bar', 0.2):g}"), fontsize=10)
    if reference is not None or spots:
        ax.legend(loc="lower left", fontsize=7, framealpha=0.9)
    savefig(fig, path)
    plt.close(fig)


def compression_histories_figure(results: dict, path: str | Path, coupled: dict | None = None):
    """Fig. 6a: ε_c/ε_D against t̄ for lumped results ``{name: LumpedResult}``.

    ``coupled``: optional ``{name: (t_bar, eps_c_over_eps_D)}`` drawn as dashed lines.
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    colours = {"G-I": "C0", "G-II": "C1", "G-III": "C2", "G-IV": "C3"}
    t_max = max([3.5] + [float(r.t_bar[-1]) * 1.05 for r in results.values()])
    for name, r in results.items():
        # after the event nothing moves: hold the final compression to the edge of the plot
        t = np.append(r.t_bar, t_max)
        e = np.append(r.eps_c_over_eps_D, r.eps_c_over_eps_D[-1])
        ax.plot(t, e, color=colours.get(name), label=f"{name} lumped")
    for name, (t, e) in (coupled or {}).items():
        ax.plot(t, e, "--", color=colours.get(name), label=f"{name} coupled")
    ax.set_xlim(0, t_max)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel(r"$\bar t = t v_0/H$")
    ax.set_ylabel(r"$\varepsilon_c/\varepsilon_D$")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    savefig(fig, path)
    plt.close(fig)


def slices_figure(slices: dict, path: str | Path, coupled: dict | None = None):
    """Fig. 6b: ε_c^max/ε_D against σ̄_c for slices ``{H_bar: (sigma_bar, eps)}``."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    for k, (Hb, (s, e)) in enumerate(sorted(slices.items())):
        ax.plot(s, e, color=f"C{k}", label=rf"$\bar H$ = {Hb:g} lumped")
        if coupled and Hb in coupled:
            cs, ce = coupled[Hb]
            ax.plot(cs, ce, "o", color=f"C{k}", mfc="none", label=rf"$\bar H$ = {Hb:g} coupled")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\bar\sigma_c$")
    ax.set_ylabel(r"$\varepsilon_c^{max}/\varepsilon_D$")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    savefig(fig, path)
    plt.close(fig)


def run_figure(h: dict, path: str | Path, title: str = "", lumped=None, eps_s: float | None = None):
    """A run at a glance: p̄_f and p̄_t, I_t/I_0 and (with a core) ε_c/ε_D against t̄.

    ``lumped``: a :class:`~sandslug.lumped.LumpedResult` overlaid on the compression panel.
    """
    has_core = "eps_c_over_eps_D" in h and np.nanmax(np.abs(h["eps_c_over_eps_D"])) > 0
    n = 3 if has_core else 2
    fig, axes = plt.subplots(n, 1, figsize=(6.4, 2.4 * n + 0.6), sharex=True)
    t = h["t_bar"]
    ax = axes[0]
    ax.plot(t, h["p_f_bar"], lw=0.8, label=r"$\bar p_f$")
    ax.plot(t, h["p_t_bar"], lw=0.8, label=r"$\bar p_t$")
    if eps_s:
        ax.axvline(eps_s, color="grey", lw=0.6, ls=":")
    ax.set_ylabel(r"$\bar p = p\,\varepsilon_s/(\bar\rho\rho_s v_0^2)$")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    ax = axes[1]
    ax.plot(t, h["I_t_over_I0"], color="C2", lw=1.0)
    ax.axhline(1.0, color="grey", lw=0.6, ls="--")
    ax.set_ylabel(r"$I_t/I_0$")
    ax.grid(alpha=0.3)
    if has_core:
        ax = axes[2]
        ax.plot(t, h["eps_c_over_eps_D"], color="C3", lw=1.0, label="coupled")
        if lumped is not None:
            ax.plot(lumped.t_bar, lumped.eps_c_over_eps_D, "k--", lw=0.9, label="lumped model")
        ax.set_ylabel(r"$\varepsilon_c/\varepsilon_D$")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel(r"$\bar t = t v_0/H$")
    if title:
        axes[0].set_title(title, fontsize=10)
    savefig(fig, path)
    plt.close(fig)
