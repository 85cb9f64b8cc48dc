"""Evaluations as points of the sweep machinery.

Each evaluation of a design is one run per packing seed (:func:`sandslug.seeds.seed_specs`; the
mean and spread over them by :func:`sandslug.seeds.aggregate`, as in a sweep's results.nc), each
a point of :mod:`sandslug.sweep`:
the same key (:func:`sandslug.sweep.point_key`, a hash of the full spec) and the same atomic
folder ``DIR/points/<key>/`` written by :func:`sandslug.sweep.run_point`, so a design run and a
sweep into the same folder share their results, and a point whose folder holds ``summary.json``
is never run again. ``DIR/evaluations.log`` records, one JSON line each, every point started,
finished, failed or reused.

Runners: :class:`SerialRunner` (``--workers 0``: in-process, one at a time; or an injected
``evaluate(spec) -> summary`` for tests and cheap objectives) and :class:`DaskRunner` (a
LocalCluster of ``--workers`` processes, or a running scheduler with ``--scheduler``).
"""

from __future__ import annotations

import json
import shutil
import time
import traceback
import uuid
from pathlib import Path
from typing import Any, Callable

from .. import io
from ..targets.plate import PT_MAX_CODE
from ..spec import Spec
from ..sweep import SUMMARY_VARS, close_quietly, dask_client, echo_warnings, point_key, run_point

# the dimensional results of summary.json (issue 11; docs/contracts.md) a design reports
DIMENSIONAL = ("areal_mass", "I0", "I_t_max", "I_t_avg", "I_t_final", "p_t_max", "p_f_max",
               "stroke_max")
# numeric summary.json keys that an objective or a constraint may name
KNOWN_KEYS = tuple(dict.fromkeys(
    ("I_t_avg_over_I0", "I_t_max_over_I0", "I_t_final_over_I0", "p_t_bar_max", "p_f_bar_max",
     "eps_c_max", "eps_c_max_over_eps_D") + DIMENSIONAL + ("p0",)
    + tuple(k for k in SUMMARY_VARS if k not in ("n_particles", "n_elements", "n_steps", "dt"))))
# what one evaluation records of each point (means over its seeds)
RECORDED = tuple(dict.fromkeys(KNOWN_KEYS + ("wall_time_s",)))
EvaluateFn = Callable[[Spec], dict]


# ---------------------------------------------------------------------------------------------
# SWITCH-OVER POINT (issue 11): the dimensional summary keys
# ---------------------------------------------------------------------------------------------

def summary_values(summary: dict, spec: Spec) -> dict:
    """The numeric results of one run, by summary.json key, the dimensional ones included.

    summary.json carries ``areal_mass``, ``stroke_max``, ``I_t_*``, ``p_t_max``, ``p_f_max``,
    ``I0`` and ``regime`` (issue 11, docs/contracts.md): those are taken as they are. Where a
    summary written by an older sandslug lacks one, it is computed here from the spec and the
    normalised keys (areal mass m_f + ρ_c c; stroke ε_c^max c; I = (I/I_0) I_0; p = p̄ p_0).
    This is the one place to delete the fallbacks once every summary carries the keys.
    """
    out: dict[str, Any] = {}
    for k in RECORDED:
        v = summary.get(k)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out[k] = float(v)
    sand, target = spec.sand, spec.target
    p0, I0 = target.scales(sand)[:2]
    out.setdefault("I0", float(I0))
    out.setdefault("p0", float(p0))
    for k in ("I_t_max", "I_t_avg", "I_t_final"):
        if k not in out and f"{k}_over_I0" in out:
            out[k] = out[f"{k}_over_I0"] * out["I0"]
    for k, kb in (("p_t_max", "p_t_bar_max"), ("p_f_max", "p_f_bar_max")):
        if k not in out and kb in out:
            out[k] = out[kb] * out["p0"]
    if "areal_mass" not in out:
        m = areal_mass(spec)
        if m is not None:
            out["areal_mass"] = m
    if "stroke_max" not in out and "eps_c_max" in out:
        stroke = target.stroke(sand, out["eps_c_max"])
        if stroke is not None:
            out["stroke_max"] = stroke
    reg = summary.get("regime")
    out["regime"] = reg if isinstance(reg, str) else None
    # one meaning of `complete` wherever it is read: summary.json's; `final`: the design's
    # reading (complete, or incomplete only for ending at the design end: FINAL_CODES)
    out["complete"] = bool(summary.get("complete", False)) and summary.get("status") is None
    out["final"] = final_but_for_end(summary)
    codes = list(summary.get("warning_codes") or [])
    out["warning_codes"] = codes
    out["densified"] = "core_densified" in codes
    return out


# the codes of the warnings that leave a design's answer final (docs/contracts.md): of
# :func:`sandslug.diagnostics.judge`, the run ended at the design's end (run.t_end_bar or
# run.t_end before simulate's default end) and a densified core (final but warned); of the
# plate's checks, p_t_max's mesh sensitivity (the answer is I_t)
FINAL_CODES = frozenset({"t_end_before_default", "core_densified", PT_MAX_CODE})


def final_but_for_end(summary: dict) -> bool:
    """Whether a run's answer is final, an end before simulate's default aside: summary.json's
    ``complete``, or only warnings whose codes (``warning_codes``) leave it final."""
    if summary.get("status") is not None:
        return False
    if summary.get("complete", True):
        return True
    codes = summary.get("warning_codes")
    return codes is not None and set(codes) <= FINAL_CODES


def areal_mass(spec: Spec) -> float | None:
    """Mass of the structure per unit area of face (kg/m²): the target's own
    (:meth:`sandslug.targets.base.Target.areal_mass`; a plate's m_f + ρ_c c); None for a target
    without a structure."""
    return spec.target.areal_mass(spec.sand)


# ---------------------------------------------------------------------------------------------
# the point store and its log
# ---------------------------------------------------------------------------------------------

class PointStore:
    """``DIR/points/<key>/`` (sweep-compatible), ``DIR/failed/<key>.json`` and
    ``DIR/evaluations.log``."""

    def __init__(self, out: Path):
        self.out = Path(out)
        self.points = self.out / "points"
        self.failed = self.out / "failed"
        self.points.mkdir(parents=True, exist_ok=True)
        self.failed.mkdir(parents=True, exist_ok=True)
        self.log_path = self.out / "evaluations.log"
        for stale in self.points.glob(".*.tmp"):  # points in flight when a search was killed
            shutil.rmtree(stale, ignore_errors=True)

    def folder(self, key: str) -> Path:
        return self.points / key

    def summary(self, key: str) -> dict | None:
        """The point's summary; for a run made again to simulate's default end (its answer was
        not final at the design end: :func:`run_evaluation`), that run's."""
        ext = self.folder(key) / EXTENDED
        if ext.exists():
            key = ext.read_text().strip()
        p = self.folder(key) / "summary.json"
        if not p.exists():
            return None
        try:
            return json.loads(p.read_text())
        except (OSError, json.JSONDecodeError):
            return None

    def job(self, key: str, spec: Spec, full: Spec | None) -> tuple:
        """The arguments of :func:`run_evaluation` for the point ``key``."""
        if full is None:
            return _spec_json(spec), str(self.folder(key))
        return (_spec_json(spec), str(self.folder(key)), _spec_json(full),
                str(self.folder(point_key(full))))

    def log(self, event: str, key: str, **extra) -> None:
        line = json.dumps({"time": round(time.time(), 3), "event": event, "key": key, **extra})
        with open(self.log_path, "a", encoding="utf-8") as f:
            f.write(line + "\n")
            f.flush()

    def record_failure(self, key: str, spec: Spec, res: dict) -> None:
        io.write_json(self.failed / f"{key}.json",
                      {"key": key, "name": spec.name, **{k: v for k, v in res.items()
                                                          if k != "summary"}})

    def clear_failure(self, key: str) -> None:
        fp = self.failed / f"{key}.json"
        if fp.exists():
            fp.unlink()


def _spec_json(spec: Spec) -> str:
    return json.dumps(spec.model_dump(exclude_none=True))


def run_injected(fn: EvaluateFn, spec: Spec, folder: Path) -> dict:
    """An injected evaluation written like a point: ``spec.json`` and ``summary.json`` in a
    temporary folder renamed into place."""
    try:
        with io.atomic_folder(folder) as tmp:
            summary = dict(fn(spec))
            tmp.mkdir(parents=True)
            io.write_text(tmp / "spec.json", _spec_json(spec) + "\n")
            io.write_json(tmp / "summary.json", summary)
        return {"status": "done", "summary": summary}
    except Exception as err:  # noqa: BLE001 — recorded, the search goes on
        return {"status": "failed", "error": f"{type(err).__name__}: {err}",
                "traceback": traceback.format_exc()}


EXTENDED = "extended-to"  # in a design-end point folder: the key of its run to the default end


def run_evaluation(spec_json: str, folder: str, full_json: str | None = None,
                   full_folder: str | None = None) -> dict:
    """One run of an evaluation (on a worker): the point ``spec_json`` into ``folder``
    (:func:`sandslug.sweep.run_point`); where it ended at the design end
    (:meth:`~.problem.Design.run_end_bar`) and its answer is not final there, the same run again
    to simulate's default end (``full_json``, an ordinary point in ``full_folder``), named in
    ``folder/extended-to``."""
    res = run_point(spec_json, folder)
    if full_json is None or res["status"] != "done" or final_but_for_end(res["summary"]):
        return res
    full = run_point(full_json, full_folder)
    if full["status"] == "done":
        io.write_text(Path(folder) / EXTENDED, Path(full_folder).name + "\n")
    return {**full, "extended": True}


# ---------------------------------------------------------------------------------------------
# runners: submit(key, spec, full); wait() -> [(key, result)]
# ---------------------------------------------------------------------------------------------

class SerialRunner:
    """In-process, one point at a time (``--workers 0``), or an injected evaluation."""

    capacity = 1

    def __init__(self, store: PointStore, evaluate: EvaluateFn | None = None):
        self.store, self.evaluate = store, evaluate
        self.queue: list[tuple[str, Spec, Spec | None]] = []

    def submit(self, key: str, spec: Spec, full: Spec | None = None) -> None:
        self.queue.append((key, spec, full))

    def busy(self) -> int:
        return len(self.queue)

    def wait(self, stop=lambda: False) -> list[tuple[str, dict]]:
        if stop():
            raise KeyboardInterrupt
        key, spec, full = self.queue.pop(0)
        folder = self.store.folder(key)
        if self.evaluate is not None:
            res = run_injected(self.evaluate, spec, folder)
        else:
            res = run_evaluation(*self.store.job(key, spec, full))
            echo_warnings(res)
            if res["status"] == "failed" and res.get("error", "").startswith("Interrupted"):
                # Ctrl-C inside the time loop (sandslug.driver.Interrupted): stop the search
                raise KeyboardInterrupt
        return [(key, res)]

    def close(self) -> None:
        self.queue.clear()


class DaskRunner:
    """Points as Dask tasks (:func:`sandslug.sweep.run_point` on a worker)."""

    def __init__(self, store: PointStore, workers: int = 2, scheduler: str | None = None):
        self.store = store
        self.client, self.cluster = dask_client(workers, scheduler)
        n = len(self.client.scheduler_info().get("workers", {})) if scheduler else workers
        self.capacity = max(1, n or workers or 1)
        self.futures: dict = {}

    def submit(self, key: str, spec: Spec, full: Spec | None = None) -> None:
        fut = self.client.submit(run_evaluation, *self.store.job(key, spec, full),
                                 key=f"sandslug-{key}-{uuid.uuid4().hex[:6]}", pure=False,
                                 retries=2)
        self.futures[fut] = key

    def busy(self) -> int:
        return len(self.futures)

    def wait(self, stop=lambda: False) -> list[tuple[str, dict]]:
        """The points that finished next (polled every half second, so that ``stop()``, a
        Ctrl-C seen by the search, ends the wait)."""
        from dask.distributed import wait

        while True:
            if stop():
                raise KeyboardInterrupt
            try:
                done, _ = wait(list(self.futures), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            if done:
                break
        out = []
        for fut in done:
            key = self.futures.pop(fut)
            try:
                res = fut.result()
            except Exception as err:  # noqa: BLE001 — a worker died for good, say
                res = {"status": "failed", "error": f"{type(err).__name__}: {err}"}
            echo_warnings(res)
            out.append((key, res))
        return out

    def close(self) -> None:
        # points in flight are dropped with their workers (a cancel makes every worker log it)
        self.futures.clear()
        close_quietly(self.client, self.cluster)


def make_runner(store: PointStore, workers: int, scheduler: str | None,
                evaluate: EvaluateFn | None = None):
    if evaluate is not None or (workers == 0 and scheduler is None):
        return SerialRunner(store, evaluate)
    return DaskRunner(store, workers, scheduler)


def key_of(spec: Spec) -> str:
    """The sweep's point key of a spec (:func:`sandslug.sweep.point_key`)."""
    return point_key(spec)
