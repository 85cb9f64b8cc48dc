"""FE engine: mesh, patch test, objectivity, time-step limit, blow-up, refinement, API."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandslug.errors import BlowUpError, SandslugError
from sandslug.fe import materials as M
from sandslug.fe import solver as S
from sandslug.fe.mesh import Layer, structured_mesh
from sandslug.scenarios.pulse import build_model, run_pulse, run_pulse_model
from sandslug.fe.supports import Supports, make_supports
from sandslug.spec import load_preset, with_overrides

STEEL = M.elastic(8000.0, 210e9, 0.3)


def test_mesh_layers_conform_and_sets_are_ordered():
    spec = load_preset("plate-pulse")
    spec = with_overrides(spec, {"target": {"lateral_size": 1e-3}})
    model = build_model(spec)
    mesh = model.mesh
    nx = mesh.n_columns
    assert nx == 10
    assert mesh.n_elements == 4 * nx * (40 + 5)
    assert np.all(mesh.element_areas() > 0)
    # face h/5 = 0.2 mm (docs/paper-notes.md C5), core c/40
    ys = np.unique(np.round(mesh.x[mesh.left_nodes, 1], 12))
    dy = np.diff(ys)
    d = spec.target.plate(spec.sand)
    assert np.allclose(dy[:40], d.c / 40) and np.allclose(dy[40:], 1e-3 / 5)
    # conforming interface: the interface row is shared by core and face elements
    itf = set(mesh.interfaces[0].tolist())
    core_nodes = set(mesh.tri[mesh.mat == 1].ravel().tolist())
    face_nodes = set(mesh.tri[mesh.mat == 0].ravel().tolist())
    assert itf == core_nodes & face_nodes
    # top segments ordered left to right and tiling [0, W]
    seg = mesh.top_segments
    xl, xr = mesh.x[seg[:, 0], 0], mesh.x[seg[:, 1], 0]
    assert np.all(xr > xl) and np.allclose(xl[1:], xr[:-1])
    assert xl[0] == 0 and xr[-1] == pytest.approx(mesh.width)
    assert np.allclose(mesh.x[mesh.bottom_nodes, 1], 0) and np.allclose(mesh.x[seg, 1], mesh.height)
    # lumped mass = total mass
    st = S.init_state(model)
    total = d.rho_c * d.c * mesh.width + 8000.0 * 1e-3 * mesh.width
    assert st.m.sum() == pytest.approx(total, rel=1e-12)


def _perturbed_mesh(seed=1):
    mesh = structured_mesh(3e-3, [Layer(1e-3, 1, 0), Layer(1e-3, 1, 0)], 1e-3)
    rng = np.random.default_rng(seed)
    interior = np.ones(mesh.n_nodes, bool)
    interior[np.concatenate([mesh.left_nodes, mesh.right_nodes, mesh.bottom_nodes, mesh.top_nodes])] = False
    mesh.x[interior] += rng.uniform(-2e-4, 2e-4, size=(interior.sum(), 2))
    assert np.all(mesh.element_areas() > 0)
    return mesh, interior


def test_patch_test_uniform_stress_and_homogeneous_deformation():
    mesh, interior = _perturbed_mesh()
    sup = make_supports(mesh, "attached", lateral=False)
    sup.fixed[:] = 0  # no supports at all
    model = S.FEModel(mesh, [STEEL], sup)
    st = S.init_state(model)
    # (1) a uniform stress gives no force on interior nodes; boundary forces are the tractions
    st.sig[:] = [3e8, -1e8, 5e7, 2e8]
    f = S.internal_forces(model, st)
    assert np.abs(f[interior]).max() < 1e-9 * 3e8 * 1e-3
    assert np.allclose(f.sum(axis=0), 0, atol=1e-6)
    top = f[mesh.top_nodes].sum(axis=0)
    assert np.allclose(top, [2e8 * 3e-3, -1e8 * 3e-3], rtol=1e-10)  # -(sigma . n) W on n = +x2
    # (2) a linear velocity field gives every element the same stress
    st = S.init_state(model)
    Lg = np.array([[1.0, 0.3], [-0.2, -0.5]])
    st.v[:] = st.x @ Lg.T
    dt = 1e-9
    S.step(model, st, dt)
    assert np.allclose(st.sig, st.sig[0], rtol=1e-9, atol=1e-9 * np.abs(st.sig).max())
    Lm = Lg @ np.linalg.inv(np.eye(2) + 0.5 * dt * Lg)  # gradient on the mid-step configuration
    D = 0.5 * (Lm + Lm.T) * dt
    E, nu = 210e9, 0.3
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    assert st.sig[0, 0] == pytest.approx(lam * np.trace(D) + 2 * mu * D[0, 0], rel=1e-6)
    assert st.sig[0, 2] == pytest.approx(lam * np.trace(D), rel=1e-6)
    assert st.sig[0, 3] == pytest.approx(2 * mu * D[0, 1], rel=1e-6)


@pytest.mark.parametrize("material", ["steel", "foam"])
def test_rigid_rotation_by_90_degrees_keeps_the_stress_invariants(material):
    mat = STEEL if material == "steel" else M.foam(771.0, 20e9, 0.25, 5e8, 0.8, 2e9, 400.0)
    mesh = structured_mesh(1e-3, [Layer(1e-3, 1, 0)], 1e-3)
    sup = make_supports(mesh, "attached", lateral=False)
    sup.fixed[:] = 0
    model = S.FEModel(mesh, [mat], sup)
    st = S.init_state(model)
    s0 = np.array([2e8, -1e8, 3e7, 6e7])  # below the foam's Y = 5e8
    st.sig[:] = s0
    st.m[:] = 1e30  # the nodes follow the prescribed motion exactly
    X = mesh.x.copy()
    n = 400
    dt = 1e-9
    for k in range(n):
        th = 0.5 * math.pi * (k + 1) / n
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        target = X @ R.T
        st.v[:] = (target - st.x) / dt
        S.step(model, st, dt)
    assert np.allclose(st.x, X @ np.array([[0, -1], [1, 0]]).T, atol=1e-15)
    for s in st.sig:
        tr0, tr = s0[0] + s0[1], s[0] + s[1]
        det0, det = s0[0] * s0[1] - s0[3] ** 2, s[0] * s[1] - s[3] ** 2
        assert tr == pytest.approx(tr0, rel=1e-9, abs=1e-6 * 2e8)
        assert det == pytest.approx(det0, rel=1e-9)
        assert s[2] == pytest.approx(s0[2], rel=1e-12)
        # rotated by 90°: sigma_11 <-> sigma_22, sigma_12 -> -sigma_12
        assert np.allclose(s[[0, 1, 3]], [s0[1], s0[0], -s0[3]], rtol=1e-9, atol=1e-6 * 2e8)
    assert np.all(st.epsp == 0)


def test_stable_dt_is_reported_and_a_larger_run_dt_is_a_user_error():
    spec = load_preset("block-pulse")
    model = build_model(spec)
    lim = S.stable_dt(model.mesh, model.mtab)
    # h_min / c_p: the smallest altitude of the quarter triangles is half the element size
    cp = M.p_wave_speed(model.mtab[0])
    h = min(0.1e-3, spec.target.block_thickness(spec.sand) / 40)
    assert lim == pytest.approx(0.5 * h / cp, rel=1e-6)
    bad = with_overrides(spec, {"run": {"dt": 2 * lim}})
    with pytest.raises(SandslugError, match="stability limit"):
        run_pulse(bad)
    # foam: the limit allows for the crushed core (thinner, denser elements)
    p = build_model(load_preset("plate-pulse"))
    assert S.stable_dt(p.mesh, p.mtab, compressed=True) < S.stable_dt(p.mesh, p.mtab, compressed=False)


def test_a_step_above_the_limit_blows_up_with_a_located_error():
    spec = load_preset("block-pulse")
    spec = with_overrides(spec, {"target": {"lateral_size": spec.sand.width}})
    model = build_model(spec)
    st = S.init_state(model)
    lim = S.stable_dt(model.mesh, model.mtab)
    from sandslug.scenarios.pulse import pressure_weights

    f = spec.sand.p0 * pressure_weights(model.mesh)
    with pytest.raises(BlowUpError, match=r"t = "):
        for _ in range(200):
            S.step(model, st, 3.0 * lim, f, 50)


def test_external_forces_api_matches_pulse_runner():
    # the coupling's path (step with f_ext each step) reproduces the pulse runner's history
    s = load_preset("block-pulse")
    spec = with_overrides(s, {"target": {"lateral_size": s.sand.width}, "run": {"sample_every": 1}})
    model = build_model(spec)
    r = run_pulse_model(spec, model, t_end=2e-6)
    from sandslug.scenarios.pulse import pressure_weights, resolve_dt

    dt, _ = resolve_dt(spec, model)
    st = S.init_state(model)
    f = spec.sand.p0 * pressure_weights(model.mesh)
    S.internal_forces(model, st)
    for _ in range(r.info["n_steps"]):
        S.step(model, st, dt, f)
    assert st.acc[S.A_J_FOUND] / model.mesh.width == pytest.approx(r.history["I_t"][-1], rel=1e-12)


def test_pressure_profile_weights_integrate_the_load():
    mesh = structured_mesh(2e-3, [Layer(1e-3, 2, 0)], 0.25e-3)
    W = mesh.width
    from sandslug.scenarios.pulse import pressure_weights

    assert pressure_weights(mesh)[:, 1].sum() == pytest.approx(-W)
    f = pressure_weights(mesh, lambda x: 1 + 0.8 * np.cos(2 * np.pi * x / W))
    assert f[:, 1].sum() == pytest.approx(-W, rel=1e-12)  # the cosine integrates to zero
    assert f[:, 0].sum() == 0 and f[mesh.top_nodes[0], 1] < f[mesh.top_nodes[4], 1]


def test_lateral_refinement_does_not_move_eps_c_p_t_I_t():
    # G-III (W = 2 mm) under a laterally varying pulse p_0 (1 + 0.8 cos 2 pi x_1/W): 2D response
    base = load_preset("plate-pulse")
    W = 2e-3
    out = {}
    for ls in (0.2e-3, 0.1e-3):
        spec = with_overrides(base, {"sand": {"width": W},
                                     "target": {"lateral_size": ls}, "run": {"sample_every": 50}})
        model = build_model(spec)
        r = run_pulse_model(spec, model, t_end=65e-6,
                            profile=lambda x: 1 + 0.8 * np.cos(2 * np.pi * x / W))
        h = r.history
        I0 = spec.sand.I0
        out[ls] = (h["eps_c"].max(), h["I_t"][-1] / I0, h["p_t"].max() / spec.sand.p0)
    a, b = out[0.2e-3], out[0.1e-3]
    assert a[0] > 0.1
    for x, y in zip(a, b):
        assert abs(x - y) <= 0.01 * abs(y), out


def test_make_supports_masks_the_paper_supports():
    mesh = structured_mesh(2e-3, [Layer(1e-3, 2, 0)], 0.5e-3)
    att = make_supports(mesh, "attached")
    held = {(int(i), int(d)) for i, d in zip(*np.nonzero(att.fixed))}
    walls = {(int(i), 0) for i in np.concatenate([mesh.left_nodes, mesh.right_nodes])}
    assert held == walls | {(int(i), 1) for i in mesh.bottom_nodes}
    assert not att.contact.any() and not att.drive.any()
    una = make_supports(mesh, "unattached", lateral=False, drive_top=-3.0)
    assert not una.fixed.any()
    assert np.array_equal(np.flatnonzero(una.contact), np.sort(mesh.bottom_nodes))
    assert np.array_equal(np.flatnonzero(una.drive), np.sort(mesh.top_nodes)) and una.v_drive == -3.0
    with pytest.raises(SandslugError, match="dof"):
        Supports.free(mesh.n_nodes).hold([0], 2)


def test_held_dofs_on_any_nodes_stay_put_and_their_reactions_balance_the_momentum():
    # a steel strip 10 mm x 1 mm, no foundation: both dofs of its end faces held (a clamped
    # beam) and u_1 of one interior node; an oblique uniform traction on the top, then none
    L, h = 10e-3, 1e-3
    mesh = structured_mesh(L, [Layer(h, 4, 0)], 0.5e-3)
    ends = np.concatenate([mesh.left_nodes, mesh.right_nodes])
    mid = int(np.argmin(np.hypot(mesh.x[:, 0] - 0.5 * L, mesh.x[:, 1] - 0.5 * h)))
    assert mid not in ends
    sup = Supports.free(mesh.n_nodes).hold(ends).hold([mid], 0)
    model = S.FEModel(mesh, [STEEL], sup)
    st = S.init_state(model)
    X0 = st.x.copy()
    f = np.zeros((mesh.n_nodes, 2))
    q = np.array([0.3e6, -1e6])  # traction (Pa): shear and pressure
    w = np.full(mesh.top_nodes.size, L / (mesh.top_nodes.size - 1))
    w[[0, -1]] *= 0.5
    f[mesh.top_nodes] = w[:, None] * q
    dt = 0.5 * S.stable_dt(mesh, model.mtab)
    # clamped-clamped first bending period 2 pi L^2 / (4.730^2 sqrt(E h^2 / (12 rho)))
    period = 2 * math.pi * L**2 / (4.730**2 * math.sqrt(210e9 * h**2 / (12 * 8000.0)))
    n_load = int(12 * period / dt)
    S.step(model, st, dt, f, n_load)
    a = st.acc

    def check_held_and_balanced():
        # held dofs never move, bit for bit; the others do
        for i, d in zip(*np.nonzero(sup.fixed)):
            assert st.x[i, d] == X0[i, d] and st.v[i, d] == 0.0
        assert abs(st.x[mid, 1] - X0[mid, 1]) > 1e-9
        # momentum = applied impulse + the supports' reaction impulse (x_1: A_J_LAT, x_2: A_J_FOUND)
        P = S.momentum(st)
        J_ext = np.array([a[S.A_J_EXT1], a[S.A_J_EXT]])
        J_sup = np.array([a[S.A_J_LAT], a[S.A_J_FOUND]])
        assert np.allclose(P, J_ext + J_sup, rtol=0, atol=1e-10 * np.abs(J_ext).max())
        return P, J_ext, J_sup

    P, J_ext, J_sup = check_held_and_balanced()
    assert np.allclose(J_ext, q * L * n_load * dt, rtol=1e-12)
    # the clamps take the load: after 12 periods the strip holds only an oscillation's momentum
    assert np.abs(P).max() < 0.03 * np.abs(J_ext).max()
    assert J_sup[1] > 0 and J_sup[0] < 0
    # unloaded: free vibration between the clamps, still balanced, no work done by the supports
    S.step(model, st, dt, None, n_load // 3)
    P2, J_ext2, J_sup2 = check_held_and_balanced()
    assert np.array_equal(J_ext2, J_ext)
    en = S.energies(model, st, dt)
    assert en["kinetic"] + en["elastic"] == pytest.approx(en["external_work"], rel=1e-3)
    assert en["plastic"] == 0 and en["contact_loss"] == 0


def test_checkpoint_arrays_round_trip_and_refuse_a_foreign_state():
    spec = load_preset("plate-pulse")
    model = build_model(with_overrides(spec, {"target": {"lateral_size": spec.sand.width}}))
    st = S.init_state(model)
    st.hist[:, 1] = -0.25
    saved = {k: a.copy() for k, a in S.checkpoint_arrays(st).items()}
    fresh = S.init_state(model)
    S.restore_arrays(fresh, saved)
    for k in S.CHECKPOINT_ARRAYS:
        assert np.array_equal(getattr(fresh, k), saved[k])
    assert np.all(fresh.epsp[:, 1] == -0.25)
    # written before the history array: its plastic strains are read as the history
    legacy = {("epsp" if k == "hist" else k): a for k, a in saved.items()}
    S.restore_arrays(S.init_state(model), legacy)
    with pytest.raises(SandslugError, match="start the run afresh"):
        S.restore_arrays(fresh, {**saved, "sig": saved["sig"][:-1]})


def test_p_t_max_is_flagged_only_where_the_face_filters_the_load_for_over_a_fifth_of_tau():
    """The face sheet's filter time on its core, m_f/(ρ_c c_p) with c_p the core's constrained
    p-wave speed, is at most 0.09 τ for the paper's plates (whose p_t^max is the same on 40, 80
    and 160 rows) and 0.44–3.4 τ for the design example's real cores (whose p_t^max moved by
    2–7 % with the rows): only the second get the warning, and a design's answer stays final
    with it."""
    from sandslug.design.evaluate import final_but_for_end
    from sandslug.targets.plate import FILTER_RATIO_WARN, PT_MAX_CODE, PT_MAX_WARNING

    def ratio_closed_form(sp):
        t, s = sp.target, sp.sand
        d = t.plate(s)
        nu, E = t.core_poisson, t.core_modulus
        c_p = math.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * d.rho_c))
        return d.m_f / (d.rho_c * c_p) / (s.eps_s * s.height / s.velocity)

    for g in ("G-I", "G-II", "G-III", "G-IV"):
        sp = load_preset(g)
        r = sp.target.face_filter_ratio(sp.sand)
        assert r == pytest.approx(ratio_closed_form(sp), rel=1e-12)
        assert r < 0.095 and not any(PT_MAX_WARNING in w for w in sp.target.checks(sp.sand)), g
    design = {"sand": {"height": 10e-3, "width": 10e-3}}
    for core, h, c in (("hexweb-5052-6.1pcf", 0.71e-3, 58e-3), ("cymat-500", 1.08e-3, 42.4e-3),
                       ("divinycell-h200", 1.26e-3, 58.7e-3)):
        sp = with_overrides(load_preset("G-III"), {**design, "target": {
            "core_material": core, "face_thickness": h, "core_thickness": c}})
        r = sp.target.face_filter_ratio(sp.sand)
        assert r == pytest.approx(ratio_closed_form(sp), rel=1e-12)
        assert 0.44 < r < 3.5, (core, r)
        (w,) = [w for w in sp.target.checks(sp.sand) if PT_MAX_WARNING in w]
        assert f"{r:.2g} tau" in w
        assert w.code == PT_MAX_CODE
        assert final_but_for_end({"complete": False, "warnings": [w], "warning_codes": [w.code]})
    assert 0.095 < FILTER_RATIO_WARN < 0.44
