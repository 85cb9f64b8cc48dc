"""The 3D foam's full compaction (issue 23; the 2D law's of issue 24): below the relative volume
J_f the compacted cell walls carry p_s = E_c (1/J − 1/J_f) beside the skeleton, so a struck
soft core stops its face at a positive volume (sandslug.fe.laws3d, docs/theory/fe3d.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug.errors import BlowUpError
from sandslug.fe import materials as M
from sandslug.fe import solver3d as S3
from sandslug.fe.laws3d import H3_PS
from sandslug.fe.mesh import Layer
from sandslug.fe.mesh3d import Mesh3D

# divinycell-h200 (as tests/test_soft_core.py): 200 kg/m³, σ_c = 5.4 MPa, E_c = 310 MPa, ε_D = 0.8
RHO, EC, NU, SC, EPS_D = 200.0, 310e6, 0.25, 5.4e6, 0.8
J_F = (1.0 - EPS_D) / 1.4
H = 1e-3
SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float) * H


def _foam(E_t=0.0, compaction=None):
    return M.foam(RHO, EC, NU, SC, EPS_D, E_t, 1.0, compaction=compaction)


def _column(mats):
    """len(mats) cubes of side H stacked in x_3 (material i in cube i), every node held in
    x_1 and x_2 (uniaxial strain), the bottom held in x_3."""
    n = len(mats)
    x = np.array([[a, b, H * lev] for lev in range(n + 1) for a, b in SQUARE])
    hexes = np.array([np.r_[4 * i:4 * i + 8] for i in range(n)])
    mesh = Mesh3D(x=x, hexes=hexes, mat=np.arange(n), layers=[Layer(H, 1, i) for i in range(n)],
                  shape="square", size=H, symmetry="full", n_plan=4,
                  levels=H * np.arange(n + 1.0))
    model = S3.FE3Model(mesh, mats, S3.Supports3D.free(len(x)))
    model.supports.hold(np.arange(len(x)), (0, 1)).hold(np.arange(4), 2)
    return model, S3.init_state(model)


def _volume_ratio(model, st):
    vol = np.empty(model.mesh.n_points)
    S3.point_volumes(st.x, model.mesh.hexes, vol)
    return vol.reshape(-1, 8).sum(axis=1) / st.vol0.reshape(-1, 8).sum(axis=1)


def _driven(strain, v=2.0, compaction=None):
    """One foam cube crushed uniaxially at v to the nominal ``strain`` (its top driven)."""
    model, st = _column([_foam(compaction=compaction)])
    top = np.arange(4, 8)
    f_ext = np.zeros_like(st.x)
    while True:
        eps = 1.0 - st.x[top, 2].mean() / H
        if eps >= strain - 1e-9:
            break
        dt = min(0.5 * S3.stable_dt(model, st, compressed=False), (strain - eps) * H / v / 20 + 1e-13)
        for _ in range(20):
            st.v[top, 2] = -v
            f_ext[top, 2] = st.f_int[top, 2]  # the driven face keeps its velocity
            S3.step(model, st, dt, f_ext)
    return model, st


def test_a_cube_crushed_past_full_compaction_carries_the_compaction_pressure():
    model, st = _driven(0.9)
    J = float(_volume_ratio(model, st)[0])
    assert J == pytest.approx(0.1, rel=2e-3)
    ps = EC * (1.0 / J - 1.0 / J_F)
    # the law's ln J (its strain increments' trace) is the hex's: p_s of the true volume
    assert st.hist[:, H3_PS] == pytest.approx(ps, rel=5e-3)
    # σ_33 = −(σ_c + p_s): E_t = 0, the skeleton flows at σ_c beyond ε_D
    assert -st.sig[:, 2].mean() == pytest.approx(SC + ps, rel=5e-3)
    assert np.all(st.sig[:, 0] <= -ps) and np.all(st.sig[:, 1] <= -ps)
    # the stable step sees the stiffening: c² = (M + E_c/J)/ρ
    lim = S3.stable_dt(model, st, compressed=False)
    bare = S3.FE3Model(model.mesh, [_foam(compaction=0.0)], model.supports)
    lim0 = S3.stable_dt(bare, st, compressed=False)
    Mc = M.constrained_modulus(EC, NU)
    assert lim / lim0 == pytest.approx(math.sqrt(Mc / (Mc + EC / J)), rel=1e-9)
    # without the compaction (the paper's law) the same cube carries only σ_c
    _, bare_st = _driven(0.9, compaction=0.0)
    assert -bare_st.sig[:, 2].mean() == pytest.approx(SC, rel=0.02)


def test_above_full_compaction_the_law_is_the_papers_to_the_bit():
    _, a = _driven(0.84)
    _, b = _driven(0.84, compaction=0.0)
    assert np.all(a.hist[:, H3_PS] == 0.0)
    assert np.array_equal(a.sig, b.sig) and np.array_equal(a.x, b.x)
    assert np.array_equal(a.hist, b.hist)


def _struck(v0, compaction=None):
    """A 1 mm cube of a stiff steel (10 E_steel: its elastic energy at the core's pressure is
    1.5 % of the blow's) on a 1 mm foam cube (attached, uniaxial strain), the steel and the
    foam's top moving down at v0: (the smallest J of the foam, the state, the model, the initial
    kinetic energy)."""
    model, st = _column([_foam(compaction=compaction), M.elastic(8000.0, 2.1e12, 0.3)])
    st.v[4:, 2] = -v0
    ke0 = S3.kinetic_energy(st)
    dt = 0.5 * 0.04 * S3.stable_dt(model, st, compressed=False)  # fine enough down to J = 0.04
    jmin = 1.0
    for _ in range(4000):
        S3.step(model, st, dt, None, 10)
        jmin = min(jmin, float(_volume_ratio(model, st)[0]))
        assert S3.stable_dt(model, st, compressed=False) > dt
        if S3.momentum(st)[2] > 0.0:  # the face (its mass, the foam's) has stopped and rebounds
            break
    return jmin, st, model, ke0


def test_a_struck_soft_core_stops_the_face_at_the_volume_its_energy_says():
    v0 = 150.0  # 8 kg/m² at 150 m/s: 90 kJ/m² against 4.6 kJ/m² of the 1 mm core's plateau
    with pytest.raises(BlowUpError, match="inverted"):
        _struck(v0, compaction=0.0)  # the paper's law with E_t = 0: crushed through zero volume
    jmin, st, model, ke0 = _struck(v0)
    assert 0.0 < jmin < J_F
    # the face stops where the core has taken its kinetic energy (less the over-stress's viscous
    # share): σ_c (1 − J) of the skeleton's flow and the compaction's stored energy (closed
    # form) per unit initial volume
    en = S3.energies(st)
    J = np.linspace(J_F * 0.999, 1e-3, 200000)
    W = SC * (1.0 - J) + EC * (np.log(J_F / J) - 1 + J / J_F)
    J_pred = J[np.searchsorted(W, (ke0 - en["viscous"]) / H ** 3)]
    assert jmin == pytest.approx(J_pred, rel=0.01)
    assert en["plastic"] == pytest.approx(SC * (1 - jmin) * H ** 3, rel=0.02)
    total = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    assert total == pytest.approx(ke0, rel=2e-3)  # nothing external: the energy is kept


def test_a_core_hex_crushed_into_a_wedge_resists_at_its_most_compacted_points():
    # one edge of the top driven to 3 % of the height, the opposite edge to 50 %: the points by
    # the low edge reach J_g ≈ 0.13 < J_f while the hex's mean (and its thickness line's) J is
    # 0.27 > J_f. The foam hex's points keep their own dilatation, so their compaction pressure
    # is that of their own volume (a line's dilatation would see 0.27 and none: the inverted
    # corner of clamped-sandwich-3d)
    model, st = _column([_foam()])
    f_ext = np.zeros_like(st.x)
    a, b, T = 0.97, 0.5, 5e-4  # the edges' travel (of H) and its time
    va, vb = a * H / T, b * H / T
    t = 0.0
    while t < T - 1e-12:
        dt = min(0.5 * S3.stable_dt(model, st, compressed=False), (T - t) / 20)
        for _ in range(20):
            st.v[4:6, 2], st.v[6:8, 2] = -va, -vb  # nodes 4, 5: η = −1; 6, 7: η = +1
            f_ext[4:, 2] = st.f_int[4:, 2]
            S3.step(model, st, dt, f_ext)
        t += 20 * dt
    vol = np.empty(8)
    S3.point_volumes(st.x, model.mesh.hexes, vol)
    Jg = vol / st.vol0
    assert Jg.min() == pytest.approx((1 - a) + (a - b) * (1 - G3) / 2, rel=1e-3)
    assert Jg.sum() / 8 > 1.5 * J_F  # the hex as a whole is not compacted
    low = Jg < J_F
    assert low.sum() == 4  # the four points by the low edge
    ps = EC * (1.0 / Jg - 1.0 / J_F)
    assert st.hist[low, H3_PS] == pytest.approx(ps[low], rel=0.03)
    assert np.all(st.hist[~low, H3_PS] == 0.0)


G3 = 1.0 / math.sqrt(3.0)


def test_the_spec_key_sets_J_f_for_every_core_kind_and_is_checked():
    from sandslug.errors import SandslugError
    from sandslug.fe.constitutive import foam_overstress as F
    from sandslug.spec import load_preset, with_overrides

    for name in ("clamped-sandwich-3d", "G-III", "clamped-sandwich"):  # 3D plate, plate, beam
        base = load_preset(name)
        assert base.target.core_compaction is None
        eps_D = base.target.materials(base.sand)[1].row[F.EPS_D]
        J_default = (math.exp(-eps_D)) / 1.4  # (1 − ε_D)/1.4, ε_D stored as −ln(1 − ε_D)
        row = lambda s: s.target.materials(s.sand)[1].row  # noqa: E731
        assert F.compaction_volume(row(base)) == pytest.approx(J_default, rel=1e-12)
        s = with_overrides(base, {"target": {"core_compaction": 0.1}})
        assert F.compaction_volume(row(s)) == pytest.approx(0.1, rel=1e-12)
        assert F.compaction_volume(row(with_overrides(base, {"target": {"core_compaction": 0.0}}))) == 0.0
        with pytest.raises(SandslugError, match="core_compaction"):
            with_overrides(base, {"target": {"core_compaction": math.exp(-eps_D)}})  # 1 − ε_D
