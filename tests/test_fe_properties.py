"""Property tests of the FE kernels (hypothesis): objectivity of f_int, the foam's implicit return."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.fe.supports import make_supports

FOAM = M.foam(771.0, 20e9, 0.25, 30e6, 0.8, 2e9, 400.0)


def _free_model(mat):
    mesh = structured_mesh(1e-3, [Layer(1e-3, 1, 0)], 1e-3)
    sup = make_supports(mesh, "attached", lateral=False)
    sup.fixed[:] = 0
    return S.FEModel(mesh, [mat], sup)


@settings(max_examples=30, deadline=None)
@given(th=st.floats(-math.pi, math.pi), s=st.lists(st.floats(-1e8, 1e8), min_size=4, max_size=4),
       shift=st.tuples(st.floats(-1e-2, 1e-2), st.floats(-1e-2, 1e-2)))
def test_internal_forces_are_objective(th, s, shift):
    # rotating the configuration and the stress rotates the nodal forces; translation does nothing
    model = _free_model(M.elastic(8000.0, 210e9, 0.3))
    a = S.init_state(model)
    a.sig[:] = s
    fa = S.internal_forces(model, a).copy()
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    b = S.init_state(model)
    b.x[:] = model.mesh.x @ R.T + np.asarray(shift)
    sig = np.array([[s[0], s[3]], [s[3], s[1]]])
    sr = R @ sig @ R.T
    b.sig[:] = [sr[0, 0], sr[1, 1], s[2], sr[0, 1]]
    fb = S.internal_forces(model, b)
    assert np.allclose(fb, fa @ R.T, atol=1e-9 * (1e-3 * 1e8))


@settings(max_examples=40, deadline=None)
@given(L=st.lists(st.floats(-3e5, 3e5), min_size=4, max_size=4),
       pre=st.lists(st.floats(-4e7, 4e7), min_size=4, max_size=4),
       eps2=st.floats(-2.0, 0.0))
def test_foam_backward_euler_return_satisfies_the_overstress_law(L, pre, eps2):
    # one step of a homogeneous deformation: every component of the skeleton's stress either stays
    # within Y_i or flows with |sigma_i| - Y_i(eps^p_i) = (eta/dt) |d eps^p_i| (Eq. 3.9, backward
    # Euler), sign(d eps^p) = sign(sigma); below full compaction p_s acts beside it
    model = _free_model(FOAM)
    stt = S.init_state(model)
    stt.sig[:] = pre
    stt.epsp[:, 1] = eps2
    Lg = np.array([[L[0], L[1]], [L[2], L[3]]])
    stt.v[:] = stt.x @ Lg.T
    stt.m[:] = 1e30
    dt = 1e-8
    e0 = stt.epsp.copy()
    S.step(model, stt, dt)
    row = model.mtab[0]
    Y0, eD, H, kd = row[M.Y], row[M.EPS_D], row[M.H_T], row[M.ETA] / dt
    from sandslug.fe.constitutive.foam_overstress import H_PS

    for e in range(model.mesh.n_elements):
        d = stt.epsp[e] - e0[e]
        p_s = stt.hist[e, H_PS]  # full compaction's pressure, in parallel: σ = σ_skeleton − p_s I
        for i in range(4):
            sgm = stt.sig[e, i] + (p_s if i < 3 else 0.0)  # the skeleton's, which the law governs
            Y = Y0
            if i == 1 and sgm < 0:
                Y = Y0 + H * max(0.0, -stt.epsp[e, 1] - eD)
            if d[i] == 0.0:
                assert abs(sgm) <= Y * (1 + 1e-9) + 1.0
            else:
                assert np.sign(d[i]) == np.sign(sgm)
                assert abs(abs(sgm) - Y - kd * abs(d[i])) <= 1e-7 * max(abs(sgm), Y0)
