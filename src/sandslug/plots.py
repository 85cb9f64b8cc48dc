"""The figure of one run (``history.png``, :mod:`sandslug.outputs`), matplotlib (Agg).

The paper's figures are drawn by their figure objects in :mod:`sandslug.studies`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import savefig  # noqa: E402


# the regimes I–IV of Fig. 5 as every regime map colours them (studies/, design/)
REGIME_COLOURS = ["#f4c7a1", "#f7e7a6", "#bcd9ea", "#d6d6d6"]  # I, II, III, IV

# legends beside the panels, never over the curves
OUTSIDE = {"fontsize": 8, "loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0,
           "frameon": False}


def _panel(ax, ylabel: str):
    """A stacked panel's label, legend (beside it) and grid."""
    ax.set_ylabel(ylabel)
    ax.legend(**OUTSIDE)
    ax.grid(alpha=0.3)


def _stack(n: int):
    """n panels stacked over a shared time axis."""
    return plt.subplots(n, 1, figsize=(7.6, 2.4 * n + 0.6), sharex=True)


def _finish(fig, axes, path, title: str, xlabel: str):
    """The time axis's label, the title over the top panel, the file."""
    axes[-1].set_xlabel(xlabel)
    if title:
        axes[0].set_title(title, fontsize=10)
    savefig(fig, path)
    plt.close(fig)


def run_figure(h: dict, path: str | Path, title: str = "", lumped=None, eps_s: float | None = None):
    """A run at a glance: p̄_f and p̄_t, I_t/I_0 and (with a core) ε_c/ε_D against t̄.

    ``lumped``: a :class:`~sandslug.lumped.LumpedResult` overlaid on the compression panel.
    """
    has_core = "eps_c_over_eps_D" in h and np.nanmax(np.abs(h["eps_c_over_eps_D"])) > 0
    n = 3 if has_core else 2
    fig, axes = _stack(n)
    t = h["t_bar"]
    ax = axes[0]
    ax.plot(t, h["p_f_bar"], lw=0.8, label=r"$\bar p_f$")
    ax.plot(t, h["p_t_bar"], lw=0.8, label=r"$\bar p_t$")
    if eps_s:
        ax.axvline(eps_s, color="grey", lw=0.6, ls=":",
                   label=r"$\bar t = \varepsilon_s$" "\n(slug dense on\na fixed face)")
    _panel(ax, r"$\bar p = p\,\varepsilon_s/(\bar\rho\rho_s v_0^2)$")
    ax = axes[1]
    ax.plot(t, h["I_t_over_I0"], color="C2", lw=1.0, label=r"$I_t/I_0$")
    ax.axhline(1.0, color="grey", lw=0.6, ls="--", label=r"$I_t = I_0$")
    _panel(ax, r"$I_t/I_0$")
    if has_core:
        ax = axes[2]
        ax.plot(t, h["eps_c_over_eps_D"], color="C3", lw=1.0, label="coupled")
        if lumped is not None:
            ax.plot(lumped.t_bar, lumped.eps_c_over_eps_D, "k--", lw=0.9, label="lumped model")
        _panel(ax, r"$\varepsilon_c/\varepsilon_D$")
    _finish(fig, axes, path, title, r"$\bar t = t v_0/H$")


def beam_figure(h: dict, path: str | Path, title: str = "", impulse: bool = False):
    """A beam run at a glance, against t in ms: the pressures (sand runs) and I_t/I_0, the
    mid-span deflections w_mid (back face) and w_front (front face) in mm, and a sandwich's core
    crush at mid-span."""
    has_core = "core_crush_mid" in h
    n = 3 if has_core else 2
    fig, axes = _stack(n)
    t = np.asarray(h["t"]) * 1e3
    ax = axes[0]
    if not impulse:
        ax.plot(t, h["p_f_bar"], lw=0.8, label=r"$\bar p_f$ (sand on the beam)")
    ax.plot(t, h["I_t_over_I0"], color="C2", lw=1.0, label=r"$I_t/I_0$ (supports)")
    ax.axhline(1.0, color="grey", lw=0.6, ls="--", label=r"$I_0$")
    _panel(ax, r"$I_t/I_0$" if impulse else r"$\bar p_f$,  $I_t/I_0$")
    ax = axes[1]
    ax.plot(t, np.asarray(h["w_mid"]) * 1e3, color="C3", lw=1.0, label=r"$w_{mid}$ (back face)")
    if "w_front" in h:
        ax.plot(t, np.asarray(h["w_front"]) * 1e3, color="C1", lw=0.8, ls="--",
                label=r"$w_{front}$ (front face)")
    _panel(ax, "mid-span deflection (mm)")
    if has_core:
        ax = axes[2]
        ax.plot(t, np.asarray(h["core_crush_mid"]) * 1e3, color="C4", lw=1.0,
                label="core crush at mid-span")
        _panel(ax, "crush (mm)")
    _finish(fig, axes, path, title, r"$t$ (ms)")


def footprint_figure(t_bar, field: dict, p0: float, path: str | Path, title: str = ""):
    """The pressure footprint p(r, t)/p_0 of a 3D run: a map over (t̄, r) and its radial
    profiles at a few times."""
    p = np.asarray(field["data"], float) / p0
    r = np.asarray(field["coords"]["r"][0], float) * 1e3
    t = np.asarray(t_bar, float)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    im = a1.pcolormesh(t, r, p.T, shading="nearest", cmap="magma")
    fig.colorbar(im, ax=a1, label=r"$p(r,t)/p_0$")
    a1.set_xlabel(r"$\bar t = t v_0/H$")
    a1.set_ylabel("r (mm)")
    for tb in (0.1, 0.3, 0.5, 0.7):
        k = int(np.searchsorted(t, tb))
        if k < len(t):
            a2.plot(r, p[k], label=rf"$\bar t$ = {t[k]:.2f}")
    a2.set_xlabel("r (mm)")
    a2.set_ylabel(r"$p/p_0$")
    a2.legend(fontsize=8)
    fig.suptitle(title or "pressure footprint")
    savefig(fig, path)
    plt.close(fig)
