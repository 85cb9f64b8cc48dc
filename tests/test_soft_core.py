"""A soft densified core (issue 24): beyond full compaction the foam's compaction pressure
p_s = E_c (1/J − 1/J_f) keeps every core element's volume positive, whatever E_t
(sandslug.fe.constitutive.foam_overstress, docs/theory/fe.md "Full compaction")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug.errors import BlowUpError, SandslugError
from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.fe.constitutive import foam_overstress as F
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.fe.supports import make_supports

# divinycell-h200 (the core library's): 200 kg/m³, σ_c = 5.4 MPa, E_c = 310 MPa, ε_D = 0.8
RHO, EC, NU, SC, EPS_D = 200.0, 310e6, 0.25, 5.4e6, 0.8
J_F = (1.0 - EPS_D) / 1.4  # Gibson & Ashby's relative density at full compaction
H = 1e-3  # the column's thickness and width


def _foam(E_t=0.0, eta=1.0, **kw):
    return M.foam(RHO, EC, NU, SC, EPS_D, E_t, eta, **kw)


def _current_areas(mesh, x):
    t = mesh.tri
    a = x[t[:, 1]] - x[t[:, 0]]
    b = x[t[:, 2]] - x[t[:, 0]]
    return 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def test_full_compaction_defaults_to_gibson_ashby_and_is_checked():
    row = _foam().row
    assert F.compaction_volume(row) == pytest.approx(J_F, rel=1e-15)
    assert F.compaction_volume(_foam(compaction=0.1).row) == pytest.approx(0.1, rel=1e-15)
    assert F.compaction_volume(_foam(compaction=0.0).row) == 0.0  # none: the paper's law
    for bad in (0.2, 0.5, -0.1):  # at or above the densified volume 1 − ε_D, or negative
        with pytest.raises(SandslugError, match="compaction"):
            _foam(compaction=bad)
    # the pressure, its energy and its tangent (closed forms)
    J = 0.08
    p = F.compaction_pressure(EC, 1.0 / J_F, math.log(J))
    assert p == pytest.approx(EC * (1 / J - 1 / J_F), rel=1e-13)
    assert F.compaction_pressure(EC, 1.0 / J_F, math.log(0.15)) == 0.0
    U = F.compaction_energy(EC, math.log(J_F), p)
    assert U == pytest.approx(EC * (math.log(J_F / J) - 1 + J / J_F), rel=1e-12)
    mtab = M.table([_foam()])
    assert F.compaction_tangent(mtab, 0, J) == pytest.approx(EC / J)
    assert F.compaction_tangent(mtab, 0, 0.15) == 0.0


def _driven(strain, E_t=0.0, v=2.0, compaction=None, element="cst"):
    """One cell (four CSTs), sides held (uniaxial strain), the top driven down at v through the
    nominal ``strain``, dt from the current state every chunk (as the coupled stepper does)."""
    foam = _foam(E_t, compaction=compaction)
    mesh = structured_mesh(H, [Layer(H, 1, 0)], H, element=element)
    model = S.FEModel(mesh, [foam], make_supports(mesh, "attached", drive_top=-v))
    st = S.init_state(model)
    while True:
        eps = 1.0 - st.x[mesh.top_nodes, 1].mean() / H
        if eps >= strain - 1e-9:
            break
        lim = S.stable_dt(mesh, model.mtab, x=st.x, area0=st.area0, compressed=False)
        dt = min(0.5 * lim, (strain - eps) * H / v / 20 + 1e-13)
        S.step(model, st, dt, None, 20)
    return mesh, model, st


def test_a_column_crushed_past_full_compaction_with_E_t_0_carries_the_compaction_pressure():
    # E_t = 0: beyond ε_D the skeleton flows at σ_c (no hardening); below J_f the compacted
    # cell walls add p_s = E_c (1/J − 1/J_f) to every normal stress
    mesh, model, st = _driven(0.9)
    J = _current_areas(mesh, st.x) / st.area0
    assert np.all(J > 0) and J.mean() == pytest.approx(0.1, rel=2e-3)
    ps = EC * (1.0 / J.mean() - 1.0 / J_F)
    assert st.hist[:, F.H_PS] == pytest.approx(ps, rel=5e-3)
    # σ_22 = −(Y_2 + p_s); the skeleton's lateral stress stays elastic (about σ_22^s/3)
    s22 = st.sig[:, 1].mean()
    assert -s22 == pytest.approx(SC + ps, rel=5e-3)
    assert np.all(st.sig[:, 0] <= -ps)  # the lateral walls feel the compaction pressure too
    # without the compaction (the paper's law), the same column carries only σ_c
    _, _, bare = _driven(0.9, compaction=0.0)
    assert -bare.sig[:, 1].mean() == pytest.approx(SC, rel=0.02)


def test_the_driven_column_balances_its_energy_and_the_stable_dt_sees_the_stiffening():
    mesh, model, st = _driven(0.92)
    en = S.energies(model, st)
    stored = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    assert en["external_work"] > 0
    assert stored == pytest.approx(en["external_work"], rel=2e-3)
    # most of the work is the compaction pressure's, stored (elastic), not dissipated
    J = (_current_areas(mesh, st.x) / st.area0).mean()
    U = EC * (math.log(J_F / J) - 1 + J / J_F) * H * H
    assert en["elastic"] == pytest.approx(U, rel=0.02)
    # the skeleton's flow at σ_c over the nominal strain (per unit initial volume: σ_c (1 − J))
    assert en["plastic"] == pytest.approx(SC * (1 - J) * H * H, rel=0.03)
    # the critical dt of the compacted cell: its wave speed is √((M + E_c/J)/(ρ_c/J))
    lim = S.stable_dt(mesh, model.mtab, x=st.x, area0=st.area0, compressed=False)
    bare = M.table([_foam(compaction=0.0)])
    lim0 = S.stable_dt(mesh, bare, x=st.x, area0=st.area0, compressed=False)
    Mc = M.constrained_modulus(EC, NU)
    assert lim / lim0 == pytest.approx(math.sqrt(Mc / (Mc + EC / J)), rel=1e-3)


def _struck(v0, compaction=None, E_t=0.0):
    """A 1 mm steel face on one 1 mm cell of the foam, attached, sides held, the face moving
    down at v0: (the smallest J of the core's elements, the smallest mean J of the cell, the
    state, the model)."""
    mesh = structured_mesh(H, [Layer(H, 1, 0), Layer(H, 1, 1)], H)
    mats = [_foam(E_t, compaction=compaction), M.elastic(8000.0, 210e9, 0.3)]
    model = S.FEModel(mesh, mats, make_supports(mesh, "attached"))
    st = S.init_state(model)
    face = np.unique(mesh.tri[mesh.mat == 1])
    st.v[face, 1] = -v0
    model.ke0 = S.kinetic_energy(st)
    foam = np.flatnonzero(mesh.mat == 0)
    # one dt throughout (the leapfrog conserves its energy at a fixed step): half the limit of
    # the core compacted to J = 0.04, which the run must never fall below
    dt = 0.5 * 0.04 * S.stable_dt(mesh, model.mtab, compressed=False)
    jmin = jmean = 1.0
    for _ in range(4000):
        S.step(model, st, dt, None, 10)
        J = _current_areas(mesh, st.x)[foam] / st.area0[foam]
        jmin = min(jmin, float(J.min()))
        jmean = min(jmean, float((J * st.area0[foam]).sum() / st.area0[foam].sum()))
        # the stable step of the state as it is, stiffened by the compaction, stays above dt
        assert S.stable_dt(mesh, model.mtab, x=st.x, area0=st.area0, compressed=False) > dt
        if st.v[face, 1].mean() > 0.0:  # the face has stopped and rebounds
            break
    return jmin, jmean, st, model


def test_a_struck_soft_core_stops_the_face_at_positive_volume():
    # 8 kg/m² at 150 m/s: 90 kJ/m², against 4.6 kJ/m² that the 1 mm core's plateau absorbs.
    # E_t = 0 and no compaction: the face crushes the core through zero volume.
    v0 = 150.0
    with pytest.raises(BlowUpError, match="inverted"):
        _struck(v0, compaction=0.0)
    jmin, jmean, st, model = _struck(v0)
    assert 0.0 < jmin <= jmean < J_F
    # the face stops where the core has taken its kinetic energy: σ_c on the way down (about
    # σ_c ln(1/J), the plateau and the densified flow) and the compaction's energy (closed form)
    KE = model.ke0 / H  # per unit area of face (0.5 × 8000 kg/m³ × H × v0², and the nodes' foam)
    J = np.linspace(J_F * 0.999, 1e-3, 200000)
    W = SC * (1.0 - J) + EC * (np.log(J_F / J) - 1 + J / J_F)
    J_pred = J[np.searchsorted(W, KE / H)]  # the face's energy per unit volume of the core
    assert jmean == pytest.approx(J_pred, rel=0.06)
    en = S.energies(model, st)
    total = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    # nothing external (the foundation holds still): the initial kinetic energy is conserved
    assert total == pytest.approx(model.ke0, rel=2e-3)


def test_the_compaction_leaves_a_core_above_it_bit_for_bit():
    # up to J_f the law is the paper's: the same stresses and histories, to the bit
    m1, _, a = _driven(0.84)
    m2, _, b = _driven(0.84, compaction=0.0)
    assert np.all(_current_areas(m1, a.x) / a.area0 > J_F)
    assert np.array_equal(a.sig, b.sig) and np.array_equal(a.hist, b.hist)
    assert np.array_equal(a.x, b.x)


def test_the_quad_carries_the_same_compaction_and_balances_its_energy():
    # the selectively integrated quad: the same law at each Gauss point, the same energy terms
    mesh, model, st = _driven(0.9, element="quad")
    J = mesh.element_areas(st.x) / st.area0.reshape(-1, 4).sum(axis=1)
    assert np.all(J > 0)
    ps = EC * (1.0 / J.mean() - 1.0 / J_F)
    assert st.hist[:, F.H_PS] == pytest.approx(ps, rel=5e-3)
    assert -st.sig[:, 1].mean() == pytest.approx(SC + ps, rel=5e-3)
    en = S.energies(model, st)
    stored = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    assert stored == pytest.approx(en["external_work"], rel=2e-3)
    assert S.elastic_energy(model, st) == pytest.approx(
        EC * (math.log(J_F / J.mean()) - 1 + J.mean() / J_F) * H * H, rel=0.02)


@pytest.mark.slow
def test_the_designers_h200_plate_completes_for_every_E_t_in_order():
    # issue 24: 1 mm steel on 20 mm of divinycell-h200, a 30 mm slug at 300 m/s (a 4 mm slug
    # here, for time). E_t = 0.1 E_c used to invert a core element; now every E_t completes, no
    # core element below zero volume, and a softer densified core crushes further
    from pathlib import Path

    from sandslug.scenarios.coupled import run_coupled
    from sandslug.spec import load_spec_file, with_overrides

    base = load_spec_file(Path(__file__).parents[1] / "examples" / "h200-plate.toml")
    eps = {}
    for E_t in (0.0, 31e6, 155e6, None):
        s = with_overrides(base, {"sand": {"width": 4e-3}, "target": {"hardening_modulus": E_t}})
        r = run_coupled(s)  # no BlowUpError
        assert r.info["momentum_balance_error"] < 1e-9
        eps[E_t] = float(np.max(r.history["eps_c"]))
        assert 1 - (1 - EPS_D) / 1.4 - 0.01 < eps[E_t] < 0.93  # stopped near full compaction
    assert eps[0.0] >= eps[31e6] >= eps[155e6] >= eps[None], eps
