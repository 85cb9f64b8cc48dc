"""``run(spec) -> SimResult``: the one entry point the CLI and sweeps use.

It picks the scenario from what the spec's target has and what load it asks for: a pressure
pulse on an FE structure (``run.load = "pulse"``), an initial velocity of an FE structure
(``run.load = "impulse"``: a beam), the coupled simulation (discs on a target
with an FE structure: block, plate), or discs on a rigid face (a target without one).
"""

from __future__ import annotations

from .checks import check_run
from .result import Progress, SimResult
from .scenarios.coupled import run_coupled
from .scenarios.impulse import run_impulse
from .scenarios.model import build_model
from .scenarios.pulse import run_pulse_model
from .scenarios.rigid import run_rigid_target
from .spec import Spec
from .targets import require_structure


def run(spec: Spec, progress: Progress = None, out=None, frame_sink=None,
        resume: dict | None = None) -> SimResult:
    """Run ``spec``. ``out``: the run's folder (coupled runs keep their checkpoints there);
    ``frame_sink(frame, k)``: receives snapshots as they are taken; ``resume``: a checkpoint
    (``{"state", "history", "meta"}``) to continue from."""
    spec.target.require_load(spec.run.load)
    check_run(spec)
    if spec.run.load == "pulse":
        require_structure(spec.target, "[run].load = 'pulse'", "load")
        return run_pulse_model(spec, build_model(spec), progress=progress, out=out,
                               frame_sink=frame_sink, resume=resume)
    if spec.run.load == "impulse":
        return run_impulse(spec, progress=progress, out=out, frame_sink=frame_sink, resume=resume)
    if spec.target.has_structure:
        return run_coupled(spec, progress=progress, out=out, frame_sink=frame_sink, resume=resume)
    return run_rigid_target(spec, progress=progress, out=out, frame_sink=frame_sink,
                            resume=resume)
