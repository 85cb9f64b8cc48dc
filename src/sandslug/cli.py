"""The ``sandslug`` command.

Every error a user can cause prints one line ``error: …`` to stderr and exits 2; a simulation
that blows up exits 3 after keeping what it wrote; an interrupted run exits 130.
"""

from __future__ import annotations

import signal as _signal

# a script's background job starts with SIGINT ignored: honour it from here on (main() installs
# the handlers of both SIGINT and SIGTERM before any heavy import)
if _signal.getsignal(_signal.SIGINT) == _signal.SIG_IGN:
    _signal.signal(_signal.SIGINT, _signal.default_int_handler)

import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import List, Optional  # noqa: E402

import click  # noqa: E402
import typer  # noqa: E402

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
from .errors import BlowUpError, Interrupted, SandslugError, SpecError, Terminated
from .presets import PRESET_NAMES
from .console import print_lumped, console_line, interrupted_message
from .progress import time_bar

# Everything heavy (numba kernels, scipy, matplotlib, xarray, dask, optuna, and the spec, which
# imports the target kinds) is imported inside the command that uses it: --help, --version and
# an error in the arguments answer at once (tests/test_cli_startup.py checks the module list).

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
    from .pipeline import lumped_summary
    from .spec import load_spec_file

    groups = {"--sigma-bar": sigma_bar, "--H-bar": H_bar, "--psi": psi, "--m-bar": m_bar,
              "--rho-bar": rho_bar, "--eps-D": eps_D, "--rho-max": rho_max}
    if spec_file is not None:
        given = [k for k, v in groups.items() if v is not None]
        if given:
            raise SandslugError(f"give the plate by --spec FILE or by its groups, not both: drop "
                                f"{', '.join(given)} (the spec file fixes them)", "spec")
        sp = load_spec_file(spec_file)
        from .plausible import unit_slips

        for w in unit_slips(sp):  # the same lines as simulate's
            _warn(w)
        d = lumped_summary(sp, source=str(spec_file))
    else:
        from .lumped import solve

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
    print_lumped(d, dimensional=spec_file is not None)


def _or(v, default):
    return default if v is None else v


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
    from .io import prepare_output_dir
    from .pipeline import map_marks
    from .studies.regime_maps import write_map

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
    force: bool = typer.Option(False, "--force",
                               help="Run even beyond the plausibility limits (run.max_particles, "
                                    "run.max_elements, memory, days)."),
):
    """Run a scenario: history.csv/.nc, summary.json and plots in --out."""
    from .pipeline import build_spec, simulate_to

    if checkpoint_every is not None:
        sets = list(sets) + [f"run.checkpoint_every={checkpoint_every}"]
    if threads is not None:
        sets = list(sets) + [f"run.threads={threads}"]
    sp = build_spec(spec_file, preset, attachment, t_end_bar, cb_over_H, frames, sets, t_end)
    estimate: list = []  # printed as the work starts (an input error found first: not at all)
    with time_bar(sp.name, estimate) as cb:
        s = simulate_to(out, sp, overwrite, progress=cb, force=force, notify=estimate.append)
    typer.echo(console_line(s, core=sp.target.lumped_plate(sp.sand) is not None))
    shown = set(sp.target.checks(sp.sand))  # already printed as Python warnings
    for w in s.get("warnings", []):
        if w not in shown:
            print(f"warning: {w}", file=sys.stderr)
    typer.echo(f"wrote {out}")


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
    from .pipeline import build_spec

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
    from .seeds import check_seeds
    from .sweep import load_sweep, run_sweep

    sw = load_sweep(sweep_file)
    if seeds is not None:
        sw = sw.with_seeds(check_seeds(seeds, "--seeds"))
    out.mkdir(parents=True, exist_ok=True)
    try:
        r = run_sweep(sw, out, workers=workers, scheduler=scheduler)
    except (KeyboardInterrupt, Interrupted) as e:
        keys = set(k for ks in sw.keys() for k in ks)
        done = sum((out / "points" / k / "summary.json").exists() for k in keys)
        what = "points" if sw.seeds == 1 else f"runs ({len(sw.specs)} points × {sw.seeds} seeds)"
        raise CommandInterrupted(
            f"sweep interrupted: {done} of {len(keys)} {what} finished (kept in "
            f"{out / 'points'}); the same command goes on: sandslug sweep {sweep_file} --out "
            f"{out}" + (f" --seeds {seeds}" if seeds is not None else ""), e) from None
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
    from .design import load_design, run_design

    d = load_design(design_file)
    try:
        r = run_design(d, out, workers=workers, scheduler=scheduler)
    except (KeyboardInterrupt, Interrupted) as e:
        raise CommandInterrupted(
            f"design search interrupted: the finished evaluations are kept in {out} "
            f"(designs.csv); the same command goes on: sandslug design {design_file} --out "
            f"{out}", e) from None
    typer.echo(f"{r['evaluated']} evaluations ({r['done']} done, {r['failed']} failed), "
               f"{r['screened']} screened out by the lumped model, {r['invalid']} invalid; "
               f"{r['ran']} coupled runs now, {r['reused']} reused")
    b = r["best"]
    if b is not None:
        from .design.outputs import best_flags, unit_of

        def shown(k):  # value and unit
            x = b[k]
            return (f"{k}={x:.5g}" if isinstance(x, float) else f"{k}={x}") + (
                f" {unit_of(k)}" if unit_of(k) else "")
        vals = ", ".join(shown(v.name) for v in d.variables)
        objs = ", ".join(shown(k) for k in d.objectives)
        typer.echo(f"best: trial {b['trial']}: {vals} -> {objs} (regime {b.get('regime')})")
        for line in best_flags(d, r["rows"], b):
            typer.echo(f"  {line}")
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

    from .design.compare import compare as compare_runs, table_lines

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
        from .seeds import check_seeds

        check_seeds(seeds, "--seeds")
    from .studies.reproduction import parse_figs

    parse_figs(list(figs or ["all"]))  # an unknown figure is refused before a folder is made
    out.mkdir(parents=True, exist_ok=True)
    files = _reproduce(list(figs or ["all"]), out, quick=quick, workers=workers,
                       scheduler=scheduler, seeds=seeds)
    typer.echo(f"wrote {len(files)} files; open {out / 'report.html'}")


@app.command(short_help="Continue an interrupted run from its checkpoint.")
def resume(run_dir: Path = typer.Argument(..., metavar="DIR",
                                           help="A run folder with checkpoints.")):
    """Continue an interrupted run from DIR/checkpoints/ to the same result."""
    from .driver import CHECKPOINT, resume_state
    from .pipeline import simulate_to
    from .spec import spec_from_dict

    ck = run_dir / "checkpoints" / CHECKPOINT
    spec_path = run_dir / "spec.json"
    if not spec_path.exists():
        raise SandslugError(f"{str(run_dir)!r} is not a sandslug run folder (no spec.json)", "DIR")
    summ = run_dir / "summary.json"
    if summ.exists() and json.loads(summ.read_text()).get("status") is None:
        raise SandslugError(f"{str(run_dir)!r} is already complete (its summary.json is the "
                            "finished run's): nothing to resume", "DIR")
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
    from .library import cores

    rows = cores.as_json_list()
    if as_json:
        typer.echo(json.dumps(rows, indent=1))
        return
    from rich.console import Console
    from rich.table import Table

    t = Table(title="core materials (quasi-static data; SI)")
    for c in ("name", "family", "ρ_c kg/m³", "σ_c MPa", "E_c MPa", "ε_D"):  # names never cut:
        t.add_column(c, justify="left" if c in ("name", "family") else "right",  # they are typed
                     no_wrap=c in ("name", "family"))
    for r in rows:
        t.add_row(r["name"], r.get("family", ""), f"{r['density']:g}", f"{r['strength'] / 1e6:.3g}",
                  f"{r['modulus'] / 1e6:.4g}", f"{r['eps_D']:.2f}")
    con = Console()
    con.width = max(con.width, 100)  # a narrow (or no) terminal: wider lines, never cut names
    con.print(t)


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
    """A command other than simulate stopped by Ctrl-C/SIGTERM: its one-line message, exit 130
    (SIGINT) or 143 (SIGTERM), from the interruption ``cause``."""

    def __init__(self, message: str, cause: BaseException | None = None):
        super().__init__(message)
        self.exit_code = _exit_code_of(cause)


def _exit_code_of(e: BaseException | None) -> int:
    """130 for Ctrl-C, 143 for SIGTERM (also where click wrapped it in an Abort)."""
    while e is not None:
        if isinstance(e, (Terminated, Interrupted, CommandInterrupted)) and e.exit_code:
            return e.exit_code
        e = e.__cause__ or e.__context__
    return _SIGNALLED["code"]


_SIGNALLED = {"code": 130}  # typer turns a KeyboardInterrupt into Exit(130): which signal it was


def _sigint(signum, frame):
    _SIGNALLED["code"] = 130
    raise KeyboardInterrupt


def _sigterm(signum, frame):
    _SIGNALLED["code"] = 143
    raise Terminated


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


def main(argv: Optional[list] = None) -> None:
    """Console entry point: one-line errors, exit codes 2 (bad input) and 3 (blow-up)."""
    import signal
    import warnings

    warnings.showwarning = _one_line_warning

    # in every phase outside the time loop (which checkpoints first: sandslug.driver) SIGINT
    # and SIGTERM end the command, even where SIGINT came in ignored (a background job of a
    # script); the heavy imports happen after this, inside the commands
    signal.signal(signal.SIGINT, _sigint)
    signal.signal(signal.SIGTERM, _sigterm)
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
    except (*_ABORT, KeyboardInterrupt) as e:
        code = _exit_code_of(e)
        print("error: interrupted" + (" (SIGTERM)" if code == 143 else ""), file=sys.stderr)
        sys.exit(code)
    if rv == 130:  # typer turns a KeyboardInterrupt (or our SIGTERM) into Exit(130)
        rv = _SIGNALLED["code"]
        print("error: interrupted" + (" (SIGTERM)" if rv == 143 else ""), file=sys.stderr)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
