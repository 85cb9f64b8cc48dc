"""I_t^avg (paper §3.3) on signals whose answer is known."""

import numpy as np
import pytest

from sandslug.diagnostics import I_t_avg

P0 = 1.0


def _pf(t, t_load):
    return np.where(t < t_load, 1.0, 0.0)


def test_plateau_after_lift_off():
    # rises from 0 to 2 after the load ends, then stays (an unattached block bouncing off)
    t = np.linspace(0, 10, 5001)
    I = np.clip((t - 3) / 2, 0, 1) * 2.0
    avg, k, t0 = I_t_avg(t, I, _pf(t, 1.0), P0)
    assert avg == pytest.approx(2.0, rel=1e-3) and k == 0 and t0 >= 4.9


@pytest.mark.parametrize("period", [0.37, 1.0, 2.5])
def test_ten_periods_of_an_oscillation(period):
    # oscillates between 0 and 2 (an attached block): the mean is 1, whatever the phase
    t = np.linspace(0, 40, 40001)
    I = 1.0 - np.cos(2 * np.pi * (t - 1) / period) * (t > 1)
    avg, k, _ = I_t_avg(t, I, _pf(t, 1.0), P0)
    assert k == 10
    assert avg == pytest.approx(1.0, abs=2e-3)


def test_triangle_wave_with_a_transient_before():
    t = np.linspace(0, 50, 50001)
    tri = 2 * np.abs(((t / 3.0) % 1.0) - 0.5) * 2  # between 0 and 1? mean 0.5 … scaled to [0, 2]
    I = np.where(t < 5, 0.0, 0.2 + tri)
    avg, k, _ = I_t_avg(t, I, _pf(t, 2.0), P0)
    assert k == 10 and avg == pytest.approx(1.2, abs=5e-3)
