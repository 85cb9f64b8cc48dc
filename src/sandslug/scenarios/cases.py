"""Validation cases of the FE engine (tests, docs and benchmarks share them).

Quasi-1D models are one element wide: with u_1 = 0 on both sides and a uniform load the
solution is exactly one-dimensional (uniaxial strain), so the lateral size does not matter.
"""

from __future__ import annotations

import math

from ..fe import materials as M
from ..fe import solver as S
from ..fe.mesh import Layer, structured_mesh
from ..fe.supports import make_supports
from ..spec import load_preset, with_overrides
from .pulse import run_pulse_model
from .model import build_model


def block_spec(cb_over_H: float, attachment: str = "attached", layers: int = 40, **run):
    s = load_preset("block-pulse")
    return with_overrides(s, {
        "target": {"cb_over_H": cb_over_H, "attachment": attachment, "block_layers": layers,
                   "lateral_size": s.sand.width},
        "run": {"sample_every": 1, **run},
    })


def run_block(cb_over_H, attachment="attached", t_end=None, layers=40, **run):
    spec = block_spec(cb_over_H, attachment, layers, **run)
    model = build_model(spec)
    return spec, model, run_pulse_model(spec, model, t_end=t_end)


def c_p(E=210e9, nu=0.3, rho=8000.0):
    """The plane-strain P-wave speed of an elastic solid (steel by default)."""
    return M.p_wave_speed(M.elastic(rho, E, nu).row)


def tau_bar(spec):
    s = spec.sand
    cb = spec.target.block_thickness(s)
    return s.eps_s * s.height * math.sqrt(spec.target.modulus / spec.target.density) / (cb * s.velocity)


def foam_column(c=10e-3, layers=40, rho_c=771.0, sigma_c=5e6, eps_D=0.8, v=100.0,
                shock_width=0.1, E_t=2e9, width=1e-3, attachment="attached"):
    """A foam core (one element wide) whose top is driven at v_2 = −v (a rigid striker at v).

    η from the shock width l = shock_width × c (Eq. 3.12 with v_0 → v)."""
    eta = rho_c * v * shock_width * c / eps_D
    foam = M.foam(rho_c, 20e9, 0.25, sigma_c, eps_D, E_t, eta)
    mesh = structured_mesh(width, [Layer(c, layers, 0)], width)
    return S.FEModel(mesh, [foam], make_supports(mesh, attachment, drive_top=-v))
