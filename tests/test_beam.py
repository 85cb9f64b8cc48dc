"""Clamped and simply supported beams (issue 14): the target kind, the impulse load, the
Euler–Bernoulli frequency, the momentum and energy ledgers, and a beam struck by sand.

The slower checks (Jones' rigid-plastic deflections, the sandwich's three stages, the stiff beam's
rigid-target limit) are in docs/validation_beams.md, produced by benchmarks/beam_validation.py;
the fast ones here.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from sandslug import spec as S
from sandslug.errors import SandslugError, SpecError
from sandslug.fe import solver as FS
from sandslug.deflection import ringing_frequency
from sandslug.lumped import beams as B
from sandslug.run import run
from sandslug.scenarios.model import build_model

E, NU, RHO = 210e9, 0.3, 8000.0


def impulse(span=0.2, h=5e-3, v=1.0, support="clamped", t_end=None, **target):
    sp = S.load_preset("beam-impulse")
    over = {"target": {"span": span, "face_thickness": h, "initial_velocity": v,
                       "support": support, **target}}
    if t_end is not None:
        over["run"] = {"t_end": t_end}
    return S.with_overrides(sp, over)


def model_mass(model, mask):
    return float(FS.init_state(model).m[mask].sum())



# ------------------------------------------------------------------------------------------
# the spec
# ------------------------------------------------------------------------------------------


def test_preset_and_dimensions():
    sp = S.load_preset("beam-impulse")
    t = sp.target
    assert t.kind == "beam" and t.support == "clamped" and sp.run.load == "impulse"
    assert t.areal_mass(sp.sand) == pytest.approx(RHO * 5e-3)
    # the sandwich's bending stiffness: faces about the centroid (parallel axes)
    sw = S.load_preset("clamped-sandwich").target
    hf, c = 1e-3, 10e-3
    Ep = E / (1 - NU ** 2)
    d = 0.5 * (c + hf)
    assert sw.bending_stiffness() == pytest.approx(Ep * 2 * (hf ** 3 / 12 + hf * d ** 2))
    assert sw.areal_mass(None) == pytest.approx(RHO * 2e-3 + 230.0 * 10e-3)


@pytest.mark.parametrize("over, words", [
    ({"target": {"core_density": 100.0}}, "core_thickness"),
    ({"target": {"core_thickness": 0.01}}, "core_density"),
    ({"run": {"t_end_bar": 1.0}}, "not both"),
    ({"target": {"support": "pinned"}}, "clamped"),
    ({"target": {"impulse_on": "front_face"}}, "sandwich"),
])
def test_bad_specs_name_the_value(over, words):
    with pytest.raises(SpecError, match=words):
        S.with_overrides(S.load_preset("beam-impulse"), over)


def test_slug_must_fit_on_the_span():
    sp = S.with_overrides(S.load_preset("clamped-monolithic"), {"sand": {"offset": 0.045}})
    with pytest.raises(SandslugError, match="does not fit on the span"):
        sp.target.checks(sp.sand)


def test_clamped_and_simple_supports_hold_the_right_dofs():
    sp = impulse()
    m = build_model(sp)
    mesh, fx = m.mesh, m.supports.fixed
    ends = np.concatenate([mesh.left_nodes, mesh.right_nodes])
    assert fx[ends].all() and fx.sum() == 2 * len(ends)
    m = build_model(impulse(support="simple"))
    fx = m.supports.fixed
    assert fx[ends, 1].all() and fx[:, 1].sum() == len(ends)
    assert fx[:, 0].sum() == 2  # one pin on the mid-plane at each end
    pins = np.flatnonzero(fx[:, 0])
    assert np.allclose(m.mesh.x[pins, 1], 2.5e-3)


# ------------------------------------------------------------------------------------------
# the impulse load: frequency, ledgers
# ------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def ringing(v, support):
    """beam-impulse at v (m/s) on ``support`` (elastic): its spec and result (run once)."""
    sp = impulse(v=v, support=support, t_end=4.2e-3 if support == "clamped" else 8.5e-3)
    return sp, run(sp)


@pytest.mark.parametrize("support", ["clamped", "simple"])
def test_elastic_beam_rings_at_the_euler_bernoulli_frequency(support):
    """beam-impulse at 0.1 m/s (linear: mid-span amplitude h/70), elastic: f_1 of the mid-span
    deflection within 1.5 % of Euler–Bernoulli's (690 Hz clamped, 304 Hz simple for ℓ = 0.2 m,
    h = 5 mm); the 6-row SRI quads ring 0.5 % (clamped) and 0.7 % (simple) low in these windows,
    the issue asks for 5 %."""
    sp, res = ringing(0.1, support)
    h = res.history
    f_eb = B.euler_bernoulli_frequency(E, NU, RHO, 5e-3, 0.2, 1, support)
    assert sp.target.frequency() == pytest.approx(f_eb, rel=1e-12)
    if support == "clamped":
        assert f_eb == pytest.approx(690.0, rel=2e-3)
    f = ringing_frequency(h["t"], h["w_mid"])
    assert f == pytest.approx(f_eb, rel=0.015)
    assert f < f_eb  # the element is soft in bending (docs/theory/fe.md), never stiff
    # momentum: beam + supports = the initial momentum (held dofs book their reactions)
    assert res.info["momentum_balance_error"] < 1e-9
    # energy: kinetic + elastic stays the initial kinetic energy (no dissipation)
    assert res.info["energy_balance_error"] < 5e-3
    assert np.abs(h["plastic"]).max() == 0.0


def test_simply_supported_beam_stiffens_by_its_membrane_force():
    """At 1 m/s the simple beam (ends pinned at mid-thickness: immovable) rings at amplitude
    a ≈ 0.69 mm = 0.14 h and its axis stretches: f rises above the 0.1 m/s beam's by Duffing's
    9a²/(8h²) ≈ 2.2 % (lumped.beams.membrane_frequency_shift), within 20 %."""
    f = {}
    amp = {}
    for v in (0.1, 1.0):
        h = ringing(v, "simple")[1].history
        f[v] = ringing_frequency(h["t"], h["w_mid"])
        amp[v] = float(np.abs(h["w_mid"]).max())
    shift = f[1.0] / f[0.1] - 1.0
    assert shift == pytest.approx(B.membrane_frequency_shift(amp[1.0], 5e-3), rel=0.2)
    assert B.membrane_frequency_shift(amp[0.1], 5e-3) < 3e-4  # the 0.1 m/s beam is linear


def test_supports_take_the_beams_momentum_back_and_forth():
    """The elastic beam's momentum oscillates; what it loses the supports receive: I_t(t)
    + P_s(t) = the initial momentum per unit span at every sample."""
    sp = impulse(v=2.0, t_end=2e-3)
    model = build_model(sp)
    h = run(sp).history
    held = model.supports.fixed[:, 1] != 0  # the end faces' nodes never move
    I0 = 2.0 * model_mass(model, ~held) / 0.2
    assert h["P_s"][0] == pytest.approx(I0, rel=1e-12)
    assert np.allclose(h["I_t"] + h["P_s"], I0, rtol=0, atol=1e-9 * I0)
    assert h["I_t"].max() > 0.9 * I0  # the first quarter period hands it all to the supports


# ------------------------------------------------------------------------------------------
# a beam struck by sand
# ------------------------------------------------------------------------------------------


def small_struck_beam(**target):
    """A 30 mm clamped steel beam (1 mm, J2) under a 5 mm × 5 mm slug at 300 m/s, off-centre."""
    sp = S.load_preset("clamped-monolithic")
    return S.with_overrides(sp, {
        "sand": {"width": 5e-3, "height": 5e-3, "velocity": 300.0, "offset": 2e-3},
        "target": {"span": 0.03, "face_thickness": 1e-3, "face_layers": 4, **target}})


@pytest.fixture(scope="module")
def struck(tmp_path_factory):
    from sandslug.pipeline import simulate_to
    sp = small_struck_beam()
    out = tmp_path_factory.mktemp("beam") / "run"
    summary = simulate_to(out, sp)
    return sp, out, summary


def test_sand_on_a_beam_conserves_momentum_and_deflects_it(struck):
    sp, out, s = struck
    # discs + beam + supports (and walls: none) = the slug's momentum, at every sample
    assert s["momentum_balance_error"] < 1e-9
    assert s["w_max"] > 0 and s["w_final"] > 0 and s["w_final"] <= s["w_max"] * (1 + 1e-9)
    # the supports end up with about the slug's momentum: what the sand kept upwards (rebound)
    # is the difference, a few per cent
    assert 0.8 < s["I_t_avg_over_I0"] < 1.3
    assert s["n_elements"] > 0 and s["regime"] is None  # Fig. 5's regimes are the plates'
    assert "w_max" in s["units"] and s["units"]["w_max"] == "m"
    assert (out / "history.png").exists()


def test_beam_history_has_the_deflections(struck):
    sp, out, s = struck
    cols = (out / "history.csv").read_text().splitlines()[0].split(",")
    for c in ("w_mid", "w_front", "I_t", "p_f", "momentum_discs"):
        assert c in cols
