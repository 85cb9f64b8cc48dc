"""Figs 8–11: the sand slug against the elastic steel block of §3.3.

Figs 8, 9: p̄_f and p̄_t of c_b/H = 0.4 and 50, unattached (8) and attached (9); Fig. 10: their
I_t/I_0; Fig. 11: I_t^avg/I_0 against τ̄ = ε_s H √(E/ρ_m)/(c_b v_0) (Eq. 3.17). Time axis:
t v_0/(ε_s H) = t̄/ε_s (docs/paper-notes.md C7).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..diagnostics import first_time, last_time, smooth
from .facts import (NO_VALUE, bars_note, curves_dataset, fmt, over_points, row, safe,
                    seeds_caption)
from .figure import Context, Figure, Made
from .paper import paper_value
from .points import ATTACHMENTS, C_BAR, EPS_S, Config, block, cb_over_H
from .style import (ATT_STYLE, RUN_SPAN, RUN_SPAN_FIG, STOPPED_FIG, STOPPED_NOTE, finish,
                    mark_stopped, note_below, plt, xlim_to)

BLOCKS = (0.4, 50.0)  # c_b/H of Figs 8–10: the rigid-body and the impulsive limit


def _block_points(cfg: Config):
    return [block(cfg, cb, a) for cb in BLOCKS for a in ATTACHMENTS]


def block_history(ctx: Context, cb: float, att: str) -> dict | None:
    """The history of the c_b/H = ``cb`` block run, with ``t_eps`` = t v_0/(ε_s H)."""
    h = ctx.runs.history(block(ctx.cfg, cb, att))
    if h is None:
        return None
    h["t_eps"] = h["t_bar"] / EPS_S
    return h


def mean_p_f_bar(h: dict, lo: float, hi: float) -> float:
    """The mean of p̄_f over lo < t v_0/(ε_s H) < hi from the impulse the discs gave up, not from
    the instantaneous samples of p_f: a long run's ~2 000 samples put only a few in the loading
    window (7 for c_b/H = 50), too few for a fluctuating contact force (±0.33 each).

    With I_0 = ρ̄ρ_s H v_0 and t' = t v_0/(ε_s H), p̄ = p ε_s/(ρ̄ρ_s v_0²) = d(I_f/I_0)/dt', and the
    face's impulse I_f = P_d(0) − P_d(t) − S(t) (the discs' momentum P_d, the side walls' S,
    momentum balance; P_d(0) = I_0 W for the uniform slug of these runs)."""
    P = np.asarray(h["momentum_discs"], dtype=float)
    S = np.asarray(h["impulse_side_walls"], dtype=float)
    I = (P[0] - P - S) / P[0]
    t = np.asarray(h["t_eps"], dtype=float)
    return float((np.interp(hi, t, I) - np.interp(lo, t, I)) / (hi - lo))


class BlockPressures(Figure):
    """Fig. 8 (unattached) or 9 (attached): p̄_f, p̄_t against t v_0/(ε_s H)."""

    wide = True

    def __init__(self, name: str, attachment: str):
        self.name, self.att = name, attachment
        self.title = f"Fig. {name}: block pressures, {attachment}"

    def points(self, cfg: Config):
        return _block_points(cfg)

    def draw(self, path: Path, panels: dict, title: str, caps: dict | None = None):
        """``panels``: {label: (t_over_eps_s, p_f_bar, p_t_bar)} side by side."""
        n = max(1, len(panels))
        fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 3.8), squeeze=False)
        for ax, (label, (t, pf, pt)) in zip(axes[0], panels.items()):
            ax.plot(t, pf, lw=0.4, color="C0", alpha=0.35)
            ax.plot(t, smooth(t, pf, 0.04), lw=1.0, color="C0",
                    label=r"$\bar p_f$ (faint: as sampled)")
            ax.plot(t, pt, lw=0.9, color="C1", label=r"$\bar p_t$")
            ax.axvline(1.0, color="grey", lw=0.6, ls=":")
            if caps and label in caps:
                xlim_to(ax, t, caps[label])
            ax.set_xlabel(r"$t v_0/(\varepsilon_s H)$")
            ax.set_ylabel(r"$\bar p$")
            ax.set_title(label, fontsize=10)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle(title, fontsize=11, y=1.02)
        finish(fig, path)

    def compute(self, ctx: Context) -> Made:
        att = self.att
        panels, curves, rows = {}, {}, []
        for cb, lab in zip(BLOCKS, ("(a)", "(b)")):
            h = block_history(ctx, cb, att)
            if h is None:
                continue
            panels[f"{lab} c_b/H = {cb:g}, {att}"] = (h["t_eps"], h["p_f_bar"], h["p_t_bar"])
            curves[f"cb{safe(f'{cb:g}')}"] = {"x": ("t_over_eps_s", h["t_eps"]),
                                              "p_f_bar": h["p_f_bar"], "p_t_bar": h["p_t_bar"]}
            t = h["t_eps"]
            curves[f"cb{safe(f'{cb:g}')}"]["p_f_bar_smoothed"] = smooth(t, h["p_f_bar"])
            rows.append(row(f"c_b/H = {cb:g}: mean p̄_f over 0.15 < t v_0/(ε_s H) < 0.85",
                            paper_value("block.p_f_bar"), fmt(mean_p_f_bar(h, 0.15, 0.85)),
                            tol=0.15, note="from the discs' impulse over the window"))
            load_end = last_time(t, smooth(t, h["p_f_bar"]) > 0.3)
            rows.append(row(f"c_b/H = {cb:g}: end of the sand loading at t v_0/(ε_s H)",
                            paper_value("block.t_load_end"), fmt(load_end), tol=0.15,
                            note="last time the smoothed p̄_f exceeds 0.3"))
            if cb == 50.0:
                arr = first_time(t, h["p_t_bar"] > 0.05)
                rows.append(row("c_b/H = 50: elastic wave reaches the rear at t v_0/(ε_s H)",
                                paper_value("block.t_wave_arrival"), fmt(arr), tol=0.1,
                                note="first time p̄_t > 0.05 (plane strain)"))
                rows.append(row("c_b/H = 50: peak p̄_t (the pulse doubles on reflection off the "
                                "foundation)", NO_VALUE, fmt(float(np.max(h["p_t_bar"]))),
                                tol=None))
                if att == "attached":
                    late = t > (arr or 0) + 2
                    tens = first_time(t, late & (smooth(t, h["p_t_bar"]) < -0.5))
                    rows.append(row("c_b/H = 50: the tensile return reaches the rear (p_t < 0) "
                                    "at t v_0/(ε_s H)", paper_value("block.t_tensile_return"),
                                    fmt(tens), tol=0.1,
                                    note="first time the smoothed p̄_t < −0.5 after the "
                                    "compressive pulse; unattached, the block lifts off then"))
        plot = {"panels": panels,
                "title": f"Fig. {self.name}: sand against a steel block, {att}, "
                         r"$v_0/\sqrt{E/\rho_m}$ = 0.08",
                "caps": {k: (3.0 if "0.4" in k else 30.0) for k in panels}}
        caption = (f"p̄_f and p̄_t against t v_0/(ε_s H) (paper-notes C7) for the {att} steel "
                   f"block, c_b/H = 0.4 (a) and 50 (b), v_0 = 400 m/s, W = "
                   f"{ctx.cfg.width * 1e3:g} mm; drawn to 3 and 30 (the whole records are in the "
                   "NetCDF).")
        return Made(plot, curves_dataset(curves, {"attachment": att}), rows, caption)


class BlockMomentum(Figure):
    """Fig. 10: I_t/I_0 of the four block runs of Figs 8, 9."""

    name, title, wide = "10", "Fig. 10: block transmitted momentum", True

    def points(self, cfg: Config):
        return _block_points(cfg)

    def draw(self, path: Path, panels: dict, caps: dict | None = None,
             stopped: dict | None = None):
        """``panels``: {label: {attachment: (t_over_eps_s, I_over_I0)}}; ``caps``: {label: the
        end of the x axis}; ``stopped``: {label: [attachment, …]} of the runs that stopped early
        (a dot at the end of their curve)."""
        n = max(1, len(panels))
        fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 3.8), squeeze=False)
        stopped = stopped or {}
        notes, handles = [], {}
        for ax, (label, curves) in zip(axes[0], panels.items()):
            for att, (t, I) in curves.items():
                line, = ax.plot(t, I, ATT_STYLE[att], lw=1.0, label=att)
                handles[att] = line
                if att in stopped.get(label, ()):
                    mark_stopped(ax, t, I, line.get_color())
            if caps and label in caps and curves:
                longest = max((c[0] for c in curves.values()), key=len)
                xlim_to(ax, longest, caps[label])
                if len(longest) and longest[-1] > caps[label]:
                    notes.append(f"{label.split(' ')[0]} drawn to {caps[label]:g} of "
                                 f"{longest[-1]:.3g}")
            ax.axhline(1.0, color="grey", lw=0.6, ls=":")
            ax.set_xlabel(r"$t v_0/(\varepsilon_s H)$")
            ax.set_ylabel(r"$I_t/I_0$")
            ax.set_title(label, fontsize=10)
            ax.grid(alpha=0.3)
        # one legend beside the panels: the oscillations of the attached runs fill the plots
        fig.legend(handles=list(handles.values()), loc="upper left", bbox_to_anchor=(0.91, 0.88),
                   fontsize=8, frameon=False)
        fig.subplots_adjust(right=0.9)
        note = RUN_SPAN_FIG + (" " + STOPPED_FIG if any(stopped.values()) else "")
        if notes:
            note += " " + "; ".join(notes) + " (the whole records are in fig10.nc)."
        note_below(fig, note)
        fig.suptitle("Fig. 10: transmitted momentum, elastic block", fontsize=11, y=1.02)
        finish(fig, path)

    def compute(self, ctx: Context) -> Made:
        panels, curves, rows = {}, {}, []
        paper = {(0.4, "unattached"): paper_value("block.cb04_I_t_avg"),
                 (0.4, "attached"): paper_value("block.cb04_I_t_avg"),
                 (50.0, "unattached"): paper_value("block.cb50_unattached_I_t_avg"),
                 (50.0, "attached"): paper_value("block.cb50_attached_I_t_avg")}
        stopped: dict[str, list] = {}
        for cb, lab in zip(BLOCKS, ("(a)", "(b)")):
            pc = {}
            for a in ATTACHMENTS:
                h = block_history(ctx, cb, a)
                sm = ctx.runs.summary(block(ctx.cfg, cb, a))
                if h is None:
                    continue
                pc[a] = (h["t_eps"], h["I_t_over_I0"])
                if sm.get("stopped_early"):
                    stopped.setdefault(f"{lab} c_b/H = {cb:g}", []).append(a)
                curves[f"cb{safe(f'{cb:g}')}_{a}"] = {"x": ("t_over_eps_s", h["t_eps"]),
                                                      "I_t_over_I0": h["I_t_over_I0"]}
                rows.append(row(f"c_b/H = {cb:g}, {a}: I_t^avg/I_0", paper[(cb, a)],
                                fmt(sm["I_t_avg_over_I0"]), tol=0.1))
                if cb == 50.0:
                    rows.append(row(f"c_b/H = 50, {a}: I_t^max/I_0",
                                    paper_value("block.cb50_I_t_max"),
                                    fmt(sm["I_t_max_over_I0"]), tol=0.1))
                    if a == "attached":
                        t = h["t_eps"]
                        late = t > 20
                        if late.any():
                            rows.append(row("c_b/H = 50, attached: range of the I_t/I_0 "
                                            "oscillation (t v_0/(ε_s H) > 20)",
                                            paper_value("block.cb50_attached_oscillation"),
                                            f"{h['I_t_over_I0'][late].min():.2f} to "
                                            f"{h['I_t_over_I0'][late].max():.2f}", tol=None))
            panels[f"{lab} c_b/H = {cb:g}"] = pc
        plot = {"panels": panels, "caps": {k: (3.0 if "0.4" in k else 60.0) for k in panels},
                "stopped": stopped}
        ends = "; ".join(f"{k.split(' ')[0]} {a} to {c[0][-1]:.3g}"
                         + (" (stopped early)" if a in stopped.get(k, ()) else "")
                         for k, pc in panels.items() for a, c in pc.items() if len(c[0]))
        caption = ("I_t/I_0 against t v_0/(ε_s H) for the steel block, attached (dashed) and "
                   f"unattached, c_b/H = 0.4 (a) and 50 (b); W = {ctx.cfg.width * 1e3:g} mm; "
                   "drawn to 3 and 60 (the whole records are in the NetCDF). "
                   f"{RUN_SPAN} The runs end at t v_0/(ε_s H): {ends}."
                   + (f" {STOPPED_NOTE}" if stopped else ""))
        return Made(plot, curves_dataset(curves), rows, caption)


class BlockTau(Figure):
    """Fig. 11: I_t^avg/I_0 against τ̄, v_0 = 400 and 200 m/s, both attachments; each point on
    ``cfg.seeds`` packings, with their spread as error bars."""

    name, title, seeded = "11", "Fig. 11: I_t^avg/I_0 against τ̄", True

    def points(self, cfg: Config):
        return [block(cfg, cb_over_H(t, v), a, v) for t in cfg.tau for v in cfg.v0s
                for a in ATTACHMENTS]

    def draw(self, path: Path, curves: dict, bars: str = ""):
        """``curves``: {(attachment, v0_over_c): (tau_bar, I_avg[, low, high])}: the mean over
        the packings and its error bar; ``bars``: what the bars are (for the note)."""
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        marks = {0.08: "o", 0.04: "s"}
        for (att, vr), c in sorted(curves.items()):
            tau, I = np.asarray(c[0]), np.asarray(c[1])
            o = np.argsort(tau)
            kw = dict(marker=marks.get(vr, "o"), mfc="none" if att == "attached" else None,
                      ms=5, color="C0" if att == "unattached" else "C1",
                      label=rf"{att}, $v_0/\sqrt{{E/\rho_m}}$ = {vr:g}")
            if len(c) > 2:
                err = np.array([I - np.asarray(c[2]), np.asarray(c[3]) - I])[:, o]
                ax.errorbar(tau[o], I[o], yerr=err, ls=ATT_STYLE[att], capsize=2.5, lw=1.0,
                            elinewidth=0.8, **kw)
            else:
                ax.plot(tau[o], I[o], ATT_STYLE[att], **kw)
        ax.set_xscale("log")
        ax.set_ylim(0, 2.4)
        ax.axhline(1.0, color="grey", lw=0.6, ls=":")
        ax.axhline(2.0, color="grey", lw=0.6, ls=":")
        ax.set_xlabel(r"$\bar\tau = \varepsilon_s H\sqrt{E/\rho_m}/(c_b v_0)$")
        ax.set_ylabel(r"$I_t^{avg}/I_0$")
        ax.set_title("Fig. 11: average transmitted momentum, elastic block", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        if bars:
            note_below(fig, bars, width=90)
        finish(fig, path)

    def compute(self, ctx: Context) -> Made:
        cfg = ctx.cfg
        n = self.n_seeds(cfg)
        curves, plot, rows = {}, {}, []
        for v0 in cfg.v0s:
            vr = round(v0 / C_BAR, 2)
            for a in ATTACHMENTS:
                tt, sp = ctx.runs.spreads_along(
                    cfg.tau, lambda tau: block(cfg, cb_over_H(tau, v0), a, v0),
                    "I_t_avg_over_I0", n)
                if not tt:
                    continue
                tt = np.array(tt)
                II = np.array([s.mean for s in sp])
                plot[(a, vr)] = (tt, II, np.array([s.lo for s in sp]),
                                 np.array([s.hi for s in sp]))
                # per packing j (a row: the packings' values of each τ̄), for the rows' spreads
                per = np.array([ctx.runs.values(block(cfg, cb_over_H(t, v0), a, v0), n,
                                                "I_t_avg_over_I0") for t in tt])
                curves[f"{a}_v{int(v0)}"] = {"x": ("tau_bar", tt), "I_t_avg_over_I0": II,
                                             "I_t_avg_over_I0_sd": [s.sd for s in sp],
                                             "n_ok": [s.n for s in sp],
                                             "cb_over_H": cb_over_H(tt, v0)}
                lab = f"{a}, v_0 = {v0:g} m/s (v_0/√(E/ρ_m) = {vr:g})"
                if a == "unattached":
                    for mask, what, key in ((tt >= 10, "τ̄ ≥ 10", "block.tau_rigid_limit"),
                                            (tt < 1, "τ̄ < 1", "block.tau_impulsive_limit")):
                        if mask.any():
                            s = over_points(per[mask])
                            rows.append(row(f"{lab}: I_t^avg/I_0 for {what} (mean)",
                                            paper_value(key), fmt(float(II[mask].mean())),
                                            tol=0.1, spread=s))
                else:
                    rows.append(row(f"{lab}: I_t^avg/I_0 over all τ̄ (mean; range)",
                                    paper_value("block.tau_attached"), fmt(float(II.mean())),
                                    tol=0.1, note=f"range {II.min():.2f}–{II.max():.2f}",
                                    spread=over_points(per)))
        bars = bars_note(n)
        caption = ("I_t^avg/I_0 against τ̄ = ε_s H √(E/ρ_m)/(c_b v_0) for the steel block, "
                   "attached and unattached, v_0 = 400 m/s (v_0/√(E/ρ_m) = 0.08, paper-notes C6) "
                   f"and 200 m/s (0.04); τ̄ = {', '.join(f'{t:g}' for t in cfg.tau)}; W = "
                   f"{cfg.width * 1e3:g} mm; {seeds_caption(n)}")
        return Made({"curves": plot, "bars": bars}, curves_dataset(curves), rows, caption)
