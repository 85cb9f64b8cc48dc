"""Parameter sweeps on dask.distributed.

A sweep file::

    base = "G-III"                      # a preset name or a spec file (relative to the sweep file)
    [grid]                              # outer product of lists
    sigma_bar = [0.2, 0.35, 0.5]        # a bare key names the one section that has it ...
    attachment = ["attached", "unattached"]
    "sand.seed" = [0, 1]                # ... or "section.key" where it is ambiguous
    [[points]]                          # and/or explicit points (each a table of the same keys)
    sigma_bar = 0.8
    attachment = "attached"
    [run]                               # overrides for every point
    t_end_bar = 1.5

Each point is a task running :func:`sandslug.run.run` on its full spec. Its outputs are written
to ``DIR/points/<key>/`` (key: a hash of the point's full spec) through a temporary folder that is
renamed when complete, so a point is either finished or absent; re-running a sweep skips the
finished points; a worker (or the whole process) killed with -9 loses only the points in flight;
a point that fails is recorded in ``DIR/failed/<key>.json`` with its error and the others go on.
At the end ``DIR/results.nc`` holds the summary quantities on one dimension per swept field
(``[grid]`` only), or on a ``point`` dimension.

``seeds = N`` (a top-level key, or ``--seeds N``) runs every point on N packings of the slug,
sand.seed = the point's seed + 0 … N − 1 (:mod:`sandslug.seeds`): each packing is an ordinary
point folder with its own key, packing 0 being the point itself (so ``seeds = 1``, the default,
is the sweep as before); results.nc then holds the mean over the packings under each summary
name, ``<name>_sd`` (the sample standard deviation), ``n_seeds`` and ``n_ok``.

Clusters: ``--scheduler ADDRESS`` connects to a running scheduler (for Slurm/PBS start one with
dask-jobqueue, see docs/howto/sweeps.md); otherwise a LocalCluster with ``--workers N`` processes,
one thread each.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import logging
import shutil
import traceback
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from . import io
from .driver import Interrupted
from .errors import SandslugError, SpecError
from .outputs import CF_GLOBAL, SUMMARY_LONG_NAMES, SUMMARY_UNITS, cf_units
from .pipeline import simulate_to
from .progress import CountBar
from .seeds import check_seeds, modal, seed_specs, stats
from .spec import (RunSpec, SandSpec, Spec, TargetSpec, load_preset, load_spec_file, read_toml,
                   spec_from_dict,
                   with_overrides)

SECTIONS = {"sand": SandSpec, "target": TargetSpec, "run": RunSpec}
SUMMARY_VARS = ("I_t_max_over_I0", "I_t_avg_over_I0", "I_t_final_over_I0", "eps_c_max",
                "eps_c_max_over_eps_D", "p_f_bar_max", "p_t_bar_max", "n_particles",
                "n_elements", "n_steps", "dt", "wall_time_s", "momentum_balance_error",
                # in SI units (docs/outputs.md); complete: 1/0
                "I0", "I_t_max", "I_t_avg", "I_t_final", "p_t_max", "p_f_max", "stroke_max",
                "areal_mass", "complete")
TEXT_VARS = ("regime", "status")  # strings ("" where none); status: done, failed, missing


def resolve_key(key: str) -> tuple[str, str]:
    """``"sigma_bar"`` → ("target", "sigma_bar"); ``"sand.seed"`` → ("sand", "seed")."""
    if "." in key:
        sec, k = key.split(".", 1)
        if sec not in SECTIONS:
            raise SpecError(f"sweep key {key!r}: unknown section {sec!r}; valid: sand, target, run")
        if k not in SECTIONS[sec].model_fields:
            raise SpecError(f"sweep key {key!r}: [{sec}] has no key {k!r}")
        return sec, k
    hits = [s for s, m in SECTIONS.items() if key in m.model_fields]
    if not hits:
        raise SpecError(f"sweep key {key!r} is not a spec field (use section.key, e.g. sand.seed)")
    if len(hits) > 1:
        raise SpecError(f"sweep key {key!r} is ambiguous; write one of "
                        f"{', '.join(f'{h}.{key}' for h in hits)}")
    return hits[0], key


def point_key(spec: Spec) -> str:
    blob = json.dumps(spec.model_dump(exclude_none=True, exclude={"name", "base"}),
                      sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


class Sweep:
    """A validated sweep: the base spec, the swept fields and the list of point specs."""

    def __init__(self, base: Spec, grid: dict[str, list], points: list[dict], run: dict,
                 seeds: int = 1):
        self.seeds = check_seeds(seeds)
        self.base = with_overrides(base, {"run": run}) if run else base
        self.grid = {k: list(v) for k, v in grid.items()}
        self.explicit = points
        self.fields = list(dict.fromkeys(list(grid) + [k for p in points for k in p]))
        for f in self.fields:
            resolve_key(f)
        self.points: list[dict[str, Any]] = []
        if grid:
            for combo in itertools.product(*self.grid.values()):
                self.points.append(dict(zip(self.grid, combo)))
        self.points += [dict(p) for p in points]
        if not self.points:
            raise SpecError("a sweep needs a [grid] of lists or [[points]]")
        self.specs = [self.spec_for(p) for p in self.points]
        # the packings of each point (packing 0: the point's own spec)
        self.packings = [seed_specs(sp, self.seeds) for sp in self.specs]

    def keys(self) -> list[list[str]]:
        """The point keys of each point's packings (packing 0 first)."""
        return [[point_key(s) for s in pk] for pk in self.packings]

    def with_seeds(self, seeds: int) -> "Sweep":
        """The same sweep on ``seeds`` packings per point."""
        return Sweep(self.base, self.grid, self.explicit, {}, seeds)

    def spec_for(self, values: dict) -> Spec:
        over: dict = {}
        for k, v in values.items():
            sec, key = resolve_key(k)
            over.setdefault(sec, {})[key] = v
        sp = with_overrides(self.base, over)
        label = ",".join(f"{k}={v}" for k, v in values.items())
        return sp.model_copy(update={"name": f"{self.base.name}[{label}]"})


def load_sweep(path: str | Path) -> Sweep:
    p = Path(path)
    data = read_toml(p, "sweep")
    unknown = set(data) - {"base", "grid", "points", "run", "name", "seeds"}
    if unknown:
        raise SpecError(f"{p}: unknown top-level key(s) {sorted(unknown)}; valid: base, grid, "
                        "points, run, name, seeds")
    base = data.get("base")
    if not isinstance(base, str):
        raise SpecError(f"{p}: base must name a preset or a spec file", "base")
    bp = (p.parent / base)
    sp = load_spec_file(bp) if base.endswith(".toml") else load_preset(base)
    grid = data.get("grid", {})
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise SpecError(f"{p}: [grid].{k} must be a non-empty list, got {v!r}", k)
    points = data.get("points", [])
    if not isinstance(points, list):
        raise SpecError(f"{p}: points must be an array of tables ([[points]])", "points")
    seeds = check_seeds(data.get("seeds", 1), f"{p}: seeds")
    sw = Sweep(sp.model_copy(update={"name": data.get("name", sp.name)}), grid, points,
               data.get("run", {}), seeds)
    return sw


# ---------------------------------------------------------------------------------------------
# one point (runs on a worker)
# ---------------------------------------------------------------------------------------------


def run_point(spec_json: str, out_dir: str) -> dict:
    """Run one point into ``out_dir`` atomically; returns its summary or its error."""

    spec = spec_from_dict(json.loads(spec_json))
    final = Path(out_dir)
    if (final / "summary.json").exists():
        return {"status": "done", "summary": json.loads((final / "summary.json").read_text())}
    with warnings.catch_warnings(record=True) as caught:  # to the console once (echo_warnings)
        warnings.simplefilter("always")
        try:
            with io.atomic_folder(final) as tmp:
                summary = simulate_to(tmp, spec, overwrite=True)
            res = {"status": "done", "summary": summary}
        except (Interrupted, KeyboardInterrupt):  # Ctrl-C stops the sweep, not just this point
            raise
        except Exception as err:  # noqa: BLE001 — recorded, the sweep goes on
            res = {"status": "failed", "error": f"{type(err).__name__}: {err}",
                   "traceback": traceback.format_exc()}
    res["warnings"] = list(dict.fromkeys(str(w.message) for w in caught))
    return res


_ECHOED: set = set()


def echo_warnings(res: dict) -> None:
    """Re-issue in this process the warnings a point's run gave (on a worker, whose own
    warnings would print raw, with source lines): each distinct one once per command, so the
    CLI prints it as one ``warning: …`` line."""
    for w in res.get("warnings", []):
        if w not in _ECHOED:
            _ECHOED.add(w)
            warnings.warn(w, PointWarning, stacklevel=2)


class PointWarning(UserWarning):
    """A warning of a sweep point's or a design evaluation's run."""


def local_cluster(workers: int):
    """The local Dask cluster of ``--workers N`` processes (one thread each), quiet; its workers
    start with SIGINT ignored, so Ctrl-C reaches this process alone and no worker prints a
    traceback (this process stops them)."""
    import signal

    from dask.distributed import LocalCluster

    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)  # inherited by the spawned processes
    except ValueError:  # not the main thread: leave signals alone
        old = None
    try:
        return LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)


def dask_client(workers: int, scheduler: str | None):
    """(client, cluster or None): a running scheduler's client, or a :func:`local_cluster`'s;
    an unreachable scheduler is a one-line error."""
    from dask.distributed import Client

    cluster = None
    try:
        if scheduler:
            return Client(scheduler, timeout="20s"), None
        cluster = local_cluster(workers)
        return Client(cluster), cluster
    except (OSError, TimeoutError) as err:
        if cluster is not None:
            cluster.close()
        raise SandslugError(f"cannot reach the Dask scheduler {scheduler!r}: {err}",
                            "scheduler") from None


def close_quietly(client, cluster) -> None:
    """Close a client and its cluster without Dask's routine shutdown lines ("worker still
    alive … killing", cancelled futures, closed streams)."""
    log = logging.getLogger("distributed")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        client.close()
    finally:
        try:
            if cluster is not None:
                cluster.close()
        finally:
            log.setLevel(level)


# ---------------------------------------------------------------------------------------------
# the sweep
# ---------------------------------------------------------------------------------------------


def run_sweep(sw: Sweep, out: str | Path, workers: int = 2, scheduler: str | None = None,
              progress: bool = True, label: str = "sweep") -> dict:
    """Run every unfinished packing of every point of ``sw``; write results.nc; return counts
    (``points``; ``runs``: the point folders, one per packing, each once; ``skipped``, ``ran``
    and ``failed`` count runs). ``label``: the name on the progress bar."""
    out = Path(out)
    (out / "points").mkdir(parents=True, exist_ok=True)
    (out / "failed").mkdir(parents=True, exist_ok=True)
    for stale in (out / "points").glob(".*.tmp"):  # points in flight when a run was killed
        shutil.rmtree(stale, ignore_errors=True)
    keys = sw.keys()
    index: dict = {"fields": sw.fields, "points": [
        {"key": k[0], "values": v} for k, v in zip(keys, sw.points)]}
    if sw.seeds > 1:
        index["seeds"] = sw.seeds
        for e, k, pk in zip(index["points"], keys, sw.packings):
            e["keys"], e["seeds"] = k, [s.sand.seed for s in pk]
    io.write_json(out / "sweep.json", index)
    runs: dict[str, tuple[Spec, dict]] = {}  # key → (spec, what the failure record names)
    for i, (ks, pk) in enumerate(zip(keys, sw.packings)):
        for k, sp in zip(ks, pk):
            rec = dict(sw.points[i]) if sw.seeds == 1 else {**sw.points[i], "sand.seed":
                                                            sp.sand.seed}
            runs.setdefault(k, (sp, rec))
    todo = [k for k in runs if not (out / "points" / k / "summary.json").exists()]
    failed: dict[str, str] = {}
    if todo:
        failed = _execute({k: runs[k] for k in todo}, out, workers, scheduler, progress, label)
    write_results(sw, keys, out)
    return {"points": len(keys), "runs": len(runs), "seeds": sw.seeds,
            "skipped": len(runs) - len(todo), "ran": len(todo) - len(failed),
            "failed": len(failed), "failures": failed}


def _execute(jobs: dict, out, workers, scheduler, progress, label="sweep") -> dict:
    """Run ``jobs`` ({key: (spec, values for the failure record)}); returns {key: error}."""
    from contextlib import nullcontext

    failed: dict[str, str] = {}
    specs_json = {k: json.dumps(sp.model_dump(exclude_none=True)) for k, (sp, _) in jobs.items()}

    def record(k, res):
        fp = out / "failed" / f"{k}.json"
        echo_warnings(res)
        if res["status"] == "failed":
            failed[k] = res["error"]
            io.write_json(fp, {"key": k, "values": jobs[k][1], **res})
        elif fp.exists():
            fp.unlink()

    bar_ctx = CountBar(label, len(jobs), "runs") if progress else nullcontext(None)
    with bar_ctx as bar:
        if workers == 0 and scheduler is None:  # in-process, for debugging
            for k in jobs:
                record(k, run_point(specs_json[k], str(out / "points" / k)))
                if bar is not None:
                    bar.advance()
            return failed
        from dask.distributed import as_completed

        client, cluster = dask_client(workers, scheduler)
        try:
            futs = {client.submit(run_point, specs_json[k], str(out / "points" / k),
                                  key=f"sandslug-{k}", pure=False, retries=2): k for k in jobs}
            for fut in as_completed(futs):
                k = futs[fut]
                try:
                    res = fut.result()
                except Exception as err:  # noqa: BLE001 — a worker died for good, say
                    res = {"status": "failed", "error": f"{type(err).__name__}: {err}"}
                record(k, res)
                if bar is not None:
                    bar.advance()
        finally:  # Ctrl-C too: stop the workers quietly (the CLI says what is kept)
            close_quietly(client, cluster)
    return failed


def _point_status(states: list[str]) -> str:
    """A point's status from its packings' (each done, failed or missing): done (all), partial
    (some done), failed (none done, one failed) or missing (none run)."""
    n_ok = states.count("done")
    if n_ok == len(states):
        return "done"
    if n_ok:
        return "partial"
    return "failed" if "failed" in states else "missing"


def write_results(sw: Sweep, keys: list, out: Path):
    """results.nc from the finished points (NaN where a point failed or is missing). ``keys``:
    each point's packing keys (:meth:`Sweep.keys`; with one packing, a point's key alone will
    do). With several packings a value is the mean over the point's finished packings and
    ``<name>_sd`` its sample standard deviation (docs/outputs.md)."""
    import xarray as xr

    keys = [[k] if isinstance(k, str) else list(k) for k in keys]
    out = Path(out)
    loaded: dict[str, dict | None] = {}
    for k in (k for ks in keys for k in ks):
        p = out / "points" / k / "summary.json"
        loaded[k] = json.loads(p.read_text()) if p.exists() else None
    states = [["done" if loaded[k] is not None else "failed"
               if (out / "failed" / f"{k}.json").exists() else "missing" for k in ks]
              for ks in keys]
    ok = [[loaded[k] for k in ks if loaded[k] is not None] for ks in keys]
    many = sw.seeds > 1

    def num(s, name):
        v = s.get(name)
        return float(v) if isinstance(v, (int, float)) else np.nan

    agg = {}  # name → (mean per point, sd per point)
    for v in SUMMARY_VARS:
        ms = [stats([num(s, v) for s in sm]) for sm in ok]
        mean = np.array([m for m, _, _ in ms])
        if v == "complete":  # a flag: 1 only where every finished packing's answer is final
            mean = np.array([min(num(s, v) for s in sm) if sm else np.nan for sm in ok])
        agg[v] = (mean, np.array([d for _, d, _ in ms]))
    text = {"status": np.array([_point_status(st) for st in states], dtype=str),
            "regime": np.array([modal(s.get("regime") for s in sm) or "" for sm in ok],
                               dtype=str)}
    extra: dict[str, np.ndarray] = {}
    if many:
        for v in SUMMARY_VARS:
            if v != "complete":
                extra[f"{v}_sd"] = agg[v][1]
        extra["n_seeds"] = np.array([float(len(ks)) for ks in keys])
        extra["n_ok"] = np.array([float(len(sm)) for sm in ok])
        text["regimes"] = np.array([",".join(str(s.get("regime") or "") for s in sm)
                                    for sm in ok], dtype=str)
        text["keys"] = np.array([";".join(ks) for ks in keys], dtype=str)
    cols = {v: agg[v][0] for v in SUMMARY_VARS} | extra
    first = np.array([ks[0] for ks in keys], dtype=str)

    if sw.grid and not sw.explicit:
        dims = list(sw.grid)
        shape = [len(v) for v in sw.grid.values()]
        coords = {d: _coord(sw.grid[d]) for d in dims}
        data = {v: (dims, a.reshape(shape)) for v, a in cols.items()}
        data.update({v: (dims, a.reshape(shape)) for v, a in text.items()})
        data["key"] = (dims, first.astype(object).reshape(shape).astype(str))
    else:
        dims = ["point"]
        coords = {"point": np.arange(len(keys))}
        for f in sw.fields:
            coords[f] = ("point", _coord([p.get(f) for p in sw.points]))
        data = {v: ("point", a) for v, a in cols.items()}
        data.update({v: ("point", a) for v, a in text.items()})
        data["key"] = ("point", first)
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["base"] = sw.base.name
    ds.attrs["base_spec"] = json.dumps(sw.base.model_dump(exclude_none=True))
    ds.attrs.update(CF_GLOBAL)
    for v in (*SUMMARY_VARS, *TEXT_VARS):  # CF attributes, as in history.nc
        ds[v].attrs["long_name"] = SUMMARY_LONG_NAMES.get(v, v)
        if v not in TEXT_VARS:
            ds[v].attrs["units"] = cf_units(SUMMARY_UNITS.get(v, "1"))
    ds["key"].attrs["long_name"] = "the point's key: DIR/points/<key>/"
    if many:
        ds.attrs["n_seeds"] = sw.seeds
        ds.attrs["seeds"] = ("sand.seed of packing j = the point's sand.seed + j, "
                             f"j = 0 … {sw.seeds - 1}")
        for v in SUMMARY_VARS:
            name = SUMMARY_LONG_NAMES.get(v, v)
            if v != "complete":
                ds[v].attrs["long_name"] = f"{name}, mean over the finished packings"
                ds[f"{v}_sd"].attrs.update(
                    long_name=f"{name}, sample standard deviation over the finished packings "
                    "(ddof = 1; NaN with fewer than two)",
                    units=cf_units(SUMMARY_UNITS.get(v, "1")))
            else:
                ds[v].attrs["long_name"] = f"{name} (1 only where every finished packing's is)"
        ds["n_seeds"].attrs.update(long_name="packings per point", units="1")
        ds["n_ok"].attrs.update(long_name="packings of the point that finished", units="1")
        ds["regimes"].attrs["long_name"] = "the regime of each finished packing, in seed order"
        ds["keys"].attrs["long_name"] = "the packings' keys (DIR/points/<key>/), in seed order"
        ds["key"].attrs["long_name"] = "packing 0's key: DIR/points/<key>/"
        ds["status"].attrs["long_name"] = ("done (every packing finished), partial (n_ok of "
                                           "them), failed or missing")
    io.write_dataset(out / "results.nc", ds)
    return ds


def _coord(vals):
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return np.array(vals, dtype=float)
    return np.array([str(v) for v in vals], dtype=str)
