"""Typed errors of sandslug.

Every error a user can cause is a :class:`SandslugError`: the CLI prints its message as one
line ``error: …`` and exits with :attr:`SandslugError.exit_code` (2). A run that diverges raises
:class:`BlowUpError` (exit code 3) after keeping what it had written.
"""

from __future__ import annotations


class SandslugError(ValueError):
    """A bad input: the message names the field, the value and what would be valid."""

    exit_code = 2

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


class SpecError(SandslugError):
    """A spec (TOML file, preset or keyword arguments) that does not validate."""


class OutputError(SandslugError):
    """An output directory that cannot be written or already holds another run."""


class Terminated(KeyboardInterrupt):
    """SIGTERM outside the time loop (the CLI's handler raises it): ends the command like Ctrl-C,
    with exit code 143 (128 + SIGTERM)."""

    exit_code = 143


def signal_exit_code(signum: int | None) -> int:
    """128 + the signal's number: 130 for SIGINT (and where none is known), 143 for SIGTERM."""
    return 128 + int(signum) if signum else 130


class Interrupted(Exception):
    """A run stopped by SIGINT/SIGTERM after writing its checkpoint (where it makes them)."""

    def __init__(self, t: float, n_steps: int, path, signum: int | None = None):
        super().__init__(f"interrupted at t = {t:.6g} s (step {n_steps})")
        self.t = t
        self.n_steps = n_steps
        self.path = path  # the checkpoint written, or None
        self.exit_code = signal_exit_code(signum)
        self.history: dict = {}  # the samples taken so far (the pipeline keeps them)
        self.run_dir = None  # set by the pipeline


class BlowUpError(RuntimeError):
    """A simulation that produced NaN, an inverted element, a lost disc, …"""

    exit_code = 3
    element: int | None = None  # an FE blow-up: the inverted element (sandslug.fe.blowup)
    law: int | None = None  # and its law's id (fe.materials.KIND), for the likely cause


class Coded(str):
    """A warning as data: its message (the string itself, so it prints and compares as one) and
    a stable ``code`` that decisions read (docs/contracts.md lists the codes)."""

    code: str

    def __new__(cls, code: str, message: str):
        obj = super().__new__(cls, message)
        obj.code = code
        return obj

    def __reduce__(self):  # pickles (Dask) and copies keep the code
        return (Coded, (self.code, str(self)))


TARGET_CHECK = "target_check"  # the code of a target's check given as a plain string


def code_of(warning) -> str:
    """The code of a warning: its own (:class:`Coded`), else :data:`TARGET_CHECK`."""
    return warning.code if isinstance(warning, Coded) else TARGET_CHECK


def check_positive(name: str, value: float) -> float:
    """Raise :class:`SandslugError` unless ``value`` is a finite number > 0."""
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SandslugError(f"{name} = {value!r} is not a number; it must be > 0", name) from None
    if not math.isfinite(v) or v <= 0.0:
        raise SandslugError(f"{name} = {value!r} must be a finite number > 0", name)
    return v
