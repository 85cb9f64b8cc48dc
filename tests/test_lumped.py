"""The lumped-parameter model (§2) against its exact results (paper-notes §2)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sandslug import params as P
from sandslug.errors import SandslugError
from sandslug.lumped import regime_map, solve, solve_dimensional

ES = 1.0 - 0.2 / 0.9


@pytest.mark.parametrize("sigma_bar", [0.2, 0.35, 0.5, 0.8])
def test_regime_III_ends_at_eps_s_over_sigma_bar(sigma_bar):
    # total momentum is I_0 − σ_c t while the core crushes, so the core stops at t = I_0/σ_c
    r = solve(sigma_bar, 1.0)
    assert r.regime == "III"
    assert r.t_bar_end == pytest.approx(ES / sigma_bar, rel=1e-9)


def _closed_form_arrest(g, v1, sf1):
    """ε_c^max/ε_D from the state at event (ii) (paper-notes §2), in normalised units."""
    M1 = g.m_bar + g.psi * g.m_bar + g.H_bar * sf1
    kb = g.sigma_bar * g.psi * g.m_bar * g.eps_D / (g.eps_s * g.H_bar)
    Mstop = M1 * math.sqrt(1.0 + v1 * v1 / kb)
    return (sf1 + (Mstop - M1) / g.H_bar) * g.H_bar


@pytest.mark.parametrize("sigma_bar,H_bar", [(0.35, 1.0), (0.6, 0.3), (0.2, 0.2), (0.9, 5.0)])
def test_regime_III_compression_matches_closed_form_arrest(sigma_bar, H_bar):
    r = solve(sigma_bar, H_bar)
    assert r.regime == "III"
    # state at event (ii) read off the history of the point solver
    k = np.searchsorted(r.t_bar, r.t_bar_sand_densified)
    v1 = r.v_bar_sand_densified
    sf1 = np.interp(r.t_bar_sand_densified, r.t_bar, r.eps_c_over_eps_D) / H_bar
    assert 0 < k < len(r.t_bar)
    expected = _closed_form_arrest(r.groups, v1, sf1)
    assert r.eps_c_max_over_eps_D == pytest.approx(expected, rel=1e-6)


def test_reference_geometries_fall_in_their_regimes():
    for name, g in P.REFERENCE_GEOMETRIES.items():
        assert solve(**g).regime == name.split("-")[1]


def test_G_III_compression_and_slap_times():
    assert solve(0.35, 1.0).eps_c_max_over_eps_D == pytest.approx(0.34, abs=0.01)
    g1 = solve(0.10, 35.0)  # slap at t̄ ≈ 0.3 (§3.4)
    assert 0.25 < g1.t_bar_core_densified < 0.36
    g2 = solve(0.05, 1.0)  # slug densifies at t̄ ≈ 1, slap at t̄ ≈ 3
    assert 0.9 < g2.t_bar_sand_densified < 1.1
    assert 2.7 < g2.t_bar_core_densified < 3.6


@pytest.mark.parametrize("name", list(P.REFERENCE_GEOMETRIES))
def test_transmitted_momentum_is_I0(name):
    # built from the foundation's impulses: equals I_0 only if the phases conserve momentum
    r = solve(**P.REFERENCE_GEOMETRIES[name])
    assert r.I_t_over_I0 == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("sigma_bar", [1.0, 1.5, 10.0])
def test_no_shock_when_sigma_bar_at_least_one(sigma_bar):
    r = solve(sigma_bar, 1.0)
    assert r.regime == "IV" and r.eps_c_max_over_eps_D == 0.0
    assert r.t_bar_sand_densified == pytest.approx(ES)  # C4
    assert solve(0.999, 1.0).regime != "IV"


def test_psi_10_has_more_regime_I():
    s = np.logspace(-2, 1, 60)
    h = np.logspace(-1, 2, 60)
    a = (regime_map(s, h, psi=0.7)["regime"] == 1).mean()
    b = (regime_map(s, h, psi=10.0)["regime"] == 1).mean()
    assert b > a + 0.1


def test_steep_rise_at_H_bar_10():
    # "the transition from no compression to full compression occurs rather abruptly when σ̄_c
    # decreases from 1 to 0.8 for H̄ = 10": ours spans 1 → 0.65 (docs/validation.md)
    e = regime_map(np.array([0.6, 0.99]), np.array([10.0]))["eps_c_max_over_eps_D"].values[0]
    assert e[0] == 1.0 and e[1] < 0.05
    # ... and is much more gradual at low H̄: still below 10 % at σ̄_c = 0.3 for H̄ = 0.2
    e02 = regime_map(np.array([0.3, 0.6]), np.array([0.2]))["eps_c_max_over_eps_D"].values[0]
    assert 0.0 < e02[1] < e02[0] < 0.1


groups = st.fixed_dictionaries({
    "sigma_bar": st.floats(0.01, 1.5),
    "H_bar": st.floats(0.1, 60.0),
    "psi": st.floats(0.2, 12.0),
    "m_bar": st.floats(0.3, 3.0),
    "rho_bar": st.floats(0.05, 0.5),
    "eps_D": st.floats(0.5, 0.9),
})


@settings(max_examples=25, deadline=None)
@given(g=groups, v0=st.floats(50, 2000), rho_s=st.floats(1000, 8000), m_f=st.floats(1, 50))
def test_dimensional_and_normalised_forms_agree(g, v0, rho_s, m_f):
    r = solve(**g)
    d = P.to_dimensional(P.Groups(**g), v0=v0, rho_s=rho_s, m_f=m_f)
    rd = solve_dimensional(d.m_f, d.rho_c, d.c, d.sigma_c, d.H, d.v0, d.rho_bar, d.rho_s,
                           d.eps_D, d.rho_max).normalised()
    assert rd["regime"] == r.regime
    assert rd["eps_c_max_over_eps_D"] == pytest.approx(r.eps_c_max_over_eps_D, abs=1e-7)
    assert rd["t_bar_end"] == pytest.approx(r.t_bar_end, rel=1e-6, abs=1e-9)
    assert rd["t_bar_sand_densified"] == pytest.approx(r.t_bar_sand_densified, rel=1e-6)
    assert rd["I_t_over_I0"] == pytest.approx(1.0, abs=1e-7)


@settings(max_examples=15, deadline=None)
@given(g=groups, scale_L=st.floats(0.01, 100), scale_T=st.floats(0.01, 100),
       scale_M=st.floats(0.01, 100))
def test_consistent_scaling_leaves_the_answer_unchanged(g, scale_L, scale_T, scale_M):
    # scale length, time and mass units: every normalised output must be invariant
    d = P.to_dimensional(P.Groups(**g))
    L, T, M = scale_L, scale_T, scale_M
    a = solve_dimensional(d.m_f, d.rho_c, d.c, d.sigma_c, d.H, d.v0, d.rho_bar, d.rho_s,
                          d.eps_D).normalised()
    b = solve_dimensional(d.m_f * M / L**2, d.rho_c * M / L**3, d.c * L,
                          d.sigma_c * M / (L * T**2), d.H * L, d.v0 * L / T, d.rho_bar,
                          d.rho_s * M / L**3, d.eps_D).normalised()
    assert a["regime"] == b["regime"]
    for k in ("eps_c_max_over_eps_D", "t_bar_end", "t_bar_sand_densified", "I_t_over_I0"):
        assert b[k] == pytest.approx(a[k], rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("psi", [0.7, 10.0])
def test_regime_map_agrees_with_point_solver(psi):
    rng = np.random.default_rng(7)
    s = 10 ** rng.uniform(-2, 0.3, 40)
    h = 10 ** rng.uniform(-1, 2, 40)
    ds = regime_map(np.sort(s), np.sort(h), psi=psi)
    for i, hb in enumerate(ds.H_bar.values[::4]):
        for j, sb in enumerate(ds.sigma_bar.values[::3]):
            r = solve(sb, hb, psi=psi)
            cell = ds.sel(H_bar=hb, sigma_bar=sb)
            assert int(cell.regime) == r.regime_number
            assert float(cell.eps_c_max_over_eps_D) == pytest.approx(r.eps_c_max_over_eps_D,
                                                                     abs=1e-3)
            assert float(cell.t_bar_sand_densified) == pytest.approx(r.t_bar_sand_densified,
                                                                     rel=1e-4)
    assert np.allclose(ds.I_t_over_I0.values, 1.0, atol=1e-6)


@pytest.mark.parametrize("kw,field", [
    ({"sigma_bar": -0.1}, "sigma_bar"), ({"H_bar": 0.0}, "H_bar"), ({"H_bar": -2}, "H_bar"),
    ({"rho_bar": 0.9}, "rho_bar"), ({"psi": 0}, "psi"), ({"eps_D": 1.2}, "eps_D"),
    ({"sigma_bar": float("nan")}, "sigma_bar"),
])
def test_bad_groups_raise_typed_errors(kw, field):
    args = {"sigma_bar": 0.3, "H_bar": 1.0, **kw}
    with pytest.raises(SandslugError) as ei:
        solve(**args)
    assert ei.value.field == field and field in str(ei.value)


def test_a_core_a_hair_weaker_than_p0_is_arrested_not_pulled_back():
    # sigma_bar = 1 - 1 ulp through dimensional units (hypothesis found it: T scaled by
    # 0.01171875): phase A ends with the face at -5e-10 m/s, round-off, and phase B used to run
    # the face backwards (eps_c = -2 eps_D, I_t = 3.12 I_0). The limit sigma_bar -> 1- is regime
    # III with no crush and I_t = I_0, continuous with regime IV at sigma_bar = 1
    d = P.to_dimensional(P.Groups(sigma_bar=1.0, H_bar=1.0, psi=1.0, m_bar=1.0, rho_bar=0.5,
                                  eps_D=0.5))
    T = 0.01171875
    r = solve_dimensional(d.m_f, d.rho_c, d.c, d.sigma_c / T**2, d.H, d.v0 / T, d.rho_bar,
                          d.rho_s, d.eps_D).normalised()
    assert r["regime"] in ("III", "IV")
    assert r["eps_c_max_over_eps_D"] == pytest.approx(0.0, abs=1e-9)
    assert r["I_t_over_I0"] == pytest.approx(1.0, rel=1e-9)
