"""sandslug reproduce: figure files, NetCDF contents, the regime rule, the report."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import xarray as xr

from sandslug import report
from sandslug.errors import SandslugError
from sandslug.reproduce import (FIGURES, Config, classify_regime, needed_points, parse_figs,
                                reproduce, spot_points)

ES = 1.0 - 0.2 / 0.9  # ε_s
V0 = 400.0


@pytest.fixture(scope="module")
def lumped_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    files = reproduce(["5a", "6b"], out, quick=True, workers=0, coupled=False, progress=False)
    return out, files


def test_lumped_figures_files_and_netcdf(lumped_out):
    out, files = lumped_out
    for f in ("fig5a.png", "fig5a.nc", "fig6b.png", "fig6b.nc", "report.html"):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
        assert out / f in files
    with xr.open_dataset(out / "fig5a.nc", engine="h5netcdf") as ds:
        assert set(ds["regime"].dims) == {"H_bar", "sigma_bar"}
        assert set(np.unique(ds["regime"].values)) == {1, 2, 3, 4}
        assert ds.attrs["psi"] == pytest.approx(0.7)
    with xr.open_dataset(out / "fig6b.nc", engine="h5netcdf") as ds:
        for h in ("0_2", "1", "10"):
            e = ds[f"eps_c_max_over_eps_D__lumped_H{h}"].values
            assert np.nanmax(e) <= 1.0 + 1e-9 and np.nanmin(e) >= 0.0
        # regime IV (σ̄_c ≥ 1): no compression
        s = ds["sigma_bar__lumped_H1"].values
        assert np.all(ds["eps_c_max_over_eps_D__lumped_H1"].values[s >= 1.0] == 0.0)
    facts = json.loads((out / "facts" / "fig5a.json").read_text())
    lum = {r["quantity"].split(" ")[0]: r["ours"] for r in facts["rows"] if "lumped regime" in
           r["quantity"]}
    assert lum == {"G-I": "I", "G-II": "II", "G-III": "III", "G-IV": "IV"}


def test_report_self_contained_one_row_per_figure(lumped_out):
    out, _ = lumped_out
    text = (out / "report.html").read_text()
    assert not re.search(r'src="(http|file|/|\.)', text)
    assert "http://" not in text and "https://" not in text
    assert text.count('src="data:image/png;base64,') == 2
    for f in ("5a", "6b"):
        assert f'id="fig{f}"' in text
    assert text.count("<table>") == 2


def test_unknown_figure_is_a_one_line_error():
    with pytest.raises(SandslugError) as e:
        parse_figs(["5a", "7"])
    msg = str(e.value)
    assert "\n" not in msg and "7" in msg and all(f in msg for f in FIGURES)
    assert parse_figs(["all"]) == list(FIGURES)
    assert parse_figs(["fig13", "5A"]) == ["5a", "13"]


def _history(t_core=None, t_slug=0.8, eps_max=1.0, plastic=True):
    """Synthetic history: contact from t̄ = 0.05; face speed so that ∫(1 − v_f)dt̄ = ε_s at t_slug."""
    t = np.linspace(0.0, 5.0, 5001)
    pf = np.where(t > 0.05, 1.0, 0.0)
    vf = np.zeros_like(t)
    # constant v_f/v_0 = 1 − ε_s/(t_slug − 0.05) after contact
    vfr = 1.0 - ES / (t_slug - 0.05)
    vf[t > 0.05] = vfr
    face_velocity = -vf * V0  # model axes: negative towards the foundation
    if t_core is None:
        eps = eps_max * 0.8 * np.minimum(t / 2.0, 1.0)
    else:
        eps = 0.8 * np.minimum(t / t_core, 1.0) * eps_max
    epl = eps * (1.0 if plastic else 0.0) + (0.0 if plastic else 0.005 * np.sin(t) ** 2)
    return t, eps, epl, pf, face_velocity


def test_classifier_on_synthetic_histories():
    # full densification before the slug densified: I
    reg, info = classify_regime(*_history(t_core=0.3, t_slug=0.8), v0=V0)
    assert reg == "I" and info["t_bar_core_densified"] == pytest.approx(0.3 * 0.95, abs=2e-3)
    assert info["t_bar_slug_densified"] == pytest.approx(0.8, abs=2e-3)
    # after: II
    reg, _ = classify_regime(*_history(t_core=3.0, t_slug=1.0), v0=V0)
    assert reg == "II"
    # never fully densified: III
    reg, _ = classify_regime(*_history(t_core=None, eps_max=0.4), v0=V0)
    assert reg == "III"
    # no plastic strain (elastic < 1 % of ε_D): IV
    reg, _ = classify_regime(*_history(t_core=None, eps_max=0.005, plastic=False), v0=V0)
    assert reg == "IV"


def test_spot_points_straddle_the_lumped_boundaries():
    from sandslug.lumped import regime_map

    cfg = Config.make(True)
    pts = spot_points(cfg, 0.7, cfg.spot_H_a)
    assert len(pts) >= 40
    # each boundary has a point on either side: both regimes appear at every H̄
    for hb in cfg.spot_H_a:
        s = sorted(p[1] for p in pts if p[0] == hb)
        r = regime_map(sigma_bar=np.array(s), H_bar=[hb])["regime"].values.ravel()
        assert len(set(r.tolist())) >= 2


def test_quick_set_is_smaller_and_shares_runs():
    full = needed_points(list(FIGURES), Config.make(False))
    quick = needed_points(list(FIGURES), Config.make(True))
    assert len(quick) < len(full)
    assert all(v["sand.width"] == 4e-3 for _, v in quick)
    keys = [(b, json.dumps(v, sort_keys=True)) for b, v in full]
    assert len(keys) == len(set(keys))  # no run twice


def test_compare_rows():
    assert report.compare({"paper": 1.0, "ours": 1.05, "tol": 0.1})[1] == "ok"
    assert report.compare({"paper": 1.5, "ours": 1.1, "tol": 0.1})[1] == "bad"
    assert report.compare({"paper": [1.05, 1.1], "ours": 1.07, "tol": 0.05})[1] == "ok"
    assert report.compare({"paper": "steep", "ours": 0.4, "tol": None})[1] == "na"


def test_cli_unknown_figure_exit_2(cli, tmp_path):
    r = cli("reproduce", "7", "--out", tmp_path / "o")
    assert r.returncode == 2
    err = r.stderr.strip()
    assert err.startswith("error:") and "\n" not in err and "valid:" in err


def test_coupled_figure_end_to_end(tmp_path, monkeypatch):
    """Fig. 16 (G-IV, two cheap coupled runs in-process): files, regime, snapshots, resume."""
    import sandslug.reproduce as R

    make = R.Config.make
    monkeypatch.setattr(R.Config, "make", classmethod(
        lambda cls, quick: make(quick).__class__(**{**make(quick).__dict__, "width": 3e-3})))
    files = reproduce(["16"], tmp_path, quick=True, workers=0, progress=False)
    assert (tmp_path / "fig16.png").is_file() and (tmp_path / "fig16.nc").is_file()
    facts = json.loads((tmp_path / "facts" / "fig16.json").read_text())
    row = {r["quantity"]: r["ours"] for r in facts["rows"]}
    assert row["regime shown by the coupled run"] == "IV"
    with xr.open_dataset(tmp_path / "fig16.nc", engine="h5netcdf") as ds:
        assert len(json.loads(ds.attrs["frames"])) == R.FRAMES - 1
        assert float(ds["I_t_over_I0__run"].max()) > 1.0
    meta = json.loads((tmp_path / "facts" / "meta.json").read_text())
    assert meta["ran"] == 2 and meta["failed"] == 0
    text = (tmp_path / "report.html").read_text()
    assert text.count('src="data:image/png;base64,') == 1 and 'id="fig16"' in text
    # a second call reuses both runs
    reproduce(["16"], tmp_path, quick=True, workers=0, progress=False)
    assert json.loads((tmp_path / "facts" / "meta.json").read_text())["ran"] == 0
    assert tmp_path / "report.html" in files


def test_a_failing_figure_leaves_the_others(tmp_path, monkeypatch):
    import sandslug.reproduce as R

    def boom(*a, **k):
        raise RuntimeError("synthetic")

    monkeypatch.setattr(R, "_fig6b", boom)
    with pytest.raises(SandslugError) as e:
        reproduce(["5a", "6b"], tmp_path, quick=True, workers=0, coupled=False, progress=False)
    assert "6b" in str(e.value) and "\n" not in str(e.value)
    assert (tmp_path / "fig5a.png").is_file()
    text = (tmp_path / "report.html").read_text()
    assert 'id="fig6b"' in text and "synthetic" in text
    assert text.count('src="data:image/png;base64,') == 1
