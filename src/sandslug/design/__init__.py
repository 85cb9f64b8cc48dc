"""``sandslug design``: search buffer-plate designs for the least transmitted momentum (or any
numeric summary key) under constraints; ``sandslug compare``: finished runs side by side.

problem.py   the design file (base, [fixed], [variables], [objective], [constraints], [search])
screen.py    the lumped screen (exact keys, the lumped model's ε_c, stroke and regime; c_min)
evaluate.py  evaluations as sweep points (DIR/points/<key>/, sandslug.sweep.run_point), runners
search.py    the Optuna study in DIR/study.db (SQLite): ask, screen, run, tell; resume
outputs.py   designs.csv, designs.nc, best.toml (pareto/)
report.py    report.html and DIR/figures/
compare.py   compare.csv, compare.png

docs/howto/design.md is the user's guide; docs/contracts.md lists the files and columns.
"""

from __future__ import annotations

from pathlib import Path

from ..driver import Interrupted
from .evaluate import EvaluateFn
from .outputs import rows, write_best, write_csv, write_nc
from .problem import Design, design_from_dict, load_design  # noqa: F401
from .report import write_report
from .screen import choice_exclusions
from ..errors import SandslugError
from .evaluate import PointStore
from .search import Search, check_workers, open_study, quiet_optuna, reference_keys, run_search


def write_outputs(design: Design, out: Path, search: Search | None = None) -> dict:
    """designs.csv, designs.nc, best.toml and report.html from the study in ``out``; returns
    the counts and the best row."""
    out = Path(out)
    with quiet_optuna():
        study = search.study if search is not None else open_study(design, out)
        rs = rows(design, study)
    write_csv(out / "designs.csv", design, rs)
    write_nc(out / "designs.nc", design, rs)
    best = write_best(out, design, rs)
    stats = {s: sum(1 for r in rs if r["status"] == s)
             for s in ("done", "failed", "screened", "invalid")}
    stats["evaluated"] = stats["done"] + stats["failed"]
    stats["ran"] = search.ran if search is not None else 0
    stats["reused"] = search.reused if search is not None else 0
    refs = reference_keys(design, PointStore(out)) if design.search.references else {}
    write_report(out, design, rs, best, refs, stats)
    return {**stats, "best": best, "rows": rs}


class Infeasible(SandslugError):
    """No design can be feasible: every choice of a categorical variable is excluded by the
    lumped model's bound (:func:`.screen.choice_exclusions`); the message has one line per
    choice."""


def check_choices(design: Design) -> None:
    """Stop before any sampling where every choice of a categorical variable is excluded (one
    line per choice); warn of each excluded choice otherwise."""
    import warnings

    excl = choice_exclusions(design)
    for var in {v for v, _, _ in excl}:
        rows = [(ch, why) for v, ch, why in excl if v == var]
        if all(why is not None for _, why in rows):
            raise Infeasible(
                f"no design can be feasible: every {var} is excluded by the lumped model before "
                "any run:\n" + "\n".join(f"  {var} = {ch}: {why}" for ch, why in rows), var)
        for ch, why in rows:
            if why is not None:
                warnings.warn(f"{var} = {ch} cannot be feasible: {why}", stacklevel=2)


def run_design(design: Design | str | Path, out: str | Path, workers: int = 2,
               scheduler: str | None = None, progress: bool = True,
               evaluate: EvaluateFn | None = None) -> dict:
    """Run (or resume) the search of ``design`` into ``out`` and write its files.

    ``evaluate(spec) -> summary dict`` replaces the coupled run (tests, cheap objectives); its
    results are stored as point folders all the same. A KeyboardInterrupt (or the driver's
    Interrupted) writes the files from what finished, then propagates (the CLI exits 130;
    re-running resumes)."""
    check_workers(workers)
    if not isinstance(design, Design):
        design = load_design(design)
    check_choices(design)
    out = Path(out)
    search = None
    try:
        search = run_search(design, out, workers, scheduler, progress, evaluate)
        result = write_outputs(design, out, search)
    except (KeyboardInterrupt, Interrupted):  # Ctrl-C, in the time loop of a run or not
        if (out / "study.db").exists():
            write_outputs(design, out, search)
        raise
    result["out"] = out
    return result
