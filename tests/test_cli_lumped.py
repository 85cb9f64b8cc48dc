"""The CLI contract of design.md for the lumped model: JSON keys, files, exit codes."""

import json

import numpy as np
import pytest
import xarray as xr

from sandslug.lumped import solve

KEYS = {"regime", "eps_c_max_over_eps_D", "t_bar_end", "t_bar_core_densified",
        "t_bar_sand_densified", "I_t_over_I0"}


def test_lumped_json_contract(cli):
    r = cli("lumped", "--sigma-bar", "0.35", "--H-bar", "1", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert KEYS <= d.keys()
    assert d["regime"] == "III" and d["t_bar_core_densified"] is None
    assert d["eps_c_max_over_eps_D"] == pytest.approx(solve(0.35, 1.0).eps_c_max_over_eps_D)
    assert d["t_bar_end"] == pytest.approx((1 - 0.2 / 0.9) / 0.35)


def test_lumped_json_regime_I_has_densification_time(cli):
    d = json.loads(cli("lumped", "--sigma-bar", "0.1", "--H-bar", "35", "--json").stdout)
    assert d["regime"] == "I" and d["t_bar_core_densified"] == pytest.approx(d["t_bar_end"])


@pytest.mark.parametrize("args,needle", [
    (["--sigma-bar", "-1", "--H-bar", "1"], "sigma_bar = -1"),
    (["--sigma-bar", "0.3", "--H-bar", "0"], "H_bar = 0"),
    (["--sigma-bar", "0.3", "--H-bar", "1", "--rho-bar", "0.95"], "rho_bar = 0.95"),
    (["--sigma-bar", "abc", "--H-bar", "1"], "--sigma-bar"),
    (["--sigma-bar", "0.3", "--H-bar", "1", "--psy", "2"], "--psy"),
    (["--H-bar", "1"], "--sigma-bar"),
])
def test_bad_lumped_input_is_one_line_exit_2(cli, args, needle):
    r = cli("lumped", *args, "--json")
    assert r.returncode == 2
    assert r.stderr.startswith("error: ") and needle in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_map_writes_contract_files(cli, tmp_path):
    out = tmp_path / "m"
    r = cli("map", "--n", "40", "--out", out)
    assert r.returncode == 0, r.stderr
    ds = xr.open_dataset(out / "regime_map.nc", engine="h5netcdf")
    assert set(ds.regime.dims) == {"H_bar", "sigma_bar"}
    assert set(np.unique(ds.regime.values)) == {1, 2, 3, 4}
    assert ((ds.eps_c_max_over_eps_D >= 0) & (ds.eps_c_max_over_eps_D <= 1)).all()
    assert (out / "regime_map.png").stat().st_size > 10_000
    # a second run into the same folder is refused unless --overwrite
    r2 = cli("map", "--n", "40", "--out", out)
    assert r2.returncode == 2 and "--overwrite" in r2.stderr
    assert cli("map", "--n", "40", "--out", out, "--overwrite").returncode == 0


def test_map_unwritable_output(cli, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    r = cli("map", "--n", "10", "--out", f)
    assert r.returncode == 2 and "not a directory" in r.stderr
