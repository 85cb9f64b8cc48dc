"""The time loop shared by every engine: chunks of steps, samples, checkpoints, signals.

An engine exposes a :class:`Stepper` — plain arrays advanced by compiled kernels — and
:func:`drive` does everything around it, outside the kernels:

* history samples every ``sample_every`` steps counted from step 0 (so a resumed run samples at
  exactly the same steps as an uninterrupted one);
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

from .errors import BlowUpError
from .io import atomic_path
from .result import Frame, Progress, SimResult

CHECKPOINT = "checkpoint.npz"


class Stepper(Protocol):
    t: float
    n_steps: int
    dt: float

    def advance(self, n: int) -> None: ...  # n explicit steps, no I/O

    def sample(self) -> dict: ...  # one history row, SI

    def state(self) -> dict: ...  # arrays that continue the run bit for bit

    def restore(self, state: dict) -> None: ...

    def finished(self) -> bool: ...  # nothing more can happen

    def check(self) -> None: ...  # raise BlowUpError naming what, where, when

    def frame(self) -> Frame: ...

    def info(self) -> dict: ...


class Interrupted(Exception):
    """A run stopped by SIGINT/SIGTERM after writing its checkpoint."""

    exit_code = 130

    def __init__(self, t: float, n_steps: int, path: Path | None):
        where = f"; checkpoint {path}" if path else ""
        super().__init__(f"interrupted at t = {t:.6g} s (step {n_steps}){where}")
        self.path = path


@contextmanager
def _signals():
    """Turn SIGTERM (and SIGINT) into a flag checked between chunks."""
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


def drive(stepper: Stepper, t_end: float, sample_every: int, progress: Progress = None,
          checkpoint_dir: Path | None = None, checkpoint_every: int | None = None,
          n_frames: int = 0, history: dict | None = None, frames_done: int = 0,
          frame_sink=None) -> SimResult:
    """Advance ``stepper`` to ``t_end`` (or until it is finished); see the module docstring.

    ``frame_sink(frame, k)`` receives the k-th of ``n_frames`` snapshots as it is taken (so a
    long run's frames are on disk before it ends); without it they are returned in the result.
    """
    n_total = int(np.ceil(t_end / stepper.dt - 1e-9))
    hist: dict = {k: list(v) for k, v in (history or {}).items()}
    frames: list[Frame] = []
    frame_steps = ([int(round(k * n_total / max(n_frames - 1, 1))) for k in range(n_frames)]
                   if n_frames else [])
    ckpt = Path(checkpoint_dir) / CHECKPOINT if checkpoint_dir is not None else None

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
    if frame_steps and frames_done == 0 and stepper.n_steps == 0:
        take_frame()
    stopped_early = False
    with _signals() as flag:
        while stepper.n_steps < n_total:
            # the next stop: a sample, a checkpoint, a frame or the end
            nxt = min(n_total, (stepper.n_steps // sample_every + 1) * sample_every)
            if checkpoint_every:
                nxt = min(nxt, (stepper.n_steps // checkpoint_every + 1) * checkpoint_every)
            if frames_done < len(frame_steps):
                nxt = min(nxt, max(frame_steps[frames_done], stepper.n_steps + 1))
            stepper.advance(nxt - stepper.n_steps)
            n = stepper.n_steps
            if n % sample_every == 0 or n == n_total:
                try:
                    stepper.check()
                except BlowUpError as err:
                    err.history = hist
                    raise
                record()
                if stepper.finished():
                    stopped_early = n < n_total
                    if frames_done < len(frame_steps):
                        take_frame()
                    break
            if frames_done < len(frame_steps) and n >= frame_steps[frames_done]:
                take_frame()
            if ckpt is not None and checkpoint_every and n % checkpoint_every == 0:
                write_checkpoint(ckpt, stepper, hist, frames_done)
            if progress is not None:
                progress(stepper.t, t_end)
            if flag["sig"] is not None:
                if ckpt is not None:
                    write_checkpoint(ckpt, stepper, hist, frames_done)
                raise Interrupted(stepper.t, stepper.n_steps, ckpt)
    if progress is not None:
        progress(t_end, t_end)
    res = SimResult({k: np.asarray(v) for k, v in hist.items()}, stepper.info(), frames,
                    stopped_early)
    res.info.setdefault("n_steps", stepper.n_steps)
    res.info.setdefault("dt", stepper.dt)
    return res
