"""Paper-style figures for the reproduction (Figs 6a, 6b, 8–17), matplotlib (Agg).

Each function takes plain arrays (already normalised) and writes one PNG; the data behind it is
written as NetCDF by :mod:`sandslug.reproduce`. Axes follow the paper: Figs 8–10 on
t v_0/(ε_s H) = t̄/ε_s (paper-notes C7), Figs 12–16 on t̄ = t v_0/H, pressures as
p̄ = p ε_s/(ρ̄ρ_s v_0²), momenta as I_t/I_0.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import savefig  # noqa: E402

GEOM_COLOURS = {"G-I": "C0", "G-II": "C1", "G-III": "C2", "G-IV": "C3"}
ATT_STYLE = {"unattached": "-", "attached": "--"}


def _finish(fig, path):
    savefig(fig, path)
    plt.close(fig)


def fig6a(lumped: dict, coupled: dict, path: str | Path):
    """``lumped``: {name: (t_bar, eps)}; ``coupled``: {(name, attachment): (t_bar, eps)}."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    t_max = 4.0
    for name, (t, e) in lumped.items():
        t = np.append(t, t_max)
        e = np.append(e, e[-1])
        ax.plot(t, e, color=GEOM_COLOURS[name], lw=2.2, alpha=0.45, label=f"{name} lumped")
    for (name, att), (t, e) in coupled.items():
        ax.plot(t, e, ATT_STYLE[att], color=GEOM_COLOURS[name], lw=1.0,
                label=f"{name} coupled, {att}")
    ax.set_xlim(0, t_max)
    ax.set_ylim(0, 1.1)
    ax.set_xlabel(r"$\bar t = t v_0/H$")
    ax.set_ylabel(r"$\varepsilon_c/\varepsilon_D$")
    ax.set_title("Fig. 6a: core compression histories", fontsize=10)
    ax.legend(fontsize=7, ncol=2, loc="lower right")
    ax.grid(alpha=0.3)
    _finish(fig, path)


def fig6b(slices: dict, coupled: dict, path: str | Path):
    """``slices``: {H_bar: (sigma, eps)}; ``coupled``: {(H_bar, att): (sigma, eps)}."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    hs = sorted(slices)
    for k, hb in enumerate(hs):
        s, e = slices[hb]
        ax.plot(s, e, color=f"C{k}", label=rf"$\bar H$ = {hb:g}, lumped")
        for att, mk in (("unattached", "o"), ("attached", "s")):
            if (hb, att) in coupled:
                cs, ce = coupled[(hb, att)]
                ax.plot(cs, ce, mk, color=f"C{k}", mfc="none" if att == "attached" else f"C{k}",
                        ms=5, label=rf"$\bar H$ = {hb:g}, coupled {att}")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\bar\sigma_c$")
    ax.set_ylabel(r"$\varepsilon_c^{max}/\varepsilon_D$")
    ax.set_ylim(-0.02, 1.12)
    ax.set_title("Fig. 6b: maximum core compression", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    _finish(fig, path)


def _xlim(ax, t, cap):
    t = np.asarray(t, float)
    if len(t):
        ax.set_xlim(0, min(float(t[-1]), cap))


def block_pressures(panels: dict, path: str | Path, title: str, caps: dict | None = None):
    """Figs 8, 9: ``panels``: {label: (t_over_eps_s, p_f_bar, p_t_bar)} side by side."""
    n = max(1, len(panels))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 3.8), squeeze=False)
    from .reproduce import smooth

    for ax, (label, (t, pf, pt)) in zip(axes[0], panels.items()):
        ax.plot(t, pf, lw=0.4, color="C0", alpha=0.35)
        ax.plot(t, smooth(t, pf, 0.04), lw=1.0, color="C0",
                label=r"$\bar p_f$ (faint: as sampled)")
        ax.plot(t, pt, lw=0.9, color="C1", label=r"$\bar p_t$")
        ax.axvline(1.0, color="grey", lw=0.6, ls=":")
        if caps and label in caps:
            _xlim(ax, t, caps[label])
        ax.set_xlabel(r"$t v_0/(\varepsilon_s H)$")
        ax.set_ylabel(r"$\bar p$")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=11, y=1.02)
    _finish(fig, path)


def block_momentum(panels: dict, path: str | Path, caps: dict | None = None):
    """Fig. 10: ``panels``: {label: {attachment: (t_over_eps_s, I_over_I0)}}."""
    n = max(1, len(panels))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 3.8), squeeze=False)
    for ax, (label, curves) in zip(axes[0], panels.items()):
        for att, (t, I) in curves.items():
            ax.plot(t, I, ATT_STYLE[att], lw=1.0, label=att)
        if caps and label in caps and curves:
            _xlim(ax, max((c[0] for c in curves.values()), key=len), caps[label])
        ax.axhline(1.0, color="grey", lw=0.6, ls=":")
        ax.set_xlabel(r"$t v_0/(\varepsilon_s H)$")
        ax.set_ylabel(r"$I_t/I_0$")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 10: transmitted momentum, elastic block", fontsize=11, y=1.02)
    _finish(fig, path)


def fig11(curves: dict, path: str | Path):
    """``curves``: {(attachment, v0_over_c): (tau_bar, I_avg)}."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    marks = {0.08: "o", 0.04: "s"}
    for (att, vr), (tau, I) in sorted(curves.items()):
        o = np.argsort(tau)
        ax.plot(np.asarray(tau)[o], np.asarray(I)[o], ATT_STYLE[att], marker=marks.get(vr, "o"),
                mfc="none" if att == "attached" else None, ms=5,
                color="C0" if att == "unattached" else "C1",
                label=rf"{att}, $v_0/\sqrt{{E/\rho_m}}$ = {vr:g}")
    ax.set_xscale("log")
    ax.set_ylim(0, 2.4)
    ax.axhline(1.0, color="grey", lw=0.6, ls=":")
    ax.axhline(2.0, color="grey", lw=0.6, ls=":")
    ax.set_xlabel(r"$\bar\tau = \varepsilon_s H\sqrt{E/\rho_m}/(c_b v_0)$")
    ax.set_ylabel(r"$I_t^{avg}/I_0$")
    ax.set_title("Fig. 11: average transmitted momentum, elastic block", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    _finish(fig, path)


def _snapshot(ax, sn: dict, h_face: float, v0: float, eps_D: float, ylim: float):
    from matplotlib.collections import EllipseCollection, PolyCollection

    art = {}
    if "nodes" in sn:
        xy = sn["nodes"] * 1e3
        tri = np.asarray(sn["triangles"])
        polys = xy[tri]
        cy = polys[:, :, 1].mean(axis=1)
        face = cy > xy[:, 1].max() - 1.05 * h_face * 1e3
        epl = -np.nan_to_num(sn.get("eps_p_22", np.zeros(len(tri)))) / eps_D
        core = PolyCollection(polys[~face], array=epl[~face], cmap="Blues", clim=(0, 1.0),
                              edgecolors="none")
        ax.add_collection(core)
        ax.add_collection(PolyCollection(polys[face], facecolors="0.75", edgecolors="none",
                                         hatch="////"))
        art["core"] = core
    if len(sn.get("disc_x", [])):
        d = 2e3 * sn["disc_r"]
        ec = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=sn["disc_x"] * 1e3,
                               offset_transform=ax.transData, array=sn["disc_speed"] / v0,
                               cmap="YlOrRd", clim=(0, 1.0))
        ax.add_collection(ec)
        art["discs"] = ec
    ax.autoscale_view()
    ax.set_ylim(0, ylim)
    ax.set_aspect("equal")
    ax.set_title(rf"$\bar t$ = {sn['t_bar']:.2f}", fontsize=9)
    ax.set_xlabel(r"$x_1$ (mm)", fontsize=8)
    ax.tick_params(labelsize=7)
    return art


def plate_figure(name: str, t, pf, pt, snaps: list, path: str | Path, title: str,
                 h_face: float = 1e-3, v0: float = 400.0, eps_D: float = 0.8):
    """Figs 12, 14–16: (a) p̄_f and p̄_t against t̄; (b) snapshots ``snaps`` (dicts of arrays:
    ``t_bar``, ``disc_x``, ``disc_r``, ``disc_speed``, ``nodes``, ``triangles``, ``eps_p_22``)."""
    from .reproduce import smooth

    nf = len(snaps)
    fig = plt.figure(figsize=(11, 8.2))
    gs = fig.add_gridspec(2, max(nf, 1) + 1, height_ratios=[1.0, 1.5], hspace=0.32,
                          width_ratios=[1.0] * max(nf, 1) + [0.12])
    ax = fig.add_subplot(gs[0, :-1])
    ax.plot(t, pf, lw=0.4, color="C0", alpha=0.35)
    ax.plot(t, smooth(t, pf, 0.03), lw=1.0, color="C0", label=r"$\bar p_f$ (faint: as sampled)")
    ax.plot(t, pt, lw=0.9, color="C1", label=r"$\bar p_t$")
    act = np.nonzero(np.abs(np.asarray(pf)) + np.abs(np.asarray(pt)) > 0.02)[0]
    if len(act):
        ax.set_xlim(0, max(1.0, 1.25 * float(np.asarray(t)[act[-1]])))
    ax.set_xlabel(r"$\bar t = t v_0/H$")
    ax.set_ylabel(r"$\bar p$")
    ax.set_title(f"(a) {name}, unattached: front and transmitted pressures", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ylim = max([float(np.max(sn["disc_x"][:, 1] + sn["disc_r"])) * 1e3 for sn in snaps
                if len(sn.get("disc_x", []))] + [1.0])
    art = {}
    for k, sn in enumerate(snaps):
        a = fig.add_subplot(gs[1, k])
        art = _snapshot(a, sn, h_face, v0, eps_D, ylim) or art
        if k == 0:
            a.set_ylabel(r"$x_2$ (mm)", fontsize=8)
            a.set_title("(b) " + a.get_title(), fontsize=9)
    if art:
        sub = gs[1, -1].subgridspec(2, 1, hspace=0.35)
        if "discs" in art:
            fig.colorbar(art["discs"], cax=fig.add_subplot(sub[0])).set_label(
                r"disc speed / $v_0$", fontsize=8)
        if "core" in art:
            fig.colorbar(art["core"], cax=fig.add_subplot(sub[1])).set_label(
                r"core $-\varepsilon^p_{22}/\varepsilon_D$", fontsize=8)
    fig.suptitle(title, fontsize=11, y=0.97)
    _finish(fig, path)


def fig13(panels: dict, path: str | Path, extra: dict | None = None):
    """``panels``: {attachment: {name: (t_bar, I_over_I0)}}; ``extra``: {label: (t, I)} on (a)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0), sharey=True)
    for ax, att, lab in zip(axes, ("unattached", "attached"), ("(a)", "(b)")):
        for name, (t, I) in panels.get(att, {}).items():
            ax.plot(t, I, color=GEOM_COLOURS[name], lw=1.0, label=name)
        if att == "unattached":
            for label, (t, I) in (extra or {}).items():
                ax.plot(t, I, ":", color=GEOM_COLOURS["G-II"], lw=1.2, label=label)
        ax.axhline(1.0, color="grey", lw=0.6, ls=":")
        ax.set_xlabel(r"$\bar t = t v_0/H$")
        ax.set_title(f"{lab} {att}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel(r"$I_t/I_0$")
    fig.suptitle("Fig. 13: transmitted momentum, buffer plates G-I … G-IV", fontsize=11, y=1.02)
    _finish(fig, path)


def fig17(panels: dict, rigid: float | None, path: str | Path):
    """``panels``: {attachment: {H_bar: (sigma, I_avg)}}; ``rigid``: the rigid-target value."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0), sharey=True)
    for ax, att, lab in zip(axes, ("unattached", "attached"), ("(a)", "(b)")):
        for k, (hb, (s, I)) in enumerate(sorted(panels.get(att, {}).items())):
            o = np.argsort(s)
            ax.plot(np.asarray(s)[o], np.asarray(I)[o], "o-", color=f"C{k}", ms=4,
                    label=rf"$\bar H$ = {hb:g}")
        if rigid is not None:
            ax.axhline(rigid, color="k", lw=0.9, ls="--", label=f"rigid target ({rigid:.3f})")
        ax.axhline(2.0, color="grey", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\bar\sigma_c$")
        ax.set_title(f"{lab} {att}", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    axes[0].set_ylabel(r"$I_t^{avg}/I_0$")
    axes[0].set_ylim(0.8, 2.3)
    fig.suptitle(r"Fig. 17: $I_t^{avg}/I_0$ against core strength, $\psi$ = 0.7", fontsize=11, y=1.02)
    _finish(fig, path)
