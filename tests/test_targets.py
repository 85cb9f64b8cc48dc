"""What a target knows about its own structure (sandslug/targets/): the core found by its role,
not its position, and the end times from its layers (no model needed)."""

import numpy as np
import pytest

from sandslug.fe import materials as M
from sandslug.scenarios.model import build_model
from sandslug.scenarios.pulse import fe_frame
from sandslug.fe import solver as S
from sandslug.spec import PRESET_NAMES, load_preset
from sandslug.targets.structure import CORE, StructureTarget

STRUCTURES = [n for n in PRESET_NAMES if load_preset(n).target.has_structure]


def _crush_layer(mesh, role: str, strain: float) -> np.ndarray:
    """Node positions with the layer of ``role`` compressed uniformly by ``strain`` (the layers
    above it moved down rigidly, those below it left)."""
    lo, hi = mesh.layer_bounds(role)
    y0, y1 = mesh.x[lo, 1].mean(), mesh.x[hi, 1].mean()
    x = mesh.x.copy()
    y = mesh.x[:, 1]
    inside = (y > y0) & (y < y1)
    x[inside, 1] = y0 + (y[inside] - y0) * (1.0 - strain)
    x[y >= y1, 1] -= strain * (y1 - y0)
    return x


@pytest.mark.parametrize("name", ["G-III", "clamped-sandwich"])
def test_the_core_is_the_layer_named_core_wherever_it_lies(name):
    sp = load_preset(name)
    model = build_model(sp)
    mesh = model.mesh
    roles = [ly.role for ly in mesh.layers]
    assert roles.count(CORE) == 1
    # the plate's core lies on the foundation, the sandwich beam's between its faces
    assert roles.index(CORE) == (0 if name == "G-III" else 1)
    x = _crush_layer(mesh, CORE, 0.25)
    assert sp.target.core_compression(mesh, x) == pytest.approx(0.25, rel=1e-12)
    # the layer measure of every structure (a beam's own is its crush at mid-span: the same here)
    assert StructureTarget.core_compression(sp.target, mesh, x) == pytest.approx(0.25, rel=1e-12)
    # crushing a face instead leaves the core layer's compression at 0 (the old bottom-layer
    # measure read the sandwich beam's back face)
    face = roles[0] if name == "clamped-sandwich" else roles[1]
    xf = _crush_layer(mesh, face, 0.25)
    assert StructureTarget.core_compression(sp.target, mesh, xf) == pytest.approx(0.0, abs=1e-12)
    if name == "clamped-sandwich":  # the beam's own: the whole depth's crush at mid-span over c
        h_b = mesh.layers[0].thickness
        assert sp.target.core_compression(mesh, xf) == pytest.approx(
            0.25 * h_b / sp.target.core_thickness, rel=1e-9)


def test_a_structure_without_a_core_has_no_compression():
    sp = load_preset("block")
    mesh = build_model(sp).mesh
    assert mesh.layer_bounds(CORE) is None
    x = mesh.x.copy()
    x[:, 1] *= 0.5
    assert sp.target.core_compression(mesh, x) == 0.0


@pytest.mark.parametrize("name", STRUCTURES)
def test_transit_time_from_the_layers_is_the_built_models(name):
    # the end times come from the target's layers and materials alone: bit for bit what the
    # built model's mesh and material table give
    sp = load_preset(name)
    model = build_model(sp)
    from_model = sum(ly.thickness / M.p_wave_speed(model.mtab[ly.material])
                     for ly in model.mesh.layers)
    assert sp.target.transit_time(sp.sand) == from_model
    c = M.p_wave_speed(model.mtab[0])
    assert c == pytest.approx(np.sqrt(M.constrained_modulus(model.mtab[0][M.E], model.mtab[0][M.NU])
                                      / model.mtab[0][M.RHO]), rel=1e-14)


def test_frames_carry_the_built_models_reference():
    sp = load_preset("clamped-sandwich")
    model = build_model(sp)
    st = S.init_state(model)
    st.x[:, 1] -= 1e-3
    fr = fe_frame(model, st)
    assert fr.reference is model.mesh.x
    np.testing.assert_allclose(fr.nodes - fr.reference, np.tile([0.0, -1e-3], (len(fr.nodes), 1)),
                               rtol=0, atol=1e-15)
    assert fr.cell_material.shape == (len(fr.cells()[1]),)
    assert set(fr.cell_material) == {0, 1}  # faces' steel and the core's foam
