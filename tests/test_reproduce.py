"""sandslug reproduce: figure files, NetCDF contents, the registry, the paper values, the report."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from sandslug.cli import app
from sandslug.errors import SandslugError
from sandslug.studies import FIGURES, Config, figure, needed_points, parse_figs, report, reproduce
from sandslug.studies import points as pts_mod
from sandslug.studies.blocks import mean_p_f_bar
from sandslug.studies.facts import row, write_facts
from sandslug.studies.points import spot_points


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


class _Links(HTMLParser):
    """The ids of a page, and the links of its disagreements list (ol.dis) with their text."""

    def __init__(self):
        super().__init__()
        self.ids, self.dis, self._in, self._a = set(), [], False, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "ol" and a.get("class") == "dis":
            self._in = True
        elif tag == "a" and self._in:
            self._a = [a.get("href", ""), ""]
            self.dis.append(self._a)

    def handle_endtag(self, tag):
        if tag == "ol":
            self._in = False
        elif tag == "a":
            self._a = None

    def handle_data(self, data):
        if self._a is not None:
            self._a[1] += data


def test_report_lists_each_disagreement_first_with_a_link(tmp_path):
    cfg = Config.make(True)
    bad = [row("G-II: I_t^max/I_0", 1.5, 1.11, tol=0.1), row("slap at t̄", 3.0, 3.6, tol=0.15)]
    write_facts(tmp_path, "13", "Fig. 13: momentum", "", [row("ok row", 1.0, 1.01)] + bad
                + [row("words", "steep", 0.4, tol=None)], cfg)
    write_facts(tmp_path, "6a", "Fig. 6a: compression", "", [row("G-III", 0.35, 0.2)], cfg)
    write_facts(tmp_path, "17", "Fig. 17: not drawn", "drawing this figure failed: boom",
                [row("figure", "—", "failed", tol=None)], cfg, {"failed": True})
    text = report.render(tmp_path)
    p = _Links()
    p.feed(text)
    # each disagreement: its figure's name linked to the figure's section, then the row's
    # quantity linked to that row (a failed figure: to its section); in the report's order
    r13 = [report.row_anchor("13", i) for i in (1, 2)]
    assert p.dis == [["#fig6a", "Fig. 6a"], [f"#{report.row_anchor('6a', 0)}", "G-III"],
                     ["#fig13", "Fig. 13"], [f"#{r13[0]}", bad[0]["quantity"]],
                     ["#fig13", "Fig. 13"], [f"#{r13[1]}", bad[1]["quantity"]],
                     ["#fig17", "Fig. 17"], ["#fig17", "the figure could not be drawn"]]
    # every link lands on an id of the page
    assert all(h[1:] in p.ids for h, _ in p.dis), (p.dis, p.ids)
    assert len(report.disagreements(report.load_facts(tmp_path))) == 4
    assert {report.row_anchor("13", 1), report.row_anchor("13", 2)} <= p.ids
    # listed first: before the contents, the known differences and every figure
    i = text.index('id="disagreements"')
    assert i < text.index('id="contents"') < text.index('id="known"') < text.index('id="fig6a"')
    assert '<b>3</b> do not (✗)' in text and 'href="#disagreements"' in text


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


def _files_on_disk(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file()}


def test_coupled_figure_end_to_end(tmp_path, monkeypatch):
    """Fig. 16 (G-IV, two cheap coupled runs in-process): files, regime, snapshots, resume; the
    CLI's count of the files written is the count of the files on disk."""
    make = Config.make
    monkeypatch.setattr(Config, "make", classmethod(
        lambda cls, quick: make(quick).__class__(**{**make(quick).__dict__, "width": 3e-3})))
    r = CliRunner().invoke(app, ["reproduce", "16", "--quick", "--workers", "0",
                                 "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    line = next(ln for ln in r.output.splitlines() if ln.startswith("wrote "))
    on_disk = _files_on_disk(tmp_path)
    # "wrote N files" or "wrote N figure files and M run files": every file written, counted
    assert sum(int(n) for n in re.findall(r"\d+", line.split(";")[0])) == len(on_disk), line
    assert len(on_disk) > 20  # the runs' histories, summaries and frames, not only the figure
    meta = json.loads((tmp_path / "facts" / "meta.json").read_text())
    assert meta["ran"] == 2 and meta["failed"] == 0
    files = reproduce(["16"], tmp_path, quick=True, workers=0, progress=False)  # reuses the runs
    assert set(files) <= _files_on_disk(tmp_path) and len(set(files)) == len(files)
    assert files.run_files == [] and files.summary().endswith(" 0 run files")
    assert len(files) == len(files.figure_files) == 5  # png, nc, facts, meta, report
    assert (tmp_path / "fig16.png").is_file() and (tmp_path / "fig16.nc").is_file()
    facts = json.loads((tmp_path / "facts" / "fig16.json").read_text())
    row = {r["quantity"]: r["ours"] for r in facts["rows"]}
    assert row["regime shown by the coupled run"] == "IV"
    with xr.open_dataset(tmp_path / "fig16.nc", engine="h5netcdf") as ds:
        assert len(json.loads(ds.attrs["frames"])) == pts_mod.FRAMES - 1
        assert float(ds["I_t_over_I0__run"].max()) > 1.0
    assert json.loads((tmp_path / "facts" / "meta.json").read_text())["ran"] == 0
    text = (tmp_path / "report.html").read_text()
    assert text.count('src="data:image/png;base64,') == 1 and 'id="fig16"' in text
    assert tmp_path / "report.html" in files


def test_a_failing_figure_leaves_the_others(tmp_path, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("synthetic")

    monkeypatch.setattr(figure("6b"), "make", boom)
    with pytest.raises(SandslugError) as e:
        reproduce(["5a", "6b"], tmp_path, quick=True, workers=0, coupled=False, progress=False)
    assert "6b" in str(e.value) and "\n" not in str(e.value)
    assert (tmp_path / "fig5a.png").is_file()
    text = (tmp_path / "report.html").read_text()
    assert 'id="fig6b"' in text and "synthetic" in text
    assert text.count('src="data:image/png;base64,') == 1


# ---------------------------------------------------------------------------------------------
# the registry and the paper's values
# ---------------------------------------------------------------------------------------------

SRC = Path(__file__).resolve().parents[1] / "src" / "sandslug"
DOCS = Path(__file__).resolve().parents[1] / "docs"
NUM = re.compile(r"(?<![\w.^])(\d+(?:\.\d+)?)(\s*%)?")


def _numbers(text) -> set[float]:
    """The numbers quoted in ``text`` (a percentage as a fraction; not subscripts as in I_0)."""
    if isinstance(text, bool):
        return set()
    if isinstance(text, (int, float)):
        return {float(text)}
    if isinstance(text, list):
        return set().union(*(_numbers(x) for x in text))
    return {float(m[0]) / (100 if m[1] else 1) for m in NUM.findall(str(text))}


def test_the_registry_drives_runs_report_and_layout():
    from sandslug.studies import REGISTRY

    assert FIGURES == tuple(f.name for f in REGISTRY)
    assert report.FIGURES == FIGURES  # the report's order is the registry's
    cfg = Config.make(True)
    for f in REGISTRY:
        assert figure(f.name) is f and f.title.startswith(f"Fig. {f.name}")
        assert needed_points([f.name], cfg) == pts_mod.unique(f.points(cfg))
    assert {f.name for f in REGISTRY if f.wide} == {"8", "9", "10", "12", "13", "14", "15",
                                                     "16", "17"}


def test_paper_values_are_cited_and_every_key_used_exists():
    from sandslug.studies.paper import paper_values

    vals = paper_values()
    for k, e in vals.items():
        assert "§" in e["source"] or "docs/paper-notes.md" in e["source"], k
    used = set()
    for p in (SRC / "studies").glob("*.py"):
        for key in re.findall(r"""(?:paper_value|_p)\(f?["']([^"']+)["']\)""", p.read_text()):
            used |= ({key.replace("{g}", g).replace("{name}", g) for g in pts_mod.GEOMS}
                     if "{" in key else {key})
    assert used and used <= set(vals), sorted(used - set(vals))


def test_validation_md_quotes_the_data_file():
    """Every number in docs/validation.md's "paper" columns is a value of paper_values.toml."""
    from sandslug.studies.paper import paper_values

    known = set()
    for e in paper_values().values():
        known |= _numbers(e["value"]) | _numbers(e.get("paper", ""))
    text = (DOCS / "validation.md").read_text()
    assert "paper_values.toml" in text
    col, quoted = None, []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|"):
            col = None
        elif "paper" in cells and col is None:
            col = cells.index("paper")
        elif col is not None and not set(cells[0]) <= set("-: "):
            quoted.append((cells[0], cells[col]))
    assert len(quoted) > 20
    for what, cell in quoted:
        for x in _numbers(cell):
            assert any(abs(x - k) <= 1e-9 * max(1.0, abs(k)) for k in known), (what, cell, x)


def test_block_window_pressure_comes_from_the_impulse_not_the_samples():
    """Figs 8/9's mean p̄_f over a window is Δ(I_f/I_0)/Δ(t v_0/(ε_s H)) from the discs'
    momentum: exact for a constant pressure however sparse and noisy the samples of p_f are."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 20.0, 200)  # 7 samples in 0.15 < t' < 0.85, as for c_b/H = 50
    p_bar = np.where(t < 1.0, 1.0, 0.0)  # the slug's pressure, then nothing
    I = np.minimum(t, 1.0)  # I_f/I_0 = ∫ p̄ dt'
    P0 = 2161.3
    h = {"t_eps": t, "momentum_discs": P0 * (1.0 - I), "impulse_side_walls": np.zeros_like(t),
         "p_f_bar": p_bar + rng.normal(0.0, 0.33, t.size)}
    m = (t > 0.15) & (t < 0.85)
    assert m.sum() == 7
    assert mean_p_f_bar(h, 0.15, 0.85) == pytest.approx(1.0, rel=1e-12)
    # the side walls' share of the sand's momentum is not the face's
    h["impulse_side_walls"] = 0.1 * P0 * I
    assert mean_p_f_bar(h, 0.15, 0.85) == pytest.approx(0.9, rel=1e-12)
