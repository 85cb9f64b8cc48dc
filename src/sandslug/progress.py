"""Progress for long commands, one module: the CLI, the demo, sweeps, design searches and the
studies pass these down as plain callbacks; nothing below the pipeline imports rich.

* :func:`time_bar`: over simulated time, ``progress(t, t_end)`` (seconds);
* :class:`CountBar`: over a count of finished items (sweep points, design evaluations).

Both draw nothing until the first update (so an input error found before the work starts is
never preceded by a bar). On a terminal they are rich bars; when stderr is not a terminal (a
log file, a pipe, a batch job) they print one plain line every :data:`LINE_EVERY` seconds, and
at the end.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager

LINE_EVERY = 5.0  # seconds between the plain progress lines off a terminal


def _is_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def _clock(s: float) -> str:
    s = int(s)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class _Lines:
    """Plain lines off a terminal: at most one per ``every`` seconds, and the last."""

    def __init__(self, label: str, every: float = LINE_EVERY):
        self.label, self.every = label, every
        self.t0 = time.monotonic()
        self.last = -float("inf")
        self.pending = None

    def show(self, frac: float, what: str, force: bool = False) -> None:
        now = time.monotonic()
        self.pending = (frac, what)
        if force or now - self.last >= self.every:
            self.last = now
            el = now - self.t0
            eta = f", ~{_clock(el * (1 - frac) / frac)} left" if 0 < frac < 1 else ""
            print(f"{self.label}: {what} ({100 * frac:.0f} %), {_clock(el)} elapsed{eta}",
                  file=sys.stderr, flush=True)
            self.pending = None

    def close(self) -> None:
        if self.pending is not None:
            self.show(*self.pending, force=True)


class _Bar:
    """A bar drawn at its first update (rich on a terminal, plain lines off one)."""

    def __init__(self, label: str, columns, total: float, fields: dict, preface=None):
        self.label, self.columns, self.total, self.fields = label, columns, total, fields
        self.preface = preface if preface is not None else []  # lines printed before the bar
        self.rich = None
        self.lines = None
        self.task = None

    def update(self, completed: float, what: str, **fields) -> None:
        if self.rich is None and self.lines is None:
            for line in self.preface:  # e.g. the run's estimate: only once the work starts
                print(line, file=sys.stderr, flush=True)
            if _is_terminal():
                from rich.progress import Progress

                self.rich = Progress(*self.columns(), transient=False)
                self.rich.__enter__()
                self.task = self.rich.add_task(self.label, total=self.total, **self.fields)
            else:
                self.lines = _Lines(self.label)
        if self.rich is not None:
            self.rich.update(self.task, completed=completed, **fields)
        else:
            self.lines.show(completed / self.total if self.total else 1.0, what,
                            force=completed >= self.total)

    def close(self, *exc) -> None:
        if self.rich is not None:
            self.rich.__exit__(*exc)
        elif self.lines is not None:
            self.lines.close()


def _time_columns():
    from rich.progress import BarColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return (TextColumn("[bold]{task.description}"), BarColumn(),
            TextColumn("t = {task.fields[t_us]:.2f}/{task.fields[t_end_us]:.2f} µs"),
            TimeElapsedColumn(), TimeRemainingColumn())


@contextmanager
def time_bar(label: str, preface: list | None = None):
    """A progress bar over simulated time: yields ``progress(t, t_end)`` (seconds). The lines
    of ``preface`` (a list that may still grow) go to stderr just before the bar is first
    drawn: never before an input error found while the run is set up."""
    bar = _Bar(label, _time_columns, 1.0, {"t_us": 0.0, "t_end_us": 0.0}, preface)

    def cb(t: float, t_end: float):
        frac = min(t / t_end, 1.0) if t_end > 0 else 1.0
        bar.update(frac, f"t = {t * 1e6:.4g}/{t_end * 1e6:.4g} µs", t_us=t * 1e6,
                   t_end_us=t_end * 1e6)

    try:
        yield cb
    finally:
        bar.close(*sys.exc_info())


class CountBar:
    """A bar over ``total`` items (``noun``: what is counted), with an optional second count
    (``extra``, e.g. the designs screened out). A context manager; :meth:`update` sets the
    counts, :meth:`advance` adds one."""

    def __init__(self, label: str, total: int, noun: str = "", extra: str | None = None):
        self.label, self.total, self.noun, self.extra = label, total, noun, extra
        self.done, self.n_extra = 0, 0

        def columns():
            from rich.progress import (BarColumn, MofNCompleteColumn, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)

            cols = [TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn()]
            if noun or extra:
                tail = noun + (f", {{task.fields[extra]}} {extra}" if extra else "")
                cols.append(TextColumn(tail))
            return (*cols, TimeElapsedColumn(), TimeRemainingColumn())

        self.bar = _Bar(label, columns, total, {"extra": 0})

    def update(self, done: int, extra: int = 0) -> None:
        self.done, self.n_extra = done, extra
        what = f"{done}/{self.total}" + (f" {self.noun}" if self.noun else "")
        if self.extra:
            what += f", {extra} {self.extra}"
        self.bar.update(done, what, extra=extra)

    def advance(self) -> None:
        self.update(self.done + 1, self.n_extra)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.bar.close(*exc)
        return False
