"""The pulse load's step follows the structure (scenarios.pulse.PulseStepper): a soft core
compacted past J_f stiffens (E_c/J), and the step that was stable for the crushed core is not
for the compacted one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sandslug.errors import BlowUpError
from sandslug.scenarios.pulse import SHRINK_AT, build_model, resolve_dt, run_pulse_model
from sandslug.spec import load_spec_file, with_overrides

EXAMPLE = Path(__file__).parents[1] / "examples" / "h200-plate.toml"


def _spec(**run):
    # the h200 plate (1 mm steel on 20 mm of divinycell-h200, E_t = 0) under the pulse of a
    # 600 m/s slug: p_0 = 146 MPa against σ_c = 5.4 MPa crushes the core to 0.96
    base = load_spec_file(EXAMPLE)
    return with_overrides(base, {"sand": {"width": 4e-3, "velocity": 600.0},
                                 "target": {"hardening_modulus": 0.0, "lateral_size": 4e-3},
                                 "run": {"load": "pulse", "sample_every": 20, **run}})


def test_a_compacting_core_shrinks_the_pulse_step_and_completes():
    spec = _spec()
    model = build_model(spec)
    dt0, lim0 = resolve_dt(spec, model)
    r = run_pulse_model(spec, model)
    i = r.info
    assert i["dt"] < 0.5 * dt0  # the step shrank with the compacted core's stable step
    # at every sample the step is within SHRINK_AT of the structure's stable step as it is
    assert i["dt"] <= SHRINK_AT * i["dt_fe_stable_min_seen"]
    assert i["momentum_balance_error"] < 1e-12
    eps = float(np.max(r.history["eps_c"]))
    assert 0.9 < eps < 1.0  # beyond full compaction (1 - J_f = 0.857), not through zero volume
    # the impulse applied is p_0 τ whatever the steps did (the pulse by time once they change)
    I_f = float(r.history["I_f"][-1])
    assert I_f == pytest.approx(spec.sand.p0 * spec.sand.pulse_duration, rel=1e-9)
    # the start's step held throughout (a given run.dt is kept) inverts a core element
    with pytest.raises(BlowUpError, match="inverted"):
        run_pulse_model(_spec(dt=dt0), build_model(spec))
