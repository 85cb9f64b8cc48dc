"""Contact laws: the seam through which every DEM kernel computes a contact's forces and energy.

The sphere kernels (:mod:`sandslug.dem.contact3d`) go through the contact record instead:
geometry makes one record per touching pair (normal n, overlap δ, relative velocity, r_eff,
m_eff, the pair's spring), and three functions turn a record into force and new history:
``record_normal(law, m_eff, r_eff, delta, ddelta)``, ``record_tangential(law, mu, r_eff, delta,
fn, dt, s, n, vt)`` (s, n, vt 3-tuples; returns (F_s, s')) and ``record_energy(law, r_eff,
delta, s2)``. A law registers the disc set, the record set, or both (:mod:`.hertz`: spheres only).

The kernels (disc–disc and disc–wall in :mod:`sandslug.dem.contact`, disc–structure in
:mod:`sandslug.coupling`) never write a force law themselves; they call the four generic functions
below with the law's parameters ``law`` (a NamedTuple of floats) as first argument:

==============================================  ===============================================
``normal_force(law, m_eff, delta, ddelta)``     (F_n, c): the normal force on the disc along the
                                                contact normal for overlap δ and overlap rate δ̇,
                                                and the dashpot coefficient c (F_n's δ̇ term is
                                                c δ̇; the dashpot dissipates c δ̇²)
``tangential_force(law, mu, xs, vt, dt, fn)``   (F_s, δ_s'): the tangential force along the
                                                tangent t and the new spring displacement, from the
                                                old one δ_s, the slip rate and the friction μ of
                                                this contact type
``normal_energy(law, delta)``                   the energy stored in the normal spring
``tangential_energy(law, a, b)``                the energy stored in the tangential spring at
                                                δ_s = a = b; the wall sums pass (δ_s², 1), which
                                                for a quadratic spring (½K_s a b) rounds as the
                                                recorded histories did (tests/test_golden.py)
==============================================  ===============================================

numba resolves each call by the *type* of ``law``: every law module defines its own parameter
NamedTuple and registers plain-Python implementations of the four functions for it
(:func:`.base.register`; the implementations take the same argument names as above). Kernels
compiled for one law's parameter type run that law; nothing else in the engine names a law.

**Adding a contact law** = one new module beside :mod:`.hooke` that defines

* its kernel parameters (a NamedTuple of floats; the fields the kernels read by name are
  ``mu``, ``mu_w`` and ``mu_lat``, the friction between discs, against the target or the
  structure, and against the lateral walls),
* the four functions above and a ``register(Params, ...)`` call,
* its Python-side description (like :class:`.hooke.ContactModel`: the numbers of a spec, a
  ``params()`` method that returns the NamedTuple, ``t_e(m_eff)`` and ``gamma_n(m_eff)`` for the
  time step and the reports) and its closed forms,

plus one entry in :data:`LAWS` and, in ``sandslug.scenarios.sand``, the spec field that picks it.
"""

from __future__ import annotations

from . import hertz, hooke
from .base import (normal_energy, normal_force, record_energy, record_normal, record_tangential,
                   register, tangential_energy, tangential_force)

# name -> law module (its model, kernel parameters, closed forms); `sand.contact_law` picks one
LAWS = {"hooke": hooke, "hertz_mindlin": hertz}

__all__ = ["normal_force", "tangential_force", "normal_energy", "tangential_energy", "register",
           "record_normal", "record_tangential", "record_energy", "LAWS", "hooke", "hertz"]
