"""``run(spec) -> SimResult``: the one entry point the CLI and sweeps use.

It picks the engine from the spec: discs on a rigid face (``sandslug.dem``), a pressure pulse on
an FE structure (``sandslug.fe``), or the coupled simulation.
"""

from __future__ import annotations

from .errors import SpecError
from .result import Progress, SimResult
from .spec import Spec


def run(spec: Spec, progress: Progress = None) -> SimResult:
    kind, load = spec.target.kind, spec.run.load
    if load == "pulse":
        if kind == "rigid":
            raise SpecError("[run].load = 'pulse' needs [target].kind = 'block' or 'plate', "
                            "got 'rigid'", "load")
        from .fe.pulse import run_pulse

        return run_pulse(spec, progress=progress)
    if kind == "rigid":
        from .dem.rigid import run_rigid_target

        return run_rigid_target(spec, progress=progress)
    try:
        from .coupled import run_coupled  # noqa: F401
    except ImportError:
        raise SpecError(f"coupled sand-on-{kind} simulations are not available in this version; "
                        "valid now: [target].kind = 'rigid', or [run].load = 'pulse'",
                        "kind") from None
    return run_coupled(spec, progress=progress)
