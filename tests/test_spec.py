"""Spec validation: presets, base inheritance, unknown keys, bad values."""

import json
import math
import warnings

import pytest

from sandslug import params as P
from sandslug.errors import SpecError
from sandslug.pipeline import build_spec
from sandslug.targets.plate import CoreModulusWarning
from sandslug.spec import (PRESET_NAMES, collision_time, damping_from_restitution, load_preset,
                           load_spec_file, preset_dict, spec_from_dict, with_overrides)


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_presets_load(name):
    """A preset's file names itself and every value it sets reaches the spec (none is dropped
    or replaced by its base's)."""
    raw = preset_dict(name)
    sp = load_preset(name)
    assert raw.get("name") == name == sp.name
    for section, values in raw.items():
        if not isinstance(values, dict):
            continue
        part = getattr(sp, section)
        for key, value in values.items():
            if not isinstance(value, dict):
                assert getattr(part, key) == value, f"{name}: {section}.{key}"


@pytest.mark.parametrize("name", ["G-I", "G-II", "G-III", "G-IV"])
def test_reference_plates_reproduce_their_groups(name):
    sp = load_preset(name)
    d = sp.target.plate(sp.sand)
    g = d.groups()
    ref = P.REFERENCE_GEOMETRIES[name]
    assert g.sigma_bar == pytest.approx(ref["sigma_bar"]) and g.H_bar == pytest.approx(ref["H_bar"])
    assert g.psi == pytest.approx(0.7) and g.m_bar == pytest.approx(1.0)
    assert d.m_f == pytest.approx(8.0)  # 1 mm of steel (paper-notes C5)
    assert sp.target.face_thickness_for(sp.sand) == pytest.approx(1e-3)
    assert d.sigma_c == pytest.approx(ref["sigma_bar"] * 111.1e6, rel=1e-3)
    assert d.eta == pytest.approx(400.0, rel=1e-9)  # l = c/10 for every preset (Eq. 3.12)


def test_default_stiffness_and_collision_time():
    s = load_preset("rigid").sand
    kn = s.normal_stiffness()
    assert kn == pytest.approx(5.475e10)  # paper-notes C12
    te = collision_time(kn, 0.7, s.particle_mass / 2)
    assert te == pytest.approx(88e-9, rel=0.01)


@pytest.mark.parametrize("e", [0.3, 0.7, 0.95])
def test_damping_reproduces_restitution_analytically(e):
    kn, m = 5e10, 4e-5
    g = damping_from_restitution(kn, e, m)
    # Eq. (3.3) generalised: e = exp(−π γ/(2 ω_d)), ω_d = sqrt(K/m − γ²/4)
    wd = math.sqrt(kn / m - g * g / 4)
    assert math.exp(-math.pi * g / (2 * wd)) == pytest.approx(e, rel=1e-12)


def test_unknown_key_names_nearest(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "rigid"\n[sand]\nrho_barr = 0.3\n')
    with pytest.raises(SpecError, match=r"\[sand\]\.rho_barr.*rho_bar"):
        load_spec_file(f)


def test_malformed_toml_names_line(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[sand]\nheight = = 3\n')
    with pytest.raises(SpecError, match="line 2"):
        load_spec_file(f)


def test_missing_file():
    with pytest.raises(SpecError, match="does not exist"):
        load_spec_file("/nonexistent/x.toml")


@pytest.mark.parametrize("section,key,value,needle", [
    ("sand", "density", -1.0, "density"), ("sand", "rho_bar", 0.95, "rho_bar"),
    ("sand", "restitution", 1.5, "restitution"), ("sand", "restitution", 0.0, "restitution"),
    ("sand", "friction", -0.1, "friction"), ("sand", "diameter", 0.02, "diameter"),
    ("sand", "velocity", 0.0, "velocity"), ("target", "modulus", 0.0, "modulus"),
    ("target", "sigma_bar", -1.0, "sigma_bar"), ("target", "H_bar", 0.0, "H_bar"),
    ("run", "t_end_bar", 0.0, "t_end_bar"), ("target", "attachment", "glued", "attachment"),
])
def test_bad_values_are_named(section, key, value, needle):
    with pytest.raises(SpecError, match=needle):
        spec_from_dict({"base": "G-III", section: {key: value}})


def test_unknown_preset():
    with pytest.raises(SpecError, match="unknown preset 'G-V'.*G-IV"):
        spec_from_dict({"base": "G-V"})


# --- the [target] union: one model per kind (sandslug/targets/) ---------------------------------

def test_every_kind_is_registered_with_its_own_fields():
    import pkgutil

    from sandslug import targets as T
    from sandslug.spec import TargetSpec

    # the shipped 2D kinds are there; any other module of the package adds its own (a new kind
    # must not break these assertions: they take the kinds from the registry)
    assert {"rigid", "block", "plate", "beam"} <= set(T.KINDS)
    for kind, cls in T.TARGETS.items():
        assert cls.model_fields["kind"].default == kind
    modules = {m.name for m in pkgutil.iter_modules(T.__path__)
               if not m.name.startswith("_") and m.name not in T._SHARED}
    assert modules == {cls.__module__.rsplit(".", 1)[1] for cls in T.TARGETS.values()}
    assert set(T.TARGETS["rigid"].model_fields) == {"kind"}
    assert "cb_over_H" in T.TARGETS["block"].model_fields
    assert "cb_over_H" not in T.TARGETS["plate"].model_fields
    assert {"beam", "block", "plate"} <= set(T.structure_kinds())
    assert "rigid" not in T.structure_kinds()
    assert "plate" in T.kinds_with("sigma_bar") and "block" not in T.kinds_with("sigma_bar")
    assert "beam" in T.kinds_with("span") and "plate" not in T.kinds_with("span")
    # every key some kind takes (docs, sweeps)
    assert {"kind", "attachment", "cb_over_H", "sigma_bar", "core_layers"} <= set(TargetSpec.model_fields)
    for name in PRESET_NAMES:
        sp = load_preset(name)
        assert type(sp.target) is T.TARGETS[sp.target.kind]


def test_wrong_key_names_the_nearest_key_of_that_kind():
    from sandslug import targets as T

    with pytest.raises(SpecError, match=r"unknown key \[target\]\.sigma_barr.*did you mean 'sigma_bar'"):
        spec_from_dict({"base": "G-III", "target": {"sigma_barr": 0.3}})
    with pytest.raises(SpecError, match=r"\[target\]\.block_layer.*'block_layers'") as ei:
        spec_from_dict({"base": "block", "target": {"block_layer": 4}})
    assert "'plate'" not in str(ei.value)
    # a key of another kind says which kinds take it
    takes = ", ".join(T.kinds_with("attachment"))
    with pytest.raises(SpecError, match=rf"\[target\]\.attachment for kind 'rigid'.*{takes}"):
        spec_from_dict({"base": "rigid", "target": {"attachment": "attached"}})


@pytest.mark.parametrize("kind", ["beams", 3, True, [1]])
def test_wrong_kind_lists_the_valid_kinds(kind):
    from sandslug import targets as T

    with pytest.raises(SpecError) as ei:
        spec_from_dict({"base": "G-III", "target": {"kind": kind}})
    msg = str(ei.value)
    assert "[target].kind" in msg and all(k in msg for k in T.KINDS)
    assert "\n" not in msg


def test_changing_the_kind_keeps_only_the_keys_the_new_kind_takes():
    sp = spec_from_dict({"base": "block", "target": {"kind": "plate", "sigma_bar": 0.3,
                                                     "H_bar": 2.0}})
    assert sp.target.kind == "plate" and sp.target.sigma_bar == 0.3  # cb_over_H dropped
    sp = with_overrides(load_preset("G-III"), {"target": {"kind": "block", "cb_over_H": 2.0,
                                                          "attachment": "attached"}})
    assert sp.target.kind == "block" and sp.target.attachment == "attached"
    assert sp.target.modulus == load_preset("G-III").target.modulus
    assert with_overrides(sp, {"target": {"kind": "rigid"}}).target.model_dump() == {"kind": "rigid"}


def test_command_line_options_apply_to_the_kinds_that_take_them():
    from sandslug import targets as T
    from sandslug.pipeline import build_spec

    assert build_spec(None, "block", cb_over_H=2.0).target.block_thickness(
        load_preset("block").sand) == pytest.approx(20e-3)
    cb = " or ".join(T.kinds_with("cb_over_H"))
    with pytest.raises(SpecError, match=rf"--cb-over-H applies to a {cb} target, not 'plate'"):
        build_spec(None, "G-III", cb_over_H=2.0)
    att = " or ".join(T.kinds_with("attachment"))
    with pytest.raises(SpecError, match=rf"--attachment applies to a {att} target, not 'rigid'"):
        build_spec(None, "rigid", attachment="attached")
    assert build_spec(None, "G-II", attachment="attached").target.attachment == "attached"


def test_scales_and_lumped_answers_come_from_the_target():
    rig, blk, pl = load_preset("rigid"), load_preset("block"), load_preset("G-III")
    assert rig.target.scales(rig.sand) == (rig.sand.p0, rig.sand.I0, rig.sand.time_unit, None)
    assert blk.target.scales(blk.sand).eps_D is None
    assert pl.target.scales(pl.sand).eps_D == pl.target.eps_D
    assert rig.target.lumped(rig.sand) is None and blk.target.lumped(blk.sand) is None
    assert pl.target.lumped(pl.sand).regime in ("I", "II", "III", "IV")
    assert rig.target.default_t_end(rig.sand, "sand") == 1.6 * rig.sand.time_unit


def test_one_eps_s_and_one_sampling_policy():
    from sandslug.spec import DEFAULT_SAMPLES, RunSpec

    s = load_preset("rigid").sand
    d = load_preset("G-III").target.plate(load_preset("G-III").sand)
    assert s.eps_s == P.eps_s(s.rho_bar, s.rho_max) == 1.0 - s.rho_bar / s.rho_max
    assert d.eps_s == d.groups().eps_s == P.eps_s(d.rho_bar, d.rho_max)
    assert s.pulse_duration == s.eps_s * s.height / s.velocity
    r = RunSpec()
    assert r.sample_steps(1.0, 1e-5) == 100000 // DEFAULT_SAMPLES
    assert r.sample_steps(1.0, 0.1) == 1
    assert r.sample_interval(1.0, 1e-5) == 50 * 1e-5
    assert r.sample_interval(1.0, 1e-5, adaptive=True) == 1.0 / DEFAULT_SAMPLES
    assert RunSpec(sample_every=7).sample_interval(1.0, 1e-5, adaptive=True) == 7 * 1e-5


# --- a base preset plus a plate by dimensions, and the core-materials library (issue 11) ---------

G3 = load_preset("G-III")
G3_DIMS = G3.target.plate(G3.sand)  # c = 10.37 mm, ρ_c = 771.4 kg/m³, σ_c = 38.88 MPa, m_f = 8
MY_PLATE = {"face_thickness": 1e-3, "core_thickness": 20e-3, "core_density": 150.0,
            "core_strength": 5e6}


def _no_modulus_warning(fn):
    with warnings.catch_warnings():
        warnings.simplefilter("error", CoreModulusWarning)
        return fn()


def test_base_preset_plus_a_plate_by_dimensions():
    with pytest.warns(CoreModulusWarning, match="20 GPa"):
        sp = spec_from_dict({"base": "G-III", "target": dict(MY_PLATE)})
    t, d = sp.target, sp.target.plate(sp.sand)
    assert (t.sigma_bar, t.H_bar, t.psi, t.m_bar) == (None, None, None, None)
    assert (d.sigma_c, d.c, d.rho_c, d.m_f) == (5e6, 20e-3, 150.0, pytest.approx(8.0))
    assert d.H == pytest.approx(G3_DIMS.H)  # the base's sand stays
    assert t.attachment == G3.target.attachment


def test_set_one_dimension_on_a_preset_keeps_its_other_dimensions():
    with pytest.warns(CoreModulusWarning):
        sp = build_spec(None, "G-III", sets=["target.core_strength=5e6"])
    d = sp.target.plate(sp.sand)
    assert d.sigma_c == 5e6
    assert d.c == pytest.approx(G3_DIMS.c) and d.c == pytest.approx(10.37037e-3, rel=1e-6)
    assert d.m_f == pytest.approx(8.0) and d.rho_c == pytest.approx(G3_DIMS.rho_c)
    assert sp.target.face_thickness_for(sp.sand) == pytest.approx(1e-3)
    assert sp.target.sigma_bar is None
    # σ̄_c follows: 5 MPa/111.1 MPa
    assert d.groups().sigma_bar == pytest.approx(5e6 / G3_DIMS.sigma_c * 0.35)


def test_groups_replace_the_dimensions_of_a_lower_layer(tmp_path):
    f = tmp_path / "my.toml"
    f.write_text('[target]\nkind = "plate"\nface_thickness = 1e-3\ncore_thickness = 20e-3\n'
                 'core_density = 150.0\ncore_strength = 5e6\ncore_modulus = 0.2e9\n')
    sp = load_spec_file(f)
    g = sp.target.plate(sp.sand).groups()
    sp2 = with_overrides(sp, {"target": {"sigma_bar": 0.5}})
    t = sp2.target
    assert t.core_thickness is None and t.core_density is None and t.core_strength is None
    assert (t.sigma_bar, t.H_bar, t.psi, t.m_bar) == pytest.approx((0.5, g.H_bar, g.psi, g.m_bar))
    assert t.core_modulus == 0.2e9  # not a dimension: kept
    d2 = t.plate(sp2.sand)
    assert d2.c == pytest.approx(20e-3) and d2.m_f == pytest.approx(8.0)
    assert d2.sigma_c == pytest.approx(5e6 * 0.5 / g.sigma_bar)


@pytest.mark.parametrize("table", [
    {"sigma_bar": 0.3, "core_strength": 5e6},
    {"psi": 0.7, **MY_PLATE},
    {"H_bar": 1.0, "core_material": "alporas-230"},
])
def test_groups_and_dimensions_in_one_layer_are_an_error(table):
    with pytest.raises(SpecError, match="by groups .* or by dimensions .* not both") as ei:
        spec_from_dict({"base": "G-III", "target": table})
    assert "\n" not in str(ei.value)
    with pytest.raises(SpecError, match="not both"):
        build_spec(None, "G-III", sets=[f"target.{k}={v!r}".replace("'", '"')
                                        for k, v in table.items()])


def test_core_material_fills_the_core_and_given_keys_win():
    from sandslug.library import get

    m = get("divinycell-h200")
    sp = _no_modulus_warning(lambda: spec_from_dict({"base": "G-III", "target": {
        "core_thickness": 20e-3, "face_thickness": 1e-3, "core_material": "Divinycell-H200 ",
        "core_strength": 7e6}}))
    t = sp.target
    assert t.core_material == "divinycell-h200"
    assert (t.core_density, t.core_modulus, t.core_poisson, t.eps_D) == (
        m.density, m.modulus, m.poisson, m.eps_D)
    assert t.core_strength == 7e6  # given beside it: wins
    # spec.json (the full dump) validates to the same plate, without a warning
    again = _no_modulus_warning(lambda: spec_from_dict(json.loads(json.dumps(
        sp.model_dump(exclude_none=True)))))
    assert again.target.model_dump() == t.model_dump()
    # a later layer naming another core replaces the library values, keeps the given ones
    sp2 = with_overrides(sp, {"target": {"core_material": "alporas-230"}})
    a = get("alporas-230")
    assert (sp2.target.core_density, sp2.target.core_modulus) == (a.density, a.modulus)
    assert sp2.target.core_strength == a.strength  # the lower layer's 7e6 was a core property
    assert sp2.target.core_thickness == 20e-3


def test_core_material_on_a_preset_from_the_command_line():
    sp = _no_modulus_warning(lambda: build_spec(None, "G-III", sets=[
        'target.core_material="rohacell-71wf"']))
    d = sp.target.plate(sp.sand)
    assert d.rho_c == 75.0 and d.sigma_c == 1.7e6 and d.c == pytest.approx(G3_DIMS.c)
    assert sp.target.core_modulus == 0.105e9


def test_an_unknown_core_material_is_one_line_naming_the_nearest():
    with pytest.raises(SpecError) as ei:
        spec_from_dict({"base": "G-III", "target": {"core_material": "divinycel-h200"}})
    msg = str(ei.value)
    assert "\n" not in msg and "[target].core_material" in msg
    assert "did you mean 'divinycell-h200'" in msg and msg.count("core_material") == 1


def test_the_idealised_modulus_warning_only_for_dimensions_without_a_modulus():
    _no_modulus_warning(lambda: load_preset("G-III"))  # the paper's plates: by groups
    _no_modulus_warning(lambda: build_spec(None, "G-III", sets=["target.sigma_bar=0.5"]))
    _no_modulus_warning(lambda: spec_from_dict({"base": "G-III", "target": {
        **MY_PLATE, "core_modulus": 0.2e9}}))
    with pytest.warns(CoreModulusWarning) as rec:
        spec_from_dict({"target": {"kind": "plate", **MY_PLATE}})
    msg = str(rec[0].message)
    assert "20 GPa" in msg and "core_modulus" in msg and "core_material" in msg
    assert "\n" not in msg
