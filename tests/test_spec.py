"""Spec validation: presets, base inheritance, unknown keys, bad values."""

import math

import pytest

from sandslug import params as P
from sandslug.errors import SpecError
from sandslug.spec import (PRESET_NAMES, collision_time, damping_from_restitution, load_preset,
                           load_spec_file, spec_from_dict)


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_presets_load(name):
    sp = load_preset(name)
    assert sp.name == name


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
