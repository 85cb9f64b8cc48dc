"""The ``sandslug`` command.

Every error a user can cause prints one line ``error: …`` to stderr and exits 2; a simulation
that blows up exits 3 after keeping what it wrote; an interrupted run exits 130.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import click
import typer

try:  # typer >= 0.20 vendors its own click
    from typer._click import exceptions as _tce

    _CLICK_EXC = (click.exceptions.ClickException, _tce.ClickException)
    _ABORT = (click.exceptions.Abort, typer.Abort)
    _NO_ARGS = (getattr(_tce, "NoArgsIsHelpError", ()),)
except ImportError:  # pragma: no cover
    _CLICK_EXC = (click.exceptions.ClickException,)
    _ABORT = (click.exceptions.Abort,)
    _NO_ARGS = ()

from . import __version__
from . import params as P
from .driver import Interrupted
from .errors import BlowUpError, SandslugError, SpecError
from .io import prepare_output_dir
from .library import cores
from .lumped import solve
from .pipeline import build_spec, lumped_summary, map_marks, simulate_to
from .progress import time_bar
from .spec import PRESET_NAMES, load_spec_file
from .studies.regime_maps import write_map
from .seeds import check_seeds
from .sweep import load_sweep, run_sweep
from .design import load_design, run_design
from .design.compare import compare as compare_runs, table_lines

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    # plain (click) help: rich help prints a type (<bool>) beside every flag, --help included
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    help="Sand slugs striking foam-backed buffer plates (Liu, Wadley & Deshpande 2014). "
         "Results are 2D (plane strain): per metre of depth, per unit area of plate.",
)

def _version(value: bool):
    if value:
        typer.echo(f"sandslug {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")):
    """Sand slugs striking foam-backed buffer plates (Liu, Wadley & Deshpande 2014).

    Results are 2D (plane strain): per metre of depth.
    """


OutOpt = typer.Option(..., "--out", metavar="DIR", help="Output directory.")
OverwriteOpt = typer.Option(False, "--overwrite", help="Replace results already in --out.")
MARKED = ", or the first --mark's"


def _group_opt(flag: str, what: str, default: float, also: str = ""):
    """An optional group of the lumped model: None where not given (the default applies)."""
    return typer.Option(None, flag, metavar="X", help=f"{what} (default {default:g}{also}).")


# ---------------------------------------------------------------------------------------------
# lumped model
# ---------------------------------------------------------------------------------------------


@app.command(short_help="The lumped model (§2) of one plate: by its groups or --spec FILE.")
def lumped(
    spec_file: Optional[Path] = typer.Option(
        None, "--spec", metavar="FILE",
        help="A spec file (as for simulate: groups or dimensions, base, core_material) whose "
             "plate to solve; instead of the groups below."),
    sigma_bar: Optional[float] = typer.Option(None, "--sigma-bar", metavar="S",
                                              help="σ̄_c = σ_c ε_s/(ρ̄ ρ_s v_0²)."),
    H_bar: Optional[float] = typer.Option(None, "--H-bar", metavar="H", help="H̄ = H/c."),
    psi: Optional[float] = _group_opt("--psi", "ψ = ρ̄ ρ_s H/m_f", P.PSI),
    m_bar: Optional[float] = _group_opt("--m-bar", "m̄ = m_f/(ρ_c c)", P.M_BAR),
    rho_bar: Optional[float] = _group_opt("--rho-bar", "Slug relative density ρ̄", P.RHO_BAR),
    eps_D: Optional[float] = _group_opt("--eps-D", "Core densification strain ε_D", P.EPS_D),
    rho_max: Optional[float] = _group_opt("--rho-max", "Maximum packing ρ̄_max", P.RHO_MAX),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
):
    """Solve the lumped-parameter model (§2) for one buffer plate.

    Give the plate by its groups (--sigma-bar, --H-bar, ...) or as a spec file (--spec FILE), which
    also prints the answer in SI units: the stroke, the times in seconds, I_t in N s/m², the areal
    mass (per unit area of plate; 2D: per metre of depth).
    """
    groups = {"--sigma-bar": sigma_bar, "--H-bar": H_bar, "--psi": psi, "--m-bar": m_bar,
              "--rho-bar": rho_bar, "--eps-D": eps_D, "--rho-max": rho_max}
    if spec_file is not None:
        given = [k for k, v in groups.items() if v is not None]
        if given:
            raise SandslugError(f"give the plate by --spec FILE or by its groups, not both: drop "
                                f"{', '.join(given)} (the spec file fixes them)", "spec")
        d = lumped_summary(load_spec_file(spec_file), source=str(spec_file))
    else:
        if sigma_bar is None or H_bar is None:
            raise SandslugError("give --sigma-bar and --H-bar (the plate's groups), or --spec FILE",
                                "sigma_bar")
        r = solve(sigma_bar, H_bar, psi=_or(psi, P.PSI), m_bar=_or(m_bar, P.M_BAR),
                  rho_bar=_or(rho_bar, P.RHO_BAR), eps_D=_or(eps_D, P.EPS_D),
                  rho_max=_or(rho_max, P.RHO_MAX))
        d = r.to_dict()
    if as_json:
        typer.echo(json.dumps(d))
        return
    _print_lumped(d, dimensional=spec_file is not None)


def _or(v, default):
    return default if v is None else v


def _fmt(v, unit: str = "", scale: float = 1.0, digits: int = 4) -> str:
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    return f"{v * scale:.{digits}g}{' ' + unit if unit else ''}"


def _print_lumped(d: dict, dimensional: bool) -> None:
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


@app.command("map", short_help="Regime map of Fig. 5 (NetCDF + PNG), with --mark FILE plates.")
def map_(
    out: Path = OutOpt,
    mark: List[Path] = typer.Option(
        [], "--mark", metavar="FILE",
        help="A spec file whose plate is marked and labelled (its name) at its (σ̄_c, H̄); "
             "repeatable. The map's ψ, m̄, ρ̄, ε_D, ρ̄_max are then the first plate's unless "
             "given."),
    psi: Optional[float] = _group_opt("--psi", "ψ of the map", P.PSI, MARKED),
    m_bar: Optional[float] = _group_opt("--m-bar", "m̄ of the map", P.M_BAR, MARKED),
    rho_bar: Optional[float] = _group_opt("--rho-bar", "ρ̄ of the map", P.RHO_BAR, MARKED),
    eps_D: Optional[float] = _group_opt("--eps-D", "ε_D of the map", P.EPS_D, MARKED),
    rho_max: Optional[float] = _group_opt("--rho-max", "ρ̄_max of the map", P.RHO_MAX, MARKED),
    n: int = typer.Option(400, "--n", metavar="N", help="Grid points per axis, in [2, 5000]."),
    overwrite: bool = OverwriteOpt,
):
    """Regime map (Fig. 5): DIR/regime_map.nc and DIR/regime_map.png, with --mark plates."""
    if n < 2 or n > 5000:
        raise SandslugError(f"--n = {n} must lie in [2, 5000]", "n")
    mm = map_marks(mark, {"psi": psi, "m_bar": m_bar, "rho_bar": rho_bar, "eps_D": eps_D,
                          "rho_max": rho_max})
    for w in mm["warnings"]:
        _warn(w)
    marks = mm["marks"]
    out = prepare_output_dir(out, overwrite, kind="map")
    write_map(out, n=n, marks=[(m["name"], m["sigma_bar"], m["H_bar"]) for m in marks] or None,
              title=mm["title"], **mm["params"])
    for m in marks:
        typer.echo(f"marked {m['name']}: σ̄_c = {m['sigma_bar']:.4g}, H̄ = {m['H_bar']:.4g}, "
                   f"ψ = {m['psi']:.4g}, m̄ = {m['m_bar']:.4g}")
    typer.echo(f"wrote {out / 'regime_map.nc'} and {out / 'regime_map.png'}")


def _warn(msg: str) -> None:
    print(f"warning: {msg}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------
# simulations
# ---------------------------------------------------------------------------------------------


@app.command(short_help="Run a scenario (spec file or preset) into --out DIR.")
def simulate(
    spec_file: Optional[Path] = typer.Argument(None, metavar="SPEC.toml",
                                               help="Scenario spec (TOML), or give --preset."),
    out: Path = OutOpt,
    preset: Optional[str] = typer.Option(None, "--preset", metavar="NAME",
                                         help="A shipped scenario instead of SPEC.toml: "
                                              + ", ".join(PRESET_NAMES) + "."),
    attachment: Optional[str] = typer.Option(None, "--attachment", metavar="attached|unattached",
                                             help="The structure's attachment to the foundation."),
    t_end_bar: Optional[float] = typer.Option(None, "--t-end-bar", metavar="T",
                                              help="End time t̄ = t v_0/H (default: the "
                                                   "scenario's, long enough for I_t^avg)."),
    t_end: Optional[float] = typer.Option(None, "--t-end", metavar="SECONDS",
                                          help="End time in seconds (instead of --t-end-bar; "
                                               "the only one where there is no slug: "
                                               "run.load = impulse)."),
    cb_over_H: Optional[float] = typer.Option(None, "--cb-over-H", metavar="X",
                                              help="Block thickness c_b/H (block targets)."),
    frames: Optional[int] = typer.Option(None, "--frames", metavar="N",
                                         help="Number of snapshots (VTU + PNG)."),
    sets: List[str] = typer.Option([], "--set", metavar="SECTION.KEY=VALUE",
                                   help="Override one spec field (the value is TOML), e.g. "
                                        "target.core_strength=5e6; repeatable."),
    checkpoint_every: Optional[int] = typer.Option(None, "--checkpoint-every", metavar="STEPS",
                                                   help="Steps between checkpoints (for "
                                                        "sandslug resume)."),
    threads: Optional[int] = typer.Option(None, "--threads", metavar="N",
                                          help="Threads inside the run (run.threads; default: "
                                               "all cores). The answer does not depend on it."),
    overwrite: bool = OverwriteOpt,
):
    """Run a scenario: history.csv/.nc, summary.json and plots in --out."""
    if checkpoint_every is not None:
        sets = list(sets) + [f"run.checkpoint_every={checkpoint_every}"]
    if threads is not None:
        sets = list(sets) + [f"run.threads={threads}"]
    sp = build_spec(spec_file, preset, attachment, t_end_bar, cb_over_H, frames, sets, t_end)
    with time_bar(sp.name) as cb:
        s = simulate_to(out, sp, overwrite, progress=cb)
    typer.echo(console_line(s, core=sp.target.kind == "plate"))
    shown = set(sp.target.checks(sp.sand))  # already printed as Python warnings
    for w in s.get("warnings", []):
        if w not in shown:
            print(f"warning: {w}", file=sys.stderr)
    typer.echo(f"wrote {out}")


def console_line(s: dict, core: bool) -> str:
    """The line ``simulate`` prints: the regime (plates), the I_t ratios with I_t in N s/m²,
    ε_c (plates), the areal mass, completeness, counts (docs/outputs.md lists the keys)."""
    def num(k):
        v = s.get(k)
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    parts = [f"regime={s['regime']}"] if core and s.get("regime") else []
    for k in ("I_t_max", "I_t_avg", "I_t_final"):
        if s.get(f"{k}_over_I0") is not None:
            si = f" ({s[k]:.4g} N s/m^2)" if s.get(k) is not None else ""
            parts.append(f"{k}_over_I0={num(k + '_over_I0')}{si}")
    if core:
        parts.append(f"eps_c_max_over_eps_D={num('eps_c_max_over_eps_D')}")
    for k in ("w_max", "w_final"):  # beams
        if s.get(k) is not None:
            parts.append(f"{k}={num(k)} m")
    if s.get("areal_mass") is not None:
        parts.append(f"areal_mass={num('areal_mass')} kg/m^2")
    if "complete" in s:
        parts.append(f"complete={str(bool(s['complete'])).lower()}")
    parts += [f"{k}={num(k)}" for k in ("n_particles", "n_elements", "n_steps", "wall_time_s")
              if s.get(k) is not None]
    return " ".join(parts)


@app.command("export-lammps",
             short_help="LAMMPS input and data files for the same slug (rigid target).")
def export_lammps(
    spec_file: Optional[Path] = typer.Argument(None, metavar="SPEC.toml",
                                               help="Scenario spec (TOML) with a rigid target, "
                                                    "or give --preset."),
    out: Path = OutOpt,
    preset: Optional[str] = typer.Option(None, "--preset", metavar="NAME",
                                         help="A shipped scenario instead of SPEC.toml (one with "
                                              "a rigid target, e.g. rigid)."),
    overwrite: bool = OverwriteOpt,
):
    """Write a LAMMPS input and data file for the same slug (cross-check against LAMMPS)."""
    from .io import prepare_output_dir

    sp = build_spec(spec_file, preset)
    if sp.target.has_structure:  # LAMMPS gets the discs only: a target without a structure
        raise SpecError(f"export-lammps writes the rigid-target problem; [target].kind is "
                        f"{sp.target.kind!r}", "kind")
    from .scenarios.lammps_export import export_lammps as _export

    out = prepare_output_dir(out, overwrite, kind="export-lammps")
    files = _export(sp, out)
    typer.echo("wrote " + ", ".join(str(f) for f in (files or [out])))


@app.command(short_help="A parameter sweep on Dask (re-run to resume).")
def sweep(
    sweep_file: Path = typer.Argument(..., metavar="SWEEP.toml",
                                      help="The sweep: base, [grid] and/or [[points]], [run] "
                                           "(docs/howto/sweeps.md)."),
    out: Path = OutOpt,
    workers: int = typer.Option(2, "--workers", metavar="N",
                                help="Local worker processes (0: in this process)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Address of a running Dask scheduler."),
    seeds: Optional[int] = typer.Option(None, "--seeds", metavar="N",
                                        help="Packings per point (sand.seed + 0 … N-1; default: "
                                             "the file's seeds, else 1)."),
):
    """Run a parameter sweep on Dask: DIR/points/<key>/, DIR/results.nc (re-run to resume)."""
    if workers < 0:
        raise SandslugError(f"--workers {workers} must be >= 0", "workers")
    sw = load_sweep(sweep_file)
    if seeds is not None:
        sw = sw.with_seeds(check_seeds(seeds, "--seeds"))
    out.mkdir(parents=True, exist_ok=True)
    try:
        r = run_sweep(sw, out, workers=workers, scheduler=scheduler)
    except (KeyboardInterrupt, Interrupted):
        keys = set(k for ks in sw.keys() for k in ks)
        done = sum((out / "points" / k / "summary.json").exists() for k in keys)
        what = "points" if sw.seeds == 1 else f"runs ({len(sw.specs)} points × {sw.seeds} seeds)"
        raise CommandInterrupted(
            f"sweep interrupted: {done} of {len(keys)} {what} finished (kept in "
            f"{out / 'points'}); the same command goes on: sandslug sweep {sweep_file} --out "
            f"{out}" + (f" --seeds {seeds}" if seeds is not None else "")) from None
    what = (f"{r['points']} points" if sw.seeds == 1 else
            f"{r['points']} points × {sw.seeds} seeds = {r['runs']} runs")
    typer.echo(f"{what}: {r['skipped']} already done, {r['ran']} ran, "
               f"{r['failed']} failed")
    for k, e in r["failures"].items():
        typer.echo(f"  failed {k}: {e}  (see {out / 'failed' / (k + '.json')})")
    typer.echo(f"wrote {out / 'results.nc'}")
    if r["failed"]:
        sys.exit(1)


@app.command(short_help="Search plate designs for the best objective under constraints.")
def design(
    design_file: Path = typer.Argument(..., metavar="DESIGN.toml",
                                       help="The design: base, [variables], [objective], "
                                            "[constraints], [search] (docs/howto/design.md)."),
    out: Path = OutOpt,
    workers: int = typer.Option(2, "--workers", metavar="N",
                                help="Local worker processes (0: in this process)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Address of a running Dask scheduler."),
):
    """Search designs (Optuna; lumped screen; runs as sweep points): DIR/designs.csv, designs.nc,
    best.toml, report.html (re-run to resume)."""
    d = load_design(design_file)
    try:
        r = run_design(d, out, workers=workers, scheduler=scheduler)
    except (KeyboardInterrupt, Interrupted):
        raise CommandInterrupted(
            f"design search interrupted: the finished evaluations are kept in {out} "
            f"(designs.csv); the same command goes on: sandslug design {design_file} --out "
            f"{out}") from None
    typer.echo(f"{r['evaluated']} evaluations ({r['done']} done, {r['failed']} failed), "
               f"{r['screened']} screened out by the lumped model, {r['invalid']} invalid; "
               f"{r['ran']} coupled runs now, {r['reused']} reused")
    b = r["best"]
    if b is not None:
        vals = " ".join(f"{v.name}={b[v.name]:.5g}" if isinstance(b[v.name], float)
                        else f"{v.name}={b[v.name]}" for v in d.variables)
        objs = " ".join(f"{k}={b[k]:.5g}" for k in d.objectives)
        typer.echo(f"best: trial {b['trial']}: {vals} -> {objs} (regime {b.get('regime')})")
        typer.echo(f"wrote {out / 'designs.csv'}, {out / 'best.toml'}, {out / 'report.html'}")
    else:
        typer.echo(f"no feasible design finished; wrote {out / 'designs.csv'}, "
                   f"{out / 'report.html'}")
    for row in r["rows"]:
        if row["status"] == "failed":
            typer.echo(f"  trial {row['trial']} failed: {row['reason']}")


@app.command(short_help="Finished runs side by side: a table and overlaid histories.")
def compare(
    dirs: List[Path] = typer.Argument(..., metavar="DIR...",
                                      help="Run folders (or design folders: their best run)."),
    out: Path = OutOpt,
):
    """Compare runs: DIR/compare.csv (areal mass, I_t, p_t^max, stroke, regime) and
    DIR/compare.png (p_t, I_t, ε_c against t)."""
    from rich.console import Console
    from rich.table import Table

    rows, files = compare_runs(list(dirs), out)
    head, cells = table_lines(rows)
    t = Table(title="runs compared (per unit area of face; 2D, per metre of depth)")
    for h in head:
        t.add_column(h, justify="left" if h in ("run", "regime") else "right")
    for c in cells:
        t.add_row(*c)
    Console().print(t)
    typer.echo("wrote " + ", ".join(str(f) for f in files))


@app.command(short_help="Recompute the paper's figures and report.html.")
def reproduce(
    figs: Optional[List[str]] = typer.Argument(None, metavar="FIG",
                                               help="Figures, e.g. 5a 6a 11 17, or all "
                                                    "(default: all)."),
    out: Path = OutOpt,
    quick: bool = typer.Option(False, "--quick",
                               help="A reduced set: fewer points, a narrower slug."),
    workers: int = typer.Option(2, "--workers", metavar="N",
                                help="Local Dask workers for the coupled runs (0: in this "
                                     "process)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Address of a running Dask scheduler."),
    seeds: Optional[int] = typer.Option(None, "--seeds", metavar="N",
                                        help="Packings per point of the figures with seed "
                                             "spreads (11, 13, 17; default 3, --quick 1)."),
):
    """Recompute the paper's figures into DIR (PNG + NetCDF) and DIR/report.html."""
    from .studies import reproduce as _reproduce

    if workers < 0:
        raise SandslugError(f"--workers {workers} must be >= 0", "workers")
    if seeds is not None:
        check_seeds(seeds, "--seeds")
    out.mkdir(parents=True, exist_ok=True)
    files = _reproduce(list(figs or ["all"]), out, quick=quick, workers=workers,
                       scheduler=scheduler, seeds=seeds)
    typer.echo(f"wrote {len(files)} files; open {out / 'report.html'}")


@app.command(short_help="Continue an interrupted run from its checkpoint.")
def resume(run_dir: Path = typer.Argument(..., metavar="DIR",
                                           help="A run folder with checkpoints.")):
    """Continue an interrupted run from DIR/checkpoints/ to the same result."""
    from .driver import CHECKPOINT, resume_state
    from .spec import spec_from_dict

    ck = run_dir / "checkpoints" / CHECKPOINT
    spec_path = run_dir / "spec.json"
    if not spec_path.exists():
        raise SandslugError(f"{str(run_dir)!r} is not a sandslug run folder (no spec.json)", "DIR")
    if not ck.exists():
        raise SandslugError(f"{str(run_dir)!r} has no checkpoint ({ck}); run simulate with "
                            "--checkpoint-every STEPS to make one", "DIR")
    sp = spec_from_dict(json.loads(spec_path.read_text()), source=str(spec_path))
    state, history, meta = resume_state(ck)
    with time_bar(sp.name) as cb:
        s = simulate_to(run_dir, sp, progress=cb,
                        resume={"state": state, "history": history, "meta": meta})
    typer.echo(f"resumed from step {meta['n_steps']}; I_t_avg_over_I0={s['I_t_avg_over_I0']:.4g}")
    typer.echo(f"wrote {run_dir}")


@app.command(short_help="The core-materials library with sources.")
def materials(as_json: bool = typer.Option(False, "--json", help="Print a JSON list.")):
    """The core-materials library (docs/materials.md): ρ_c, σ_c, E_c, ε_D and each value's source.

    Use one in a spec as ``target.core_material = "NAME"`` (any of its values may be overridden).
    """
    rows = cores.as_json_list()
    if as_json:
        typer.echo(json.dumps(rows, indent=1))
        return
    from rich.console import Console
    from rich.table import Table

    t = Table(title="core materials (quasi-static data; SI)")
    for c in ("name", "family", "ρ_c kg/m³", "σ_c MPa", "E_c MPa", "ε_D"):
        t.add_column(c, justify="left" if c in ("name", "family") else "right")
    for r in rows:
        t.add_row(r["name"], r.get("family", ""), f"{r['density']:g}", f"{r['strength'] / 1e6:.3g}",
                  f"{r['modulus'] / 1e6:.4g}", f"{r['eps_D']:.2f}")
    Console().print(t)


@app.command(short_help="The built-in tour: regime maps, Fig. 6 and coupled runs.")
def demo(
    out: Path = typer.Option(Path("out/demo"), "--out", metavar="DIR",
                             help="Output directory."),
    overwrite: bool = OverwriteOpt,
    quick: bool = typer.Option(False, "--quick", help="Fewer map points."),
):
    """The built-in default case: regime maps (Figs 5a, 5b), Fig. 6 and the coupled runs."""
    from .demo import run_demo
    from .io import prepare_output_dir

    out = prepare_output_dir(out, overwrite, kind="demo")
    files = run_demo(out, quick=quick)
    typer.echo(f"wrote {len(files)} files to {out}:")
    for f in files:
        typer.echo(f"  {f}")


class CommandInterrupted(Exception):
    """A command other than simulate stopped by Ctrl-C/SIGTERM: its one-line message, exit 130."""

    exit_code = 130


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


def _sigterm_as_interrupt(signum, frame):
    raise KeyboardInterrupt


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


def main(argv: Optional[list] = None) -> None:
    """Console entry point: one-line errors, exit codes 2 (bad input) and 3 (blow-up)."""
    import signal
    import warnings

    warnings.showwarning = _one_line_warning

    # outside the time loop (which checkpoints first) SIGTERM ends the command like Ctrl-C
    signal.signal(signal.SIGTERM, _sigterm_as_interrupt)
    try:
        rv = app(args=argv, prog_name="sandslug", standalone_mode=False)
    except SandslugError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(e.exit_code)
    except BlowUpError as e:
        print(f"error: simulation blew up: {e}", file=sys.stderr)
        sys.exit(e.exit_code)
    except _CLICK_EXC as e:
        if _NO_ARGS and _NO_ARGS[0] and isinstance(e, _NO_ARGS):
            print(e.format_message())
            sys.exit(0)
        msg = " ".join(e.format_message().split())
        print(f"error: {msg}", file=sys.stderr)
        sys.exit(2)
    except CommandInterrupted as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(e.exit_code)
    except Interrupted as e:
        print(f"error: {interrupted_message(e)}", file=sys.stderr)
        sys.exit(e.exit_code)
    except (*_ABORT, KeyboardInterrupt):
        print("error: interrupted", file=sys.stderr)
        sys.exit(130)
    if rv == 130:  # typer turns a KeyboardInterrupt (or our SIGTERM) into Exit(130)
        print("error: interrupted", file=sys.stderr)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
