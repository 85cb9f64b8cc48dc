"""Every bad input: exit code 2 and one line naming the field, the value and what is valid; the
same rule through the API as a typed exception. Blow-ups: exit 3, message, kept files."""

import json
import os
import string

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from sandslug.errors import SandslugError, SpecError
from sandslug.run import run
from sandslug.spec import spec_from_dict
from sandslug.targets import KINDS

# (section, key, bad value, words the message must contain)
BAD_VALUES = [
    ("sand", "density", 0.0, "density"), ("sand", "density", -2700.0, "density"),
    ("target", "modulus", -1.0, "modulus"), ("target", "core_modulus", 0.0, "core_modulus"),
    ("sand", "diameter", 0.0, "diameter"), ("sand", "height", -1e-3, "height"),
    ("sand", "width", 0.0, "width"), ("sand", "velocity", -400.0, "velocity"),
    ("target", "core_strength", 0.0, "core_strength"),
    ("sand", "rho_bar", 0.0, "rho_bar"), ("sand", "rho_bar", 0.9, "rho_bar"),
    ("sand", "restitution", 0.0, "restitution"), ("sand", "restitution", 1.01, "restitution"),
    ("sand", "friction", -0.1, "friction"), ("sand", "diameter", 0.011, "diameter"),
    ("target", "H_bar", 0.0, "H_bar"), ("target", "sigma_bar", -0.1, "sigma_bar"),
    ("target", "attachment", "bolted", "attachment"), ("run", "t_end_bar", 0.0, "t_end_bar"),
    ("run", "t_end_bar", -1.0, "t_end_bar"),
]


def _base_for(section, key):
    if key in ("core_strength",):
        return {"base": "G-III", "target": {"sigma_bar": None, "H_bar": None,
                                            "core_thickness": 0.01, "core_density": 800.0}}
    if section == "target" and key in ("H_bar", "sigma_bar", "core_modulus"):
        return {"base": "G-III"}
    if key == "modulus":
        return {"base": "block"}
    return {"base": "rigid"}


@pytest.mark.parametrize("section,key,value,needle", BAD_VALUES)
def test_bad_value_api(section, key, value, needle):
    d = _base_for(section, key)
    d.setdefault(section, {})[key] = value
    d = {k: ({kk: vv for kk, vv in v.items() if vv is not None} if isinstance(v, dict) else v)
         for k, v in d.items()}
    with pytest.raises(SpecError) as ei:
        spec_from_dict(d)
    msg = str(ei.value)
    assert needle in msg and "\n" not in msg


@pytest.mark.parametrize("section,key,value,needle", BAD_VALUES[::3])
def test_bad_value_cli(cli, tmp_path, section, key, value, needle):
    d = _base_for(section, key)
    f = tmp_path / "s.toml"
    lines = [f'base = "{d["base"]}"']
    sec = dict(d.get(section, {}))
    sec[key] = value
    lines.append(f"[{section}]")
    for k, v in sec.items():
        if v is None:
            continue
        lines.append(f"{k} = {json.dumps(v)}")
    f.write_text("\n".join(lines) + "\n")
    r = cli("simulate", f, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("error: ") and needle in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("args,needle", [
    (["--preset", "G-V"], "unknown preset 'G-V'"),
    (["--preset", "G-III", "--attachment", "glued"], "--attachment 'glued'"),
    (["/nonexistent/spec.toml"], "does not exist"),
    (["--preset", "rigid", "--t-end-bar", "0"], "t_end_bar"),
    (["--preset", "rigid", "--set", "run.dt=1e-6"], "stability limit"),
    (["--preset", "G-III", "--set", "run.dt=1e-6"], "stability limit"),
    (["--preset", "G-III", "--cb-over-H", "2"], "--cb-over-H applies to a block target"),
    (["--preset", "rigid", "--set", "target.kind=beams"], "valid kinds: " + ", ".join(KINDS)),
    (["--preset", "rigid", "--set", "run.load=pulse"], "needs [target].kind beam or block or plate"),
    (["--preset", "rigid", "--set", "run.load=impulse"], "needs [target].kind beam or block or plate"),
    (["--preset", "clamped-monolithic", "--set", "run.load=impulse"], "needs target.initial_velocity"),
    (["--preset", "beam-impulse", "--t-end-bar", "2", "--t-end", "0.01"], "not both"),
])
def test_bad_command_lines(cli, tmp_path, args, needle):
    r = cli("simulate", *args, "--out", tmp_path / "o")
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_malformed_toml_and_unknown_key(cli, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('base = "rigid"\n[sand]\nheight = \n')
    r = cli("simulate", f, "--out", tmp_path / "o")
    assert r.returncode == 2 and "line 3" in r.stderr
    f.write_text('base = "rigid"\n[sand]\nfriciton = 0.3\n')
    r = cli("simulate", f, "--out", tmp_path / "o")
    assert r.returncode == 2 and "friciton" in r.stderr and "'friction'" in r.stderr


def test_output_dir_rules(cli, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o500)
    try:
        if os.access(ro, os.W_OK):  # root ignores permissions: use a path under a file instead
            f = tmp_path / "file"
            f.write_text("")
            target = f / "sub"
        else:
            target = ro / "sub"
        r = cli("simulate", "--preset", "rigid", "--out", target)
        assert r.returncode == 2
        assert "cannot be written" in r.stderr or "not a directory" in r.stderr
    finally:
        os.chmod(ro, 0o700)
    out = tmp_path / "run"
    spec = tmp_path / "s.toml"
    spec.write_text('base = "rigid"\n[sand]\nwidth = 2e-3\nheight = 2e-3\n[run]\nt_end_bar = 0.2\n')
    assert cli("simulate", spec, "--out", out).returncode == 0
    r = cli("simulate", spec, "--out", out)
    assert r.returncode == 2 and "--overwrite" in r.stderr
    assert cli("simulate", spec, "--out", out, "--overwrite").returncode == 0


def test_coarse_core_mesh_warns(cli, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\n[target]\ncore_layers = 8\n'
                 '[run]\nt_end_bar = 0.05\n')
    r = cli("simulate", f, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert "warning: the core's mesh" in r.stderr and "core_layers >= 20" in r.stderr


def test_api_refuses_unstable_dt_with_the_limit():
    sp = spec_from_dict({"base": "rigid", "run": {"dt": 1e-6}})
    with pytest.raises(SandslugError, match=r"stability limit [0-9.e-]+ s"):
        run(sp)


def test_blow_up_is_diagnosed_and_keeps_the_history(cli, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "rigid"\n[sand]\nwidth = 3e-3\nheight = 3e-3\n[run]\ndt = 2e-7\n')
    env = dict(os.environ, SANDSLUG_UNSAFE_DT="1")
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "sandslug.cli", "simulate", str(f), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 3, r.stderr
    assert "disc" in r.stderr and "t =" in r.stderr and "x =" in r.stderr
    assert "Traceback" not in r.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "blew up"
    assert (tmp_path / "o" / "history.csv").exists()


keys = st.sampled_from(["height", "width", "diameter", "density", "rho_bar", "velocity",
                        "restitution", "friction", "seed", "lateral", "stiffness", "kind",
                        "attachment", "sigma_bar", "H_bar", "cb_over_H", "t_end_bar", "dt",
                        "frames", "bogus", "core_layers"])
values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
                   st.text(string.ascii_letters, max_size=5), st.booleans(), st.none(),
                   st.lists(st.integers(), max_size=2))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(base=st.sampled_from([None, "rigid", "block", "G-I", "G-IV", "nope"]),
       sections=st.dictionaries(st.sampled_from(["sand", "target", "run", "extra"]),
                                st.dictionaries(keys, values, max_size=4), max_size=3))
def test_random_specs_raise_only_typed_errors(base, sections):
    d = dict(sections)
    if base is not None:
        d["base"] = base
    d = {k: {kk: vv for kk, vv in v.items() if vv is not None} for k, v in d.items()
         if isinstance(v, dict)} | ({"base": base} if base else {})
    try:
        sp = spec_from_dict(d)
    except SandslugError as e:
        assert "\n" not in str(e)
        return
    # a valid spec also builds its scenario without a traceback (or says why not)
    try:
        from sandslug.checks import check_run

        check_run(sp)
        if sp.target.kind == "plate":
            sp.target.plate(sp.sand).groups()
    except SandslugError as e:
        assert "\n" not in str(e)


def test_same_spec_and_seed_give_byte_identical_histories(cli, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\nseed = 4\n[run]\nt_end_bar = 0.4\n')
    a = cli("simulate", f, "--out", tmp_path / "a")
    b = cli("simulate", f, "--out", tmp_path / "b")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    ha, hb = (tmp_path / "a" / "history.csv").read_bytes(), (tmp_path / "b" / "history.csv").read_bytes()
    assert ha == hb
    f.write_text('base = "G-III"\n[sand]\nwidth = 2e-3\nseed = 5\n[run]\nt_end_bar = 0.4\n')
    c = cli("simulate", f, "--out", tmp_path / "c")
    assert c.returncode == 0 and (tmp_path / "c" / "history.csv").read_bytes() != ha


@pytest.mark.parametrize("preset,extra", [
    ("rigid", '[sand]\nwidth = 3e-3\nheight = 3e-3\n[run]\nt_end_bar = 1.0\n'),
    ("plate-pulse", '[sand]\nwidth = 2e-3\n[run]\nt_end_bar = 1.0\n'),
    ("beam-impulse", '[run]\nt_end = 1e-3\n'),  # the FE-only steppers' counters by name
])
def test_every_engine_resumes_bit_for_bit(cli, tmp_path, preset, extra):
    # the rigid target and the pulse run through the same time loop as the coupled runs
    f = tmp_path / "s.toml"
    f.write_text(f'base = "{preset}"\n' + extra)
    assert cli("simulate", f, "--out", tmp_path / "ref").returncode == 0
    r = cli("simulate", f, "--out", tmp_path / "b", "--checkpoint-every", "700")
    assert r.returncode == 0, r.stderr
    # pretend it died after its last checkpoint: resume from there, compare the result
    (tmp_path / "b" / "summary.json").unlink()
    r = cli("resume", tmp_path / "b")
    assert r.returncode == 0, r.stderr
    assert ((tmp_path / "b" / "history.csv").read_bytes()
            == (tmp_path / "ref" / "history.csv").read_bytes())
