"""Neighbour search: the Verlet/cell list gives the brute-force forces, carries tangential springs
over rebuilds, and is rebuilt only on relative displacement."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sandslug.dem.arrays import LATERAL_OPEN, LATERAL_PERIODIC, Box, Discs, Pairs, Walls
from sandslug.dem.integrate import compute_forces
from sandslug.dem.laws.hooke import ContactModel
from sandslug.dem.neighbours import all_pairs, build_pairs, displacement_halfdiag
from sandslug.dem.state import DemSystem

R = 1e-4
M = 2700 * math.pi * R**2
MD = ContactModel(kn=5.475e10, restitution=0.7, friction=0.5, wall_friction=0.5)


def _forces(x, v, w, r, m, pi, pj, xi, lateral, width):
    n = x.shape[0]
    f = np.zeros((n, 2))
    tq = np.zeros(n)
    fw = np.zeros((4, 2))
    xiw = np.zeros((n, 4))
    d = Discs(x, v, w, f, tq, r, m, 0.5 * m * r**2)
    p = Pairs(pi, pj, xi, x.copy())
    box = Box(True, 0.0, lateral, float(width), math.inf, 0.0)
    npc, _ = compute_forces(d, p, Walls(xiw, np.zeros((4, 2)), fw), MD.params(), box, 1e-9)
    return f, tq, npc


@settings(max_examples=12, deadline=None)
@given(n=st.integers(2, 300), seed=st.integers(0, 2**31 - 1),
       density=st.floats(0.05, 1.0), periodic=st.booleans(),
       polydisperse=st.booleans())
def test_list_forces_equal_brute_force(n, seed, density, periodic, polydisperse):
    rng = np.random.default_rng(seed)
    r = R * (rng.uniform(0.5, 1.5, n) if polydisperse else np.ones(n))
    side = math.sqrt(n * math.pi * R**2 / density)
    width = max(side, 8.1 * r.max())  # periodic needs W > 2 (2 r_max + skin)
    x = np.column_stack([rng.uniform(0, width, n), rng.uniform(0, side, n)])
    v = rng.normal(0, 5.0, (n, 2))
    w = rng.normal(0, 1e4, n)
    m = 2700 * math.pi * r**2
    lateral = LATERAL_PERIODIC if periodic else LATERAL_OPEN
    skin = float(rng.uniform(0.1, 1.0) * 2 * R)
    e = np.empty(0, np.int64)
    pi, pj, xi = build_pairs(x, r, skin, periodic, width, e, e, np.empty(0))
    assert (np.diff(pi) >= 0).all() and (pi < pj).all()
    bi, bj = all_pairs(n)
    f1, t1, c1 = _forces(x, v, w, r, m, pi, pj, xi.copy(), lateral, width)
    f2, t2, c2 = _forces(x, v, w, r, m, bi, bj, np.zeros(bi.size), lateral, width)
    assert c1 == c2
    scale = max(1e-30, np.abs(f2).max())
    np.testing.assert_allclose(f1, f2, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(t1, t2, rtol=0, atol=1e-12 * max(1e-30, np.abs(t2).max()))
    # every pair within r_i + r_j + skin is listed, and nothing else
    dx = x[bi, 0] - x[bj, 0]
    if periodic:
        dx -= width * np.rint(dx / width)
    near = np.hypot(dx, x[bi, 1] - x[bj, 1]) < r[bi] + r[bj] + skin
    assert near.sum() == pi.size


def test_tangential_history_survives_rebuild():
    rng = np.random.default_rng(0)
    n = 200
    x = np.column_stack([rng.uniform(0, 3e-3, n), rng.uniform(0, 3e-3, n)])
    r = np.full(n, R)
    e = np.empty(0, np.int64)
    pi, pj, xi = build_pairs(x, r, 0.5 * R, False, 0.0, e, e, np.empty(0))
    xi = rng.normal(size=pi.size)
    # move a few discs and reorder nothing: persisting pairs keep their spring
    x2 = x + rng.normal(0, 0.05 * R, x.shape)
    qi, qj, qx = build_pairs(x2, r, 0.5 * R, False, 0.0, pi, pj, xi)
    old = {(a, b): s for a, b, s in zip(pi, pj, xi)}
    carried = 0
    for a, b, s in zip(qi, qj, qx):
        if (a, b) in old:
            assert s == old[(a, b)]
            carried += 1
        else:
            assert s == 0.0
    assert carried > 0.8 * pi.size


def test_rigid_translation_does_not_trigger_rebuild():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1e-3, (50, 2))
    assert displacement_halfdiag(x + np.array([5e-3, -7e-3]), x) == pytest.approx(0.0, abs=1e-18)
    y = x.copy()
    y[3, 0] += 2e-5
    assert displacement_halfdiag(y, x) == pytest.approx(1e-5)


def test_uniform_slug_flight_needs_no_rebuilds_and_walls_need_no_list():
    """A slug in free flight (no relative motion) never rebuilds; a disc far from every other
    disc still hits the lateral wall (walls do not use the pair list)."""
    x = np.array([[0.5e-3, 1e-3], [2e-3, 1e-3], [R * 0.99 + 0.0, 3e-3]])
    v = np.array([[0.0, -400.0], [0.0, -400.0], [-1.0, -400.0]])
    s = DemSystem(x=x[:2], v=v[:2], r=np.full(2, R), m=np.full(2, M), model=MD, dt=1e-9,
                  width=3e-3, lateral="walls", has_target=True)
    s.advance(1000)
    assert s.n_rebuilds == 1  # the initial build only
    s2 = DemSystem(x=x, v=v, r=np.full(3, R), m=np.full(3, M), model=MD, dt=1e-9,
                   width=3e-3, lateral="walls", has_target=False)
    s2.advance(10)
    assert s2.J[1, 0] < 0  # the left wall was pushed in −x_1
    assert s2.v[2, 0] > -1.0


def test_runaway_disc_does_not_blow_up_the_grid():
    x = np.array([[0.0, 0.0], [1.0, 1e3], [R, 0.0]])
    pi, pj, _ = build_pairs(x, np.full(3, R), 0.1 * R, False, 0.0,
                            np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0))
    assert list(zip(pi, pj)) == [(0, 2)]
