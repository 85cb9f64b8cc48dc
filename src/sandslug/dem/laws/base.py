"""The generic contact-law functions the kernels call, and the registry that resolves them by the
type of the law's parameters (see :mod:`sandslug.dem.laws`)."""

from __future__ import annotations

import inspect

from numba.extending import overload

# the disc kernels' functions (2D, the scalar tangential spring along t)
SIGNATURES_2D = {
    "normal_force": ("law", "m_eff", "delta", "ddelta"),
    "tangential_force": ("law", "mu", "xs", "vt", "dt", "fn"),
    "normal_energy": ("law", "delta"),
    "tangential_energy": ("law", "a", "b"),
}
# the contact record's functions (spheres; the record carries r_eff; s, n, vt are 3-tuples)
SIGNATURES_REC = {
    "record_normal": ("law", "m_eff", "r_eff", "delta", "ddelta"),
    "record_tangential": ("law", "mu", "r_eff", "delta", "fn", "dt", "s", "n", "vt"),
    "record_energy": ("law", "r_eff", "delta", "s2"),
}
_SIGNATURES = {**SIGNATURES_2D, **SIGNATURES_REC}
_IMPL: dict[type, dict] = {}


def register(params_type: type, **impls) -> None:
    """Make ``params_type`` (a law's kernel parameters) dispatch to ``impls`` (plain Python
    functions named as in :data:`_SIGNATURES`, with those argument names): the whole set of the
    disc kernels (:data:`SIGNATURES_2D`), of the contact record (:data:`SIGNATURES_REC`), or
    both. A law without the disc set cannot run discs (its module says why)."""
    got_sets = [set(sig) for sig in (SIGNATURES_2D, SIGNATURES_REC) if set(sig) <= set(impls)]
    if not got_sets or set(impls) != set().union(*got_sets):
        raise TypeError(f"a contact law implements {sorted(SIGNATURES_2D)} and/or "
                        f"{sorted(SIGNATURES_REC)}, got {sorted(impls)}")
    for name, fn in impls.items():
        got = tuple(inspect.signature(fn).parameters)
        if got != _SIGNATURES[name]:
            raise TypeError(f"{fn.__qualname__}{got}: {name} takes {_SIGNATURES[name]}")
    _IMPL[params_type] = impls


def _impl(name: str, law):
    """The registered implementation of ``name`` for the numba type of ``law`` (None: not ours)."""
    impls = _IMPL.get(getattr(law, "instance_class", None))
    return None if impls is None else impls.get(name)


def normal_force(law, m_eff, delta, ddelta):
    """(F_n, dashpot coefficient) of a contact; see the module docstring (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


def tangential_force(law, mu, xs, vt, dt, fn):
    """(F_s, new spring displacement) of a contact; see the module docstring (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


def normal_energy(law, delta):
    """Energy of the normal spring at overlap δ (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


def tangential_energy(law, a, b):
    """Energy of the tangential spring at displacement δ_s = a = b (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


@overload(normal_force, inline="always")
def _ov_normal_force(law, m_eff, delta, ddelta):
    return _impl("normal_force", law)


@overload(tangential_force, inline="always")
def _ov_tangential_force(law, mu, xs, vt, dt, fn):
    return _impl("tangential_force", law)


@overload(normal_energy, inline="always")
def _ov_normal_energy(law, delta):
    return _impl("normal_energy", law)


@overload(tangential_energy, inline="always")
def _ov_tangential_energy(law, a, b):
    return _impl("tangential_energy", law)



def record_normal(law, m_eff, r_eff, delta, ddelta):
    """(F_n, dashpot coefficient) of a contact record (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


def record_tangential(law, mu, r_eff, delta, fn, dt, s, n, vt):
    """(F_s (3 numbers), new spring (3 numbers)) as one flat 6-tuple, of a contact record: the spring s advanced
    by the slip velocity vt over dt, turned into the tangent plane of the normal n, capped at
    μ|F_n| (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


def record_energy(law, r_eff, delta, s2):
    """(normal, tangential) spring energy of a record with |s|² = s2 (kernels only)."""
    raise NotImplementedError("a kernel-only function (numba)")


@overload(record_normal, inline="always")
def _ov_record_normal(law, m_eff, r_eff, delta, ddelta):
    return _impl("record_normal", law)


@overload(record_tangential, inline="always")
def _ov_record_tangential(law, mu, r_eff, delta, fn, dt, s, n, vt):
    return _impl("record_tangential", law)


@overload(record_energy, inline="always")
def _ov_record_energy(law, r_eff, delta, s2):
    return _impl("record_energy", law)
