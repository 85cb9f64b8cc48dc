"""FE engine, the 4-node quadrilateral with selective (B-bar) integration (fe/quad.py).

Patch test, objectivity, rank (three zero modes), forces = ∂(strain energy)/∂u, the explicit
stability limit, the Euler–Bernoulli frequencies of a clamped and a simply supported beam (the
bending the CST mesh locks in), energy and momentum, and the foam plateau against the CST mesh.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug.errors import BlowUpError, SandslugError
from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.fe.supports import Supports, make_supports

E, NU, RHO = 210e9, 0.3, 8000.0
STEEL = M.elastic(RHO, E, NU)
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
MU = E / (2 * (1 + NU))


def _free(mesh, mats=(STEEL,)):
    return S.FEModel(mesh, list(mats), Supports.free(mesh.n_nodes))


def _distorted_2x2():
    """A 2 × 2 quad mesh on 2 mm × 2 mm with its centre and edge mid nodes moved."""
    mesh = structured_mesh(2e-3, [Layer(2e-3, 2, 0)], 1e-3, element="quad")
    mesh.x[4] += (0.23e-3, -0.17e-3)  # centre
    mesh.x[1, 0] += 0.21e-3
    mesh.x[3, 1] -= 0.12e-3
    mesh.x[5, 1] += 0.19e-3
    mesh.x[7, 0] -= 0.15e-3
    return mesh


def _stiffness(model, h):
    """K = ∂f_int/∂u by one step from rest with each dof displaced by δ (dt = 1)."""
    n = model.mesh.n_nodes
    K = np.zeros((2 * n, 2 * n))
    d = 1e-9 * h
    for j in range(2 * n):
        st = S.init_state(model)
        st.v.reshape(-1)[j] = d
        S.step(model, st, 1.0, None, 1)
        K[:, j] = st.f_int.reshape(-1) / d
    return K


def test_mesh_api():
    layers = [Layer(3e-3, 2, 0), Layer(1e-3, 3, 1)]
    q = structured_mesh(8e-3, layers, 2e-3, element="quad")
    c = structured_mesh(8e-3, layers, 2e-3)
    assert q.tri.shape == (0, 3) and q.quad.shape == (4 * 5, 4) and q.quad.dtype == np.int64
    assert c.quad.shape == (0, 4)
    assert q.n_elements == 20 and q.n_points == 80 and c.n_points == c.n_elements == 80
    for k in ("top_segments", "top_nodes", "bottom_nodes", "left_nodes", "right_nodes"):
        assert np.array_equal(getattr(q, k), getattr(c, k))
    assert all(np.array_equal(a, b) for a, b in zip(q.interfaces, c.interfaces))
    assert np.array_equal(q.x, c.x[:q.n_nodes])
    assert np.array_equal(q.point_element, np.repeat(np.arange(20), 4))
    assert np.array_equal(q.point_mat, np.repeat([0] * 8 + [1] * 12, 4))
    assert np.allclose(q.element_areas(), 1e-3 * 2e-3 * np.repeat([1.5, 1 / 3], [8, 12]))
    assert np.allclose(q.point_areas().reshape(-1, 4).sum(axis=1), q.element_areas(), rtol=1e-14)
    model = S.FEModel(q, [STEEL, M.elastic(1000.0, 1e9, 0.2)], make_supports(q))
    st = S.init_state(model)
    assert st.sig.shape == (80, 4) and st.hist.shape[0] == 80 and st.area0.shape == (80,)
    # lumped mass ρA/4 per node: the total is the structure's mass
    assert math.isclose(st.m.sum(), 8e-3 * (3e-3 * RHO + 1e-3 * 1000.0), rel_tol=1e-13)
    with pytest.raises(SandslugError, match="element = 'q8'.*cst, quad"):
        structured_mesh(8e-3, layers, 2e-3, element="q8")


def test_patch_test_uniform_stress_exactly():
    mesh = _distorted_2x2()
    model = _free(mesh)
    st = S.init_state(model)
    L = np.array([[1.3e-2, 2.1e-2], [-0.7e-2, -0.9e-2]])
    dt = 1e-3
    st.v[:] = mesh.x @ L.T
    S.step(model, st, dt, None, 1)
    # L on the mid-step configuration (I + dt/2 L) X: L (I + dt/2 L)^{-1}
    Lm = L @ np.linalg.inv(np.eye(2) + 0.5 * dt * L)
    D = 0.5 * (Lm + Lm.T) * dt
    tr = D[0, 0] + D[1, 1]
    expect = np.array([LAM * tr + 2 * MU * D[0, 0], LAM * tr + 2 * MU * D[1, 1], LAM * tr,
                       2 * MU * D[0, 1]])
    # the initial stress is zero, so the rotation does not enter
    scale = np.abs(expect).max()
    assert np.abs(st.sig - expect).max() < 1e-12 * scale
    # uniform stress: the interior node carries no force, the boundary ones the tractions
    f = st.f_int
    assert np.abs(f[4]).max() < 1e-12 * scale * 1e-3
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * scale * 1e-3


def test_rigid_rotation_rotates_the_stress_and_creates_none():
    mesh = _distorted_2x2()
    model = _free(mesh)
    st = S.init_state(model)
    s0 = np.array([3e6, -1e6, 0.5e6, 2e6])
    st.sig[:] = s0
    S.internal_forces(model, st)
    X = mesh.x - mesh.x.mean(axis=0)
    c0 = mesh.x.mean(axis=0)
    n, dt = 500, 1e-6
    for k in range(1, n + 1):
        th = 0.5 * math.pi * k / n
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        target = c0 + X @ R.T
        # v^{n+1/2} = (x^{n+1} − x^n)/dt exactly: cancel f_int with f_ext
        st.v[:] = (target - st.x) / dt
        S.step(model, st, dt, st.f_int.copy(), 1)
    # 90°: σ11 ↔ σ22, σ12 → −σ12, σ33 unchanged
    expect = np.array([s0[1], s0[0], s0[2], -s0[3]])
    assert np.abs(st.sig - expect).max() < 1e-8 * np.abs(s0).max()


def test_three_zero_modes_and_forces_are_the_energy_gradient():
    mesh = structured_mesh(5e-3, [Layer(1e-3, 1, 0)], 5e-3, element="quad")
    mesh.x[2] += (0.4e-3, 0.2e-3)  # a distorted, elongated quad
    model = _free(mesh)
    K = _stiffness(model, 1e-3)
    assert np.abs(K - K.T).max() < 1e-6 * np.abs(K).max()
    ev = np.sort(np.abs(np.linalg.eigvalsh(0.5 * (K + K.T))))
    assert np.all(ev[:3] < 1e-7 * ev[-1])  # the rigid modes
    assert ev[3] > 1e-3 * ev[-1], ev / ev[-1]  # no hourglass (zero-energy) mode
    # f_int(u) = ∂U/∂u, U = Σ_g A_g ½ σ:L:σ of the stress that u produces (one step from rest)
    rng = np.random.default_rng(3)
    u = rng.normal(size=(4, 2)) * 1e-9

    def run(du):
        st = S.init_state(model)
        st.v[:] = du
        S.step(model, st, 1.0, None, 1)
        return st, S.elastic_energy(model, st)

    st, _ = run(u)
    eps = 1e-11
    grad = np.zeros(8)
    for j in range(8):
        e = np.zeros(8)
        e[j] = eps
        grad[j] = (run(u + e.reshape(4, 2))[1] - run(u - e.reshape(4, 2))[1]) / (2 * eps)
    f = st.f_int.reshape(-1)
    assert np.abs(grad - f).max() < 1e-5 * np.abs(f).max()


def test_stable_dt_of_an_elongated_mesh_is_stable_and_1_5x_is_not():
    mesh = structured_mesh(25e-3, [Layer(2e-3, 2, 0)], 5e-3, element="quad")  # aspect 5
    model = _free(mesh)
    dt = S.stable_dt(mesh, model.mtab)
    cp = M.p_wave_speed(STEEL.row)
    assert math.isclose(dt, 0.95 * 5e-3 * 1e-3 / math.hypot(5e-3, 1e-3) / cp, rel_tol=1e-12)
    rng = np.random.default_rng(0)
    v0 = rng.normal(size=(mesh.n_nodes, 2)) * 1e-3

    def final_ke(fac):
        st = S.init_state(model)
        st.v[:] = v0
        try:
            S.step(model, st, fac * dt, None, 3000)
        except BlowUpError:
            return math.inf
        return S.kinetic_energy(st)

    st = S.init_state(model)
    st.v[:] = v0
    ke0 = S.kinetic_energy(st)
    assert final_ke(1.0) < 2.0 * ke0
    assert final_ke(1.5) > 1e6 * ke0


E_P = E / (1 - NU**2)
SPAN, H = 0.2, 5e-3
BETA = math.sqrt(E_P * H * H / (12 * RHO))
F_CLAMPED = 4.730**2 / (2 * math.pi * SPAN**2) * BETA  # ≈ 690 Hz
F_SIMPLE = math.pi / (2 * SPAN**2) * BETA  # ≈ 304 Hz


def _ring(support, element="quad", rows=4, lateral=6.25e-3, v0=1.0, periods=3.5, nout=350):
    """A steel beam given v_2 = −v0, ringing; returns (model, t, mid-span bottom deflection,
    kinetic + elastic energy, initial kinetic energy)."""
    mesh = structured_mesh(SPAN, [Layer(H, rows, 0)], lateral, element=element)
    sup = Supports.free(mesh.n_nodes)
    if support == "clamped":
        sup.hold(mesh.left_nodes).hold(mesh.right_nodes)
    else:  # pin and roller at the mid-thickness nodes of the ends (the neutral axis)
        sup.hold([mesh.left_nodes[rows // 2]], (0, 1)).hold([mesh.right_nodes[rows // 2]], 1)
    model = S.FEModel(mesh, [STEEL], sup)
    st = S.init_state(model)
    st.v[:, 1] = -v0
    st.v[sup.fixed[:, 1] != 0, 1] = 0.0
    ke0 = S.kinetic_energy(st)
    dt = 0.9 * S.stable_dt(mesh, model.mtab)
    f0 = F_CLAMPED if support == "clamped" else F_SIMPLE
    n = max(1, int(periods / f0 / dt / nout))
    ib = mesh.bottom_nodes[mesh.n_columns // 2]
    assert abs(mesh.x[ib, 0] - SPAN / 2) < 1e-12
    ts, ws, es = [], [], []
    for _ in range(nout):
        S.step(model, st, dt, None, n)
        ts.append(st.t)
        ws.append(st.x[ib, 1] - mesh.x[ib, 1])
        en = S.energies(model, st, dt)
        es.append(en["kinetic"] + en["elastic"])
    return model, np.asarray(ts), np.asarray(ws), np.asarray(es), ke0


def _frequency(ts, ws):
    """f_1 from the mean period between upward zero crossings of w − mean(w)."""
    w = ws - ws.mean()
    up = np.nonzero((w[:-1] < 0) & (w[1:] >= 0))[0]
    tz = ts[up] - w[up] * (ts[up + 1] - ts[up]) / (w[up + 1] - w[up])
    assert len(tz) >= 3
    return (len(tz) - 1) / (tz[-1] - tz[0])


@pytest.mark.parametrize("support,f_eb,tol", [("clamped", F_CLAMPED, 0.025),
                                              ("simple", F_SIMPLE, 0.025)])
def test_euler_bernoulli_frequency(support, f_eb, tol):
    # 4 rows through h, elements 6.25 mm × 1.25 mm (aspect 5): measured −1.8 % (clamped) and
    # −2.1 % (simply supported), the SRI element's in-element bending being soft by
    # (λ + 2μ)/(4(λ + μ)) over 1/16 of the energy (docs/theory/fe.md); the CST mesh: +35 %
    _, ts, ws, _, _ = _ring(support, periods=10.2, nout=1000)
    f1 = _frequency(ts, ws)
    assert abs(f1 / f_eb - 1.0) < tol, (f1, f_eb)
    assert abs(f1 / f_eb - 1.0) > 0.005  # the known, documented softness is there, not noise


def test_elastic_ringing_conserves_energy_and_free_mesh_momentum():
    # 0.1 m/s: the linear regime (at 1 m/s the geometric nonlinearity gives 1.8e-5, the CST 1.3e-5)
    _, _, _, es, ke0 = _ring("clamped", v0=0.1, periods=2.0, nout=100)
    assert np.abs(es / ke0 - 1.0).max() < 1e-6
    mesh = _distorted_2x2()
    model = _free(mesh)
    st = S.init_state(model)
    rng = np.random.default_rng(5)
    st.v[:] = rng.normal(size=st.v.shape)
    p0 = S.momentum(st)
    S.step(model, st, 0.5 * S.stable_dt(mesh, model.mtab), None, 2000)
    assert np.abs(S.momentum(st) - p0).max() < 1e-13 * np.abs(st.m[:, None] * st.v).sum()


def _foam_plateau(element):
    foam = M.foam(771.0, 20e9, 0.25, 40e6, 0.8, math.inf, 1.0)
    mesh = structured_mesh(2e-3, [Layer(2e-3, 2, 0)], 1e-3, element=element)
    model = S.FEModel(mesh, [foam], make_supports(mesh, "attached", drive_top=-0.5))
    st = S.init_state(model)
    dt = 0.5 * S.stable_dt(mesh, model.mtab)
    out = []
    for _ in range(50):
        S.step(model, st, dt, None, int(0.5 * 2e-3 / 0.5 / dt / 50))
        out.append((1.0 - st.x[mesh.top_nodes, 1].mean() / 2e-3, -st.sig[:, 1].mean()))
    eps, sig = np.asarray(out).T
    w = (eps > 0.1) & (eps < 0.4)
    en = S.energies(model, st, dt)
    bal = en["kinetic"] + en["elastic"] + en["plastic"] + en["viscous"]
    return sig[w].mean(), bal / en["external_work"]


def test_foam_block_crushes_at_the_same_plateau_as_on_the_cst_mesh():
    sq, bal_q = _foam_plateau("quad")
    sc, _ = _foam_plateau("cst")
    assert abs(sq / sc - 1.0) < 0.01, (sq, sc)
    # the plateau of uniaxial strain: σ_c + η ε̇ (ε̇ = v/h ≈ 250/s, η = 1 Pa s)
    assert abs(sq / 40e6 - 1.0) < 0.01, sq
    assert abs(bal_q - 1.0) < 0.01


def test_inverted_quad_is_a_blow_up_naming_it():
    mesh = structured_mesh(2e-3, [Layer(2e-3, 2, 0)], 1e-3, element="quad")
    model = _free(mesh)
    st = S.init_state(model)
    st.v[8] = (-3e-3 / 1e-6, -3e-3 / 1e-6)  # the top-right corner through its quad
    st.v[4] = (1.0, 0.5)  # the centre node: every quad strains
    with pytest.raises(BlowUpError, match="FE element 3 inverted"):
        S.step(model, st, 1e-6, None, 1)
    # the step stopped before any stress or history was written (quads 0-2 would have stressed)
    assert not st.sig.any() and not st.hist.any()
