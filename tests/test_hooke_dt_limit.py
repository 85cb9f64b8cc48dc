"""The Hooke law's velocity-Verlet stability limit (dem.laws.hooke.verlet_dt_limit), the one
formula behind checks.dem_dt_limit: an undamped contact stepped just below 2/ω stays bounded,
just above it grows without bound."""

from __future__ import annotations

from sandslug import checks
from sandslug.dem.laws import hooke
from sandslug.spec import load_preset


def _amplitude_after(kn, m, dt, n=4000):
    """max |δ| of m δ̈ = −K_n δ by velocity Verlet from δ = 1, δ̇ = 0."""
    x, v, a = 1.0, 0.0, -kn / m
    peak = 1.0
    for _ in range(n):
        v += 0.5 * dt * a
        x += dt * v
        a = -kn * x / m
        v += 0.5 * dt * a
        peak = max(peak, abs(x))
    return peak


def test_verlet_dt_limit_is_where_the_oscillator_turns_unstable():
    kn, m = 7.3e6, 2.6e-7
    lim = hooke.verlet_dt_limit(kn, m)
    assert _amplitude_after(kn, m, 0.99 * lim) < 10.0
    assert _amplitude_after(kn, m, 1.01 * lim) > 1e6


def test_the_discs_dt_limit_is_the_laws_for_the_pair():
    s = load_preset("G-III").sand
    assert checks.dem_dt_limit(load_preset("G-III")) == hooke.verlet_dt_limit(
        s.normal_stiffness(), s.particle_mass / 2.0)
