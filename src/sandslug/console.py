"""What the ``sandslug`` command prints for people (the layouts are not contracts; the keys
are docs/outputs.md's): the lumped model's tables, ``simulate``'s one line, an interruption's
line. Light: imported at the CLI's start."""

from __future__ import annotations

from .errors import Interrupted


def _fmt(v, unit: str = "", scale: float = 1.0, digits: int = 4) -> str:
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    return f"{v * scale:.{digits}g}{' ' + unit if unit else ''}"


def print_lumped(d: dict, dimensional: bool) -> None:
    """The lumped answer as tables for people (the layout is not a contract)."""
    from rich.console import Console
    from rich.table import Table

    con = Console()
    title = (f"lumped model (§2): {d['name']}" if dimensional else
             f"lumped model (§2): σ̄_c = {d['sigma_bar']:g}, H̄ = {d['H_bar']:g}, "
             f"ψ = {d['psi']:g}")
    if dimensional:
        p = Table(title=f"{title}: the plate (per unit area; 2D, per metre of depth)")
        p.add_column("quantity")
        p.add_column("value", justify="right")
        mat = f" ({d['core_material']})" if d.get("core_material") else ""
        for label, v in (
            ("face sheet h, m_f", f"{_fmt(d['face_thickness'], 'mm', 1e3)}, "
                                  f"{_fmt(d['face_mass'], 'kg/m²')}"),
            (f"core c, ρ_c{mat}", f"{_fmt(d['core_thickness'], 'mm', 1e3)}, "
                                  f"{_fmt(d['core_density'], 'kg/m³')}"),
            ("core σ_c, E_c", f"{_fmt(d['core_strength'], 'MPa', 1e-6)}, "
                              f"{_fmt(d['core_modulus'], 'GPa', 1e-9)}"),
            ("slug H, v_0", f"{_fmt(d['slug_height'], 'mm', 1e3)}, {_fmt(d['velocity'], 'm/s')}"),
            ("areal mass m_f + ρ_c c", _fmt(d["areal_mass"], "kg/m²")),
            ("I_0 = ρ̄ ρ_s H v_0", _fmt(d["I0"], "N s/m²")),
        ):
            p.add_row(label, v)
        con.print(p)
    t = Table(title=title if not dimensional else "groups and answer")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    if dimensional:
        t.add_column("SI", justify="right")
    rows = [("σ̄_c", d["sigma_bar"], None), ("H̄", d["H_bar"], None), ("ψ", d["psi"], None),
            ("m̄", d["m_bar"], None), ("regime", d["regime"], None),
            ("ε_c^max/ε_D", d["eps_c_max_over_eps_D"],
             "stroke " + _fmt(d.get("stroke_max"), "m")),
            ("t̄ end of core compression", d["t_bar_end"], _fmt(d.get("t_end"), "s")),
            ("t̄ core densified", d["t_bar_core_densified"], _fmt(d.get("t_core_densified"), "s")),
            ("t̄ sand densified", d["t_bar_sand_densified"], _fmt(d.get("t_sand_densified"), "s")),
            ("v̄ at sand densification", d["v_bar_sand_densified"], None),
            ("I_t/I_0", d["I_t_over_I0"], _fmt(d.get("I_t"), "N s/m²"))]
    for label, v, si in rows:
        cells = [label, _fmt(v, digits=6)]
        if dimensional:
            cells.append(si or "")
        t.add_row(*cells)
    con.print(t)


def console_line(s: dict, core: bool) -> str:
    """The line ``simulate`` prints: the regime (plates), the I_t ratios with I_t in N s/m²,
    ε_c (plates), the areal mass, completeness, counts (docs/outputs.md lists the keys)."""
    def num(k):
        v = s.get(k)
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    ev = s.get("regime_events") or {}
    decided = s.get("complete") or ev.get("t_bar_core_densified") is not None
    # no regime for a run cut before its regime was decided (the crush neither ended nor densified)
    parts = [f"regime={s['regime']}"] if core and s.get("regime") and decided else []
    for k in ("I_t_max", "I_t_avg", "I_t_final"):
        if s.get(f"{k}_over_I0") is not None:
            si = f" ({s[k]:.4g} N s/m^2)" if s.get(k) is not None else ""
            parts.append(f"{k}_over_I0={num(k + '_over_I0')}{si}")
    if core:
        parts.append(f"eps_c_max_over_eps_D={num('eps_c_max_over_eps_D')}")
    for k in ("w_max", "w_final"):  # beams
        if s.get(k) is not None:
            parts.append(f"{k}={num(k)} m")
    if s.get("I_t_final_per_depth") is not None:  # beams: the support impulse per metre
        parts.append(f"I_t_final_per_depth={num('I_t_final_per_depth')} N s/m")
    if s.get("areal_mass") is not None:
        parts.append(f"areal_mass={num('areal_mass')} kg/m^2")
    if "complete" in s:
        parts.append(f"complete={str(bool(s['complete'])).lower()}")
    if s.get("stopped_early"):  # ended when nothing more could change its answer
        parts.append("stopped_early=true")
    parts += [f"{k}={num(k)}" for k in ("n_particles", "n_elements", "n_steps", "wall_time_s")
              if s.get(k) is not None]
    return " ".join(parts)


def interrupted_message(e: Interrupted) -> str:
    """One line: where the run stopped, what was kept and the command that goes on."""
    d = e.run_dir
    if d is None:
        return str(e)
    if e.path is not None:
        return f"{e}; checkpoint in {e.path}; continue with: sandslug resume {d}"
    return (f"{e}; the partial history is in {d} (summary.json says status = interrupted); "
            f"there is no checkpoint to resume from: run again with --overwrite, and with "
            f"--checkpoint-every STEPS to be able to resume")
