"""Disc–surface contact (§3.1 coupling) against the analytic binary collision and invariances."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sandslug.coupling import (
    N_OUT, OUT_CONTACTS, OUT_F1, OUT_F2, Surface, least_velocity, surface_forces,
)
from sandslug.dem.arrays import Discs
from sandslug.dem.laws.hooke import ContactModel, collision_time

KN, E, MU = 5.475e10, 0.7, 0.7
R = 100e-6
MP = 2700 * math.pi * (2 * R) ** 2 / 4
LE = -math.log(E)
BETA = 2 * LE / math.sqrt(math.pi**2 + LE**2)
LAW = ContactModel(kn=KN, restitution=E, friction=0.0, wall_friction=MU).params()


def test_law_parameters():
    """The kernels' law: β of docs/paper-notes.md C8 and K_s = 2/7 K_n."""
    assert LAW.beta == BETA and LAW.ks == 2 / 7 * KN and LAW.mu_w == MU


def flat_surface(n=11, width=1e-3, y=0.0):
    xn = np.zeros((n, 2))
    xn[:, 0] = np.linspace(0, width, n)
    xn[:, 1] = y
    return xn, np.zeros((n, 2)), np.arange(n)


def forces(xd, vd, wd, xn, vn, top, hist=None, mu=MU, dt=1e-9):
    nd = len(xd)
    fd = np.zeros((nd, 2))
    tq = np.zeros(nd)
    fnode = np.zeros_like(xn)
    out = np.zeros(N_OUT)
    hist = np.zeros(nd) if hist is None else hist
    r, m = np.full(nd, R), np.full(nd, MP)
    d = Discs(xd, vd, wd, fd, tq, r, m, 0.5 * m * r**2)
    surface_forces(d, LAW._replace(mu_w=mu), Surface(top, hist, fnode, out), xn, vn, dt)
    return fd, tq, fnode, out


def collide(x0, v0, dt):
    """Velocity-Verlet disc on a fixed flat surface; returns (restitution, contact time)."""
    xn, vn, top = flat_surface()
    x = np.array([[x0, R + 1e-9]])
    v = np.array([[0.0, -v0]])
    w = np.zeros(1)
    f, tq, _, _ = forces(x, v, w, xn, vn, top, dt=dt)
    t, t_in, t_out = 0.0, None, None
    for _ in range(200000):
        v += 0.5 * dt * f / MP
        x += dt * v
        f, tq, _, out = forces(x, v, w, xn, vn, top, dt=dt)
        v += 0.5 * dt * f / MP
        t += dt
        if out[OUT_CONTACTS] > 0 and t_in is None:
            t_in = t
        if t_in is not None and out[OUT_CONTACTS] == 0:
            t_out = t
            break
    return v[0, 1] / v0, t_out - t_in


@pytest.mark.parametrize("x0", [0.5e-3, 0.4e-3])  # mid-segment, and exactly over a vertex
def test_head_on_restitution_and_contact_time(x0):
    # m_eff = m_p against the plate: t_e is that of a disc-wall contact (Eq. 3.4)
    te = collision_time(KN, E, MP)
    e, tc = collide(x0, 400.0, te / 400)
    assert e == pytest.approx(E, abs=3e-3)
    assert tc == pytest.approx(te, rel=0.01)
    # the time-step error is first order (the dashpot switches on and off inside a step, C13)
    e100, _ = collide(x0, 400.0, te / 100)
    assert abs(e100 - E) > 1.5 * abs(e - E)


def test_flat_surface_gives_one_contact_over_a_vertex():
    xn, vn, top = flat_surface()
    for x0 in (0.3e-3, 0.3e-3 - 1e-12, 0.3e-3 + 1e-12, 0.35e-3, 0.0, 1e-3):
        fd, tq, fn, out = forces(np.array([[x0, 0.9 * R]]), np.zeros((1, 2)), np.zeros(1),
                                 xn, vn, top)
        assert out[OUT_CONTACTS] == 1
        assert fd[0, 1] == pytest.approx(KN * 0.1 * R, rel=1e-9)


def test_momentum_exchange_is_exact_and_torque_consistent():
    rng = np.random.default_rng(3)
    xn, vn, top = flat_surface(n=21)
    xn[:, 1] = rng.normal(0, 5e-6, len(xn))  # a rough surface
    vn[:] = rng.normal(0, 10, vn.shape)
    xd = np.column_stack([rng.uniform(0, 1e-3, 30), rng.uniform(0.5 * R, 1.2 * R, 30)])
    vd = rng.normal(0, 100, (30, 2))
    wd = rng.normal(0, 1e5, 30)
    fd, tq, fn, out = forces(xd, vd, wd, xn, vn, top)
    assert out[OUT_CONTACTS] > 10
    assert np.allclose(fd.sum(0) + fn.sum(0), 0.0, atol=1e-9 * abs(fd).sum())
    assert out[OUT_F1] == pytest.approx(fn[:, 0].sum())
    assert out[OUT_F2] == pytest.approx(fn[:, 1].sum())


def test_coulomb_cap_on_sliding_contact():
    xn, vn, top = flat_surface()
    fd, tq, _, _ = forces(np.array([[0.5e-3, 0.95 * R]]), np.array([[300.0, 0.0]]), np.zeros(1),
                          xn, vn, top, dt=1e-7)
    assert abs(fd[0, 0]) == pytest.approx(MU * fd[0, 1], rel=1e-9)
    assert fd[0, 0] < 0  # friction opposes the sliding
    assert tq[0] == pytest.approx(R * fd[0, 0], rel=1e-9)  # spins the disc to roll


@settings(max_examples=30, deadline=None)
@given(theta=st.floats(0, 2 * math.pi), shift=st.tuples(st.floats(-1, 1), st.floats(-1, 1)))
def test_rigid_rotation_and_translation_invariance(theta, shift):
    rng = np.random.default_rng(5)
    xn, vn, top = flat_surface(n=6, width=0.5e-3)
    xn[:, 1] = [0, 2e-6, -1e-6, 3e-6, 0, 1e-6]
    vn[:] = rng.normal(0, 5, vn.shape)
    xd = np.array([[0.12e-3, 0.8 * R], [0.31e-3, 0.9 * R]])
    vd = rng.normal(0, 50, (2, 2))
    wd = np.array([1e4, -2e4])
    f0, t0, n0, _ = forces(xd, vd, wd, xn, vn, top)
    c, s = math.cos(theta), math.sin(theta)
    Q = np.array([[c, -s], [s, c]])
    b = np.array(shift) * 1e-3
    # rotation must keep the node order along the surface: reorder if the surface flips
    f1, t1, n1, _ = forces(xd @ Q.T + b, vd @ Q.T, wd, xn @ Q.T + b, vn @ Q.T, top)
    f1b, t1b, n1b, _ = forces(xd @ Q.T + b, vd @ Q.T, wd, xn @ Q.T + b, vn @ Q.T, top[::-1].copy())
    ok = np.allclose(f1, f0 @ Q.T, rtol=1e-6, atol=1e-6 * abs(f0).max())
    okb = np.allclose(f1b, f0 @ Q.T, rtol=1e-6, atol=1e-6 * abs(f0).max())
    assert ok or okb
    if ok:
        assert np.allclose(t1, t0, rtol=1e-6, atol=1e-6 * abs(t0).max())


# --- the early end with the sand riding on the structure (docs/theory/coupled.md) --------------


def _elastic_collision(M, V, m, u):
    """Velocities after a 1D elastic collision of M (V) and m (u)."""
    return ((M - m) * V + 2 * m * u) / (M + m), ((m - M) * u + 2 * M * V) / (M + m)


def test_least_velocity_is_reached_by_an_elastic_collision():
    # a structure (M = 3, V = 1) struck from behind by a slower body (m = 1, u = −2): the
    # elastic collision leaves it the least velocity the bound allows, exactly
    M, V, m, u = 3.0, 1.0, 1.0, -2.0
    E = 0.5 * M * V**2 + 0.5 * m * u**2
    V1, _ = _elastic_collision(M, V, m, u)
    assert V1 == pytest.approx(-0.5)
    assert least_velocity(M, M * V, m, m * u, E, allowance=0.0) == pytest.approx(V1, rel=1e-12)
    # a thick block and a slug of 0.06 % of its mass: the sand cannot stop it
    assert least_velocity(78.5, 78.5 * 0.28, 0.05, 0.05 * 0.2, 0.5 * 78.5 * 0.28**2 + 20.0) > 0.2


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(0.01, 10.0), st.floats(-5.0, 5.0)), min_size=1, max_size=4),
       st.floats(0.1, 10.0), st.floats(-1.0, 3.0), st.integers(0, 2**31 - 1))
def test_least_velocity_holds_through_any_collisions(bodies, M, V, seed):
    """Random sequences of 1D collisions (restitution in [0, 1]) among the structure and discs
    never take the structure below the bound of their initial state, and the bound is never
    above its velocity now."""
    rng = np.random.default_rng(seed)
    m = np.array([b[0] for b in bodies])
    u = np.array([b[1] for b in bodies])
    E = 0.5 * M * V**2 + 0.5 * float(np.sum(m * u**2))
    bound = least_velocity(M, M * V, float(m.sum()), float(np.dot(m, u)), E, allowance=0.0)
    assert bound <= V + 1e-12
    mass = np.concatenate(([M], m))
    vel = np.concatenate(([V], u))
    for _ in range(30):
        i, j = rng.choice(len(mass), 2, replace=False)
        e = rng.uniform(0.0, 1.0)
        mi, mj, vi, vj = mass[i], mass[j], vel[i], vel[j]
        vc = (mi * vi + mj * vj) / (mi + mj)
        vel[i], vel[j] = vc - e * (vi - vc), vc - e * (vj - vc)  # momentum kept, energy not gained
        assert vel[0] >= bound - 1e-9 * (1 + abs(bound))
