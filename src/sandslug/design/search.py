"""The search: an Optuna study (seeded TPE or NSGA-II) stored in ``DIR/study.db`` (SQLite).

One trial is one design. The loop asks the sampler for a design, screens it with the lumped
model (:mod:`.screen`; a screened design is told as PRUNED with its constraint violation, so the
sampler learns where not to go, and costs no coupled run), and submits its points (one per
packing seed) to the runner; as points finish, the trial is told its objective(s) and its
constraint values (Optuna's ``set_constraint``: ≤ 0 feasible). Up to the runner's capacity
trials are in flight at once (the TPE sampler then uses the constant liar).

The sampler is made afresh, seeded with ``seed + number of trials so far``, before each ask: the
next design is a function of the study's history alone, so a resumed search proposes what the
uninterrupted one would have (exactly so with one worker).

Resume: re-running the same command on DIR loads the study. Trials that were in flight when the
search was killed are still RUNNING in the database: one whose points have all finished meanwhile
is told its result (nothing is recomputed); the others are marked lost (FAIL) and their designs
queued again (``enqueue_trial``), so they are asked first and only their unfinished points run.
Finished points are never run again (:class:`~.evaluate.PointStore`). A DIR that holds a search
of another design is refused; ``[search].evaluations`` may be raised to go on with the same one.
"""

from __future__ import annotations

import logging
import math
import warnings
from contextlib import contextmanager, nullcontext
from pathlib import Path

import optuna
from optuna.distributions import (CategoricalDistribution, FloatDistribution,
                                  IntDistribution)
from optuna.trial import TrialState

from .. import io
from ..driver import signal_flag
from ..errors import SandslugError, SpecError
from ..seeds import aggregate
from ..spec import load_preset, with_overrides
from .evaluate import EvaluateFn, PointStore, key_of, make_runner, summary_values
from ..progress import CountBar
from .problem import Design
from .screen import screen

STUDY = "design"
DB = "study.db"


def distributions(design: Design) -> dict:
    out = {}
    for v in design.variables:
        if v.kind == "choice":
            out[v.name] = CategoricalDistribution(list(v.choices))
        elif v.kind == "int":
            out[v.name] = IntDistribution(int(v.low), int(v.high), log=v.log)
        else:
            out[v.name] = FloatDistribution(v.low, v.high, log=v.log)
    return out


def make_sampler(design: Design, n_done: int, parallel: bool):
    s = design.search
    seed = s.seed + n_done
    if s.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if s.sampler == "nsga2":
        pop = s.population or max(4, min(50, s.evaluations // 4))
        return optuna.samplers.NSGAIISampler(population_size=pop, seed=seed)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=s.n_startup,
                                      multivariate=len(design.variables) > 1,
                                      constant_liar=parallel)


@contextmanager
def quiet_optuna():
    """Optuna's per-trial log lines and its experimental/future warnings off."""
    optuna.logging.set_verbosity(logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        warnings.simplefilter("ignore", FutureWarning)
        yield


@contextmanager
def stop_on_signals():
    """SIGINT/SIGTERM set a flag (yielded as a callable, :func:`sandslug.driver.signal_flag`)
    instead of raising wherever Python is: the loop stops at its next step with a
    KeyboardInterrupt, never inside a cleanup that would swallow it."""
    with signal_flag() as flag:
        yield lambda: flag["sig"] is not None


def open_study(design: Design, out: Path) -> optuna.Study:
    """The study of DIR (created, or loaded and checked to be of the same design)."""
    storage = optuna.storages.RDBStorage(f"sqlite:///{(out / DB).resolve()}",
                                         engine_kwargs={"connect_args": {"timeout": 60}})
    study = optuna.create_study(storage=storage, study_name=STUDY, load_if_exists=True,
                                directions=list(design.directions))
    fp = design.fingerprint()
    have = study.user_attrs.get("fingerprint")
    if have is None:
        study.set_user_attr("fingerprint", fp)
        study.set_user_attr("objectives", design.objectives)
        study.set_user_attr("variables", [v.name for v in design.variables])
    elif have != fp:
        raise SpecError(f"{str(out)!r} holds a search of another design (its design.toml); "
                        "re-run that design to resume it, or give another --out", "out")
    if [d.name.lower() for d in study.directions] != list(design.directions):
        raise SpecError(f"{str(out)!r}: the study's directions differ from [objective]", "out")
    return study


class Search:
    """One run of the search loop on DIR (see the module docstring)."""

    def __init__(self, design: Design, out: Path, runner, store: PointStore, bar=None,
                 stop=lambda: False):
        self.design, self.out, self.runner, self.store, self.bar = design, out, runner, store, bar
        self.stop = stop
        self.study = open_study(design, out)
        self.storage = self.study._storage
        self.dists = distributions(design)
        self.inflight: dict[int, dict] = {}  # trial number → {"trial", "keys", "specs"}
        self.waiting: dict[str, list[int]] = {}  # point key → trials waiting for it
        self.submitted: set[str] = set()
        self.ran = self.reused = 0

    # --- counts ---------------------------------------------------------------------------
    def trials(self):
        return self.study.get_trials(deepcopy=False)

    def count(self, *statuses) -> int:
        return sum(1 for t in self.trials() if t.user_attrs.get("status") in statuses)

    def evaluated(self) -> int:
        return self.count("done", "failed")

    # --- bookkeeping on a trial -----------------------------------------------------------
    def _attrs(self, trial_id: int, **kv):
        for k, v in kv.items():
            self.storage.set_trial_user_attr(trial_id, k, _plain(v))

    def _constraints(self, trial, violations: dict):
        for c in self.design.constraints:
            v = violations.get(c.key, 0.0)
            trial.set_constraint(c.key, 1.0 if not math.isfinite(v) else float(v))

    # --- recovery of a killed search ------------------------------------------------------
    def recover(self):
        for t in self.trials():
            if t.state != TrialState.RUNNING:
                continue
            keys = t.user_attrs.get("keys")
            specs = None
            if keys and all(self.store.summary(k) is not None for k in keys):
                try:
                    specs = self.design.seed_specs(self.design.spec_for(t.params))
                except SpecError:
                    specs = None
            trial = optuna.trial.Trial(self.study, t._trial_id)
            if specs is not None and [key_of(s) for s in specs] == keys:
                for k in keys:
                    self.store.log("reused", k, trial=t.number)
                self.reused += len(keys)
                self._finish(trial, keys, specs)
            else:
                self._attrs(t._trial_id, status="lost")
                self.study.tell(t.number, state=TrialState.FAIL)
                self.study.enqueue_trial(dict(t.params), skip_if_exists=False)

    # --- one design -----------------------------------------------------------------------
    def propose(self) -> bool:
        """Ask for one design and start it (or screen it); False when none could be made."""
        n_done = len(self.trials())
        self.study.sampler = make_sampler(self.design, n_done, self.runner.capacity > 1)
        trial = self.study.ask(self.dists)
        tid = trial._trial_id
        try:
            spec = self.design.spec_for(trial.params)
            specs = self.design.seed_specs(spec)
        except SpecError as err:
            self._attrs(tid, status="invalid", reason=str(err))
            self.study.tell(trial, state=TrialState.FAIL)
            return True
        scr = screen(self.design, spec)
        self._attrs(tid, screen=scr.values, regime_lumped=scr.regime_lumped)
        if scr.reason:
            self._attrs(tid, status="screened", reason=scr.reason, values=scr.values)
            self._constraints(trial, scr.violations)
            self.study.tell(trial, state=TrialState.PRUNED)
            return True
        keys = [key_of(s) for s in specs]
        self._attrs(tid, status="running", keys=keys, name=spec.name)
        self.inflight[trial.number] = {"trial": trial, "keys": keys, "specs": specs}
        for k, s in zip(keys, specs):
            if self.store.summary(k) is not None:
                self.store.log("reused", k, trial=trial.number)
                self.reused += 1
                continue
            self.waiting.setdefault(k, []).append(trial.number)
            if k not in self.submitted:
                self.submitted.add(k)
                self.store.log("start", k, trial=trial.number)
                self.runner.submit(k, s, self.design.full_end(s))
        self._maybe_finish(trial.number)
        return True

    def _maybe_finish(self, number: int):
        job = self.inflight.get(number)
        if job is None:
            return
        if any(k in self.waiting and number in self.waiting[k] for k in job["keys"]):
            return
        del self.inflight[number]
        self._finish(job["trial"], job["keys"], job["specs"])

    def _finish(self, trial, keys, specs):
        per_seed, errors = [], []
        for k, s in zip(keys, specs):
            sm = self.store.summary(k)
            if sm is None:
                errors.append(f"point {k} failed (see failed/{k}.json)")
                continue
            per_seed.append(summary_values(sm, s))
        tid = trial._trial_id
        if errors:
            self._attrs(tid, status="failed", reason="; ".join(errors))
            self.study.tell(trial, state=TrialState.FAIL)
            self._advance()
            return
        mean, std = aggregate(per_seed)
        objs = [mean.get(k, math.nan) for k in self.design.objectives]
        violations = {c.key: c.violation(mean.get(c.key)) for c in self.design.constraints}
        missing = [k for k, v in zip(self.design.objectives, objs) if not math.isfinite(v)]
        if missing:
            self._attrs(tid, status="failed", values=mean,
                        reason=f"objective {', '.join(missing)} not in the summary")
            self.study.tell(trial, state=TrialState.FAIL)
            self._advance()
            return
        feasible = all(not (v > 0) for v in violations.values())
        self._attrs(tid, status="done", values=mean, spread=std, feasible=feasible,
                    violations=violations)
        self._constraints(trial, violations)
        self.study.tell(trial, objs)
        self._advance()

    def _advance(self):
        if self.bar is not None:
            self.bar.update(self.evaluated(), self.count("screened"))

    def collect(self):
        for key, res in self.runner.wait(self.stop):
            self.submitted.discard(key)
            spec = next((s for j in self.inflight.values() for k, s in zip(j["keys"], j["specs"])
                         if k == key), None)
            if res["status"] == "done":
                self.ran += 1
                self.store.log("done", key)
                self.store.clear_failure(key)
            else:
                self.store.log("failed", key, error=res.get("error"))
                if spec is not None:
                    self.store.record_failure(key, spec, res)
            for number in self.waiting.pop(key, []):
                self._maybe_finish(number)

    # --- the loop ---------------------------------------------------------------------------
    def run(self):
        s = self.design.search
        self.recover()
        self._advance()
        while True:
            if self.stop():
                raise KeyboardInterrupt
            started = self.evaluated() + len(self.inflight)
            screened = self.count("screened", "invalid")
            room = self.runner.capacity - self.runner.busy()
            can_ask = started < s.evaluations and screened < s.screened_cap
            if can_ask and (room > 0 or not self.inflight):
                self.propose()
                continue
            if not self.inflight and self.runner.busy() == 0:
                break
            self.collect()
        if self.count("screened", "invalid") >= s.screened_cap and self.evaluated() < s.evaluations:
            warnings.warn(f"the search stopped after {s.screened_cap} screened designs "
                          f"([search].max_screened): the constraints exclude most of the space")


def _plain(v):
    """A value Optuna stores as JSON (NaN/inf → None)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def Bar(total: int) -> CountBar:
    """The search's bar: evaluations, and the designs screened out."""
    return CountBar("design", total, "evaluations", "screened")


def run_search(design: Design, out: Path, workers: int = 2, scheduler: str | None = None,
               progress: bool = True, evaluate: EvaluateFn | None = None) -> Search:
    """Run the search into ``out`` (resuming what it holds); return the finished
    :class:`Search`. A KeyboardInterrupt leaves the study and the finished points in DIR and
    propagates."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if design.source_text:
        io.write_text(out / "design.toml", design.source_text)
    store = PointStore(out)
    with quiet_optuna():
        runner = make_runner(store, workers, scheduler, evaluate)
        try:
            ctx = Bar(design.search.evaluations) if progress else nullcontext(None)
            with stop_on_signals() as stop, ctx as bar:
                search = Search(design, out, runner, store, bar, stop)
                search.run()
                if design.search.references and evaluate is None:
                    run_references(design, store, runner, stop)
        finally:
            runner.close()
    return search


def reference_points(design: Design) -> dict:
    """The runs report.html draws beside the best design: the base's slug on a rigid target, and
    the paper's G-III preset with the base's sand width and seed."""
    base = design.base
    rigid = with_overrides(base, {"target": {"kind": "rigid"}})
    rigid = rigid.model_copy(update={"name": f"rigid target ({design.name}'s slug)"})
    g3 = with_overrides(load_preset("G-III"), {"sand": {"width": base.sand.width,
                                                        "seed": base.sand.seed}})
    g3 = g3.model_copy(update={"name": "G-III (paper)"})
    return {"rigid": rigid, "G-III": g3}


def reference_keys(design: Design, store: PointStore) -> dict:
    """{name: point key} of the reference runs that have finished."""
    keys = {n: key_of(s) for n, s in reference_points(design).items()}
    return {n: k for n, k in keys.items() if store.summary(k) is not None}


def run_references(design: Design, store: PointStore, runner, stop=lambda: False) -> None:
    """Run the reference points that have not finished (a failure is a warning)."""
    specs = reference_points(design)
    todo = {key_of(s): (n, s) for n, s in specs.items() if store.summary(key_of(s)) is None}
    for k, (n, s) in todo.items():
        store.log("start", k, reference=n)
        runner.submit(k, s)
    while runner.busy():
        for k, res in runner.wait(stop):
            store.log(res["status"], k, reference=todo.get(k, ("?",))[0])
            if res["status"] != "done":
                store.record_failure(k, todo[k][1], res)
                warnings.warn(f"reference run {todo[k][0]} failed: {res.get('error')}")


def check_workers(workers: int) -> None:
    if workers < 0:
        raise SandslugError(f"--workers {workers} must be >= 0", "workers")
