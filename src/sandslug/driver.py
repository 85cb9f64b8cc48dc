"""The time loop shared by every engine: chunks of steps, samples, checkpoints, signals.

An engine exposes a :class:`Stepper` — plain arrays advanced by compiled kernels — and
:func:`drive` does everything around it, outside the kernels:

* history samples at fixed times k Δt_s (the first step boundary at or after each), so a resumed
  run samples at exactly the same steps as an uninterrupted one;
* a checkpoint (``DIR/checkpoints/checkpoint.npz``: the stepper's state arrays and the history so
  far, written atomically) every ``checkpoint_every`` steps, and on SIGINT / SIGTERM, after which
  :class:`Interrupted` is raised; :func:`resume_state` reads it back;
* blow-up checks (the stepper's ``check``) at every sample, raising
  :class:`~sandslug.errors.BlowUpError` with the history so far attached;
* ``progress(t, t_end)`` between chunks; frames at evenly spaced times.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager
from pathlib import Path
from typing import Protocol

import numpy as np

from .errors import BlowUpError, Interrupted  # noqa: F401  (Interrupted: re-exported)
from .io import atomic_path
from .result import Frame, Progress, SimResult

CHECKPOINT = "checkpoint.npz"


class Stepper(Protocol):
    t: float
    n_steps: int
    dt: float

    def advance(self, n_max: int, t_stop: float) -> None: ...  # steps until n_max or t >= t_stop

    def sample(self) -> dict: ...  # one history row, SI

    def state(self) -> dict: ...  # arrays that continue the run bit for bit

    def restore(self, state: dict) -> None: ...

    def finished(self) -> bool: ...  # nothing more can happen

    def check(self) -> None: ...  # raise BlowUpError naming what, where, when

    def frame(self) -> Frame: ...

    def info(self) -> dict: ...


@contextmanager
def signal_flag():
    """Turn SIGINT and SIGTERM into a flag (``flag["sig"]``: the signal's number, or None) that
    the loop checks between its steps, instead of an exception raised wherever Python is (the
    time loop here, the design search's loop). Not the main thread (a Dask worker): signals
    are left alone."""
    flag = {"sig": None}

    def handler(signum, frame):
        flag["sig"] = signum

    old = {}
    for s in (signal.SIGINT, signal.SIGTERM):
        try:
            old[s] = signal.signal(s, handler)
        except ValueError:  # not the main thread (e.g. a Dask worker): leave signals alone
            pass
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def write_checkpoint(path: Path, stepper: Stepper, history: dict, n_frames: int) -> None:
    st = {f"state__{k}": np.asarray(v) for k, v in stepper.state().items()}
    hi = {f"history__{k}": np.asarray(v, dtype=float) for k, v in history.items()}
    meta = {"meta__n_steps": np.int64(stepper.n_steps), "meta__t": np.float64(stepper.t),
            "meta__n_frames": np.int64(n_frames)}
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **st, **hi, **meta)


def resume_state(path: Path) -> tuple[dict, dict, dict]:
    """(state, history, meta) of a checkpoint file."""
    with np.load(path, allow_pickle=False) as z:
        st = {k[7:]: z[k] for k in z.files if k.startswith("state__")}
        hi = {k[9:]: list(z[k]) for k in z.files if k.startswith("history__")}
        meta = {k[6:]: z[k].item() for k in z.files if k.startswith("meta__")}
    return st, hi, meta


def drive(stepper: Stepper, t_end: float, sample_dt: float, progress: Progress = None,
          checkpoint_dir: Path | None = None, checkpoint_every: int | None = None,
          n_frames: int = 0, history: dict | None = None, frames_done: int = 0,
          frame_sink=None) -> SimResult:
    """Advance ``stepper`` to ``t_end`` (or until it is finished); see the module docstring.

    Samples are taken at the first step boundary at or after each t_k = k ``sample_dt`` (a
    stepper may change its dt during the run); ``checkpoint_every`` counts steps.
    ``frame_sink(frame, k)`` receives the k-th of ``n_frames`` snapshots (evenly spaced in time)
    as it is taken, so a long run's frames are on disk before it ends; without it they are
    returned in the result.
    """
    hist: dict = {k: list(v) for k, v in (history or {}).items()}
    frames: list[Frame] = []
    frame_times = ([k * t_end / max(n_frames - 1, 1) for k in range(n_frames)] if n_frames else [])
    ckpt = Path(checkpoint_dir) / CHECKPOINT if checkpoint_dir is not None else None
    eps_t = 1e-9 * sample_dt
    n_samples = int(np.ceil(t_end / sample_dt - 1e-9))

    def record():
        row = stepper.sample()
        for k, v in row.items():
            hist.setdefault(k, []).append(float(v))

    def take_frame():
        nonlocal frames_done
        fr = stepper.frame()
        if frame_sink is not None:
            frame_sink(fr, frames_done)
        else:
            frames.append(fr)
        frames_done += 1

    if stepper.n_steps == 0 and not hist:
        record()
    k_sample = len(hist.get("t", [0.0]))  # index of the next sample time
    while frames_done < len(frame_times) and frame_times[frames_done] <= stepper.t + eps_t:
        take_frame()
    stopped_early = False
    with signal_flag() as flag:
        while k_sample <= n_samples:
            t_next = min(k_sample * sample_dt, t_end)
            if frames_done < len(frame_times):
                t_next = min(t_next, frame_times[frames_done])
            n_max = (checkpoint_every - stepper.n_steps % checkpoint_every
                     if checkpoint_every else 1 << 62)
            try:
                stepper.advance(n_max, t_next - eps_t)
            except BlowUpError as err:  # inside a kernel (e.g. an inverted element)
                err.history = hist
                raise
            if stepper.t >= min(k_sample * sample_dt, t_end) - eps_t:
                try:
                    stepper.check()
                except BlowUpError as err:
                    err.history = hist
                    raise
                record()
                k_sample += 1
                if stepper.finished():
                    stopped_early = k_sample <= n_samples
                    while frames_done < len(frame_times):
                        take_frame()
                    break
            while frames_done < len(frame_times) and stepper.t >= frame_times[frames_done] - eps_t:
                take_frame()
            if ckpt is not None and checkpoint_every and stepper.n_steps % checkpoint_every == 0:
                write_checkpoint(ckpt, stepper, hist, frames_done)
            if progress is not None:
                progress(stepper.t, t_end)
            if flag["sig"] is not None:
                if ckpt is not None:
                    write_checkpoint(ckpt, stepper, hist, frames_done)
                err = Interrupted(stepper.t, stepper.n_steps, ckpt, flag["sig"])
                err.history = hist
                raise err
    if progress is not None:  # done (also when it stopped early); never backwards
        progress(max(stepper.t, t_end), t_end)
    res = SimResult({k: np.asarray(v) for k, v in hist.items()}, stepper.info(), frames,
                    stopped_early)
    res.info.setdefault("n_steps", stepper.n_steps)
    res.info.setdefault("dt", stepper.dt)
    return res


def run_spec_stepper(stepper: Stepper, spec, t_end: float, sample_dt: float,
                     progress: Progress = None, out=None, frame_sink=None,
                     resume: dict | None = None) -> SimResult:
    """:func:`drive` with what a spec asks for: checkpoints under ``out/checkpoints`` every
    ``run.checkpoint_every`` steps, ``run.frames`` snapshots, and a ``resume`` checkpoint
    (``{"state", "history", "meta"}``) to start from."""
    history, frames_done = None, 0
    if resume is not None:
        stepper.restore(resume["state"])
        history, frames_done = resume["history"], int(resume["meta"].get("n_frames", 0))
    ck = None
    if out is not None and spec.run.checkpoint_every:
        ck = Path(out) / "checkpoints"
        ck.mkdir(parents=True, exist_ok=True)
    return drive(stepper, t_end, sample_dt, progress=progress, checkpoint_dir=ck,
                 checkpoint_every=spec.run.checkpoint_every, n_frames=int(spec.run.frames or 0),
                 history=history, frames_done=frames_done, frame_sink=frame_sink)
