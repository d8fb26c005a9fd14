"""Figures library: every figure writes non-empty, byte-reproducible PDF + PNG and returns
what it located. Synthetic 9 x 9 tables whose gamma column spans both resonances."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import pytest

from dualspin.analysis.pointing import least_nutation_on_cut
from dualspin.analysis.validation import trust_summary
from dualspin.errors import ParameterError
from dualspin.model.parameters import load_case
from dualspin.output.figures import epsilon, fig3, fig4, fig5_8, pointing, style, validity

PAPER = Path(__file__).resolve().parents[2] / "config/cases/paper_eq63.yaml"
K = np.linspace(-0.8, 0.8, 9)  # contains k1 = 0 exactly; k2 = -0.2 is nearest the paper's -0.25
VARIANTS = ("printed", "derived", "improved")


def _gamma(k1, k2):
    """Linear in (k1, k2), 0.2 ... 1.4: crosses 3 gamma = 1 and gamma = 1 inside the grid."""
    return 0.8 + 0.5 * k1 + 0.25 * k2


def _rms(k1, k2, gamma, offset):
    return 0.05 + (k2 + 0.25) ** 2 + 1e-2 / (np.abs(gamma**2 - 1) + 1e-3) + offset


@pytest.fixture(scope="module")
def map_df():
    k1, k2 = (a.ravel() for a in np.meshgrid(K, K, indexing="ij"))
    g = _gamma(k1, k2)
    rows = []
    for i, v in enumerate(VARIANTS):
        d = pd.DataFrame({"k1": k1, "k2": k2, "shape_model": "box", "variant": v,
                          "Ix": 1.0, "Iy": 0.9, "Iz": 0.8, "gamma": g})
        d["rms_wx"] = _rms(k1, k2, g, 0.01 * i)
        for c in ("rms_wy", "rms_wz", "rms_alpha"):
            d[c] = d["rms_wx"] / 2
        corner = (k1 > 0.5) & (k2 > 0.5)
        d["flags"] = np.where(corner, "not realisable", "")
        d.loc[corner, ["gamma", "rms_wx", "rms_wy", "rms_wz", "rms_alpha"]] = np.nan
        rows.append(d)
    return pd.concat(rows, ignore_index=True)


@pytest.fixture(scope="module")
def cut_df():
    k2 = np.linspace(-0.8, 0.8, 161)
    g = _gamma(0.0, k2)
    rows = []
    for i, v in enumerate(VARIANTS):
        d = pd.DataFrame({"k1": 0.0, "k2": k2, "shape_model": "box", "variant": v,
                          "Ix": 1.0, "Iy": 0.9, "Iz": 0.8, "gamma": g,
                          "rms_wx": _rms(0.0, k2, g, 0.01 * i), "flags": ""})
        for c in ("rms_wy", "rms_wz", "rms_alpha"):
            d[c] = d["rms_wx"] / 2
        rows.append(d)
    return pd.concat(rows, ignore_index=True)


MINIMA = {
    "paper": {"k2": -0.25, "inertia": [26.5, 21.2, 21.2]},
    "minima": [
        {"variant": "derived", "shape": "box", "k2": -0.6, "inertia": [1, 1, 1], "gamma": 0.65,
         "rms": 0.3},
        {"variant": "derived", "shape": "box", "k2": -0.19, "inertia": [26.0, 21.0, 21.1],
         "gamma": 0.75, "rms": 0.06},
        {"variant": "derived", "shape": "box", "k2": 0.5, "inertia": [1, 1, 1], "gamma": 0.9,
         "rms": 0.5},
        {"variant": "printed", "shape": "box", "k2": -0.25, "inertia": [1, 1, 1], "gamma": 0.7,
         "rms": 0.07},
        {"variant": "derived", "shape": "ellipsoid", "k2": -0.25, "inertia": [1, 1, 1],
         "gamma": 0.7, "rms": 0.07},
    ],
}


@pytest.fixture(scope="module")
def num_df():
    k1, k2 = (a.ravel() for a in np.meshgrid(K, K, indexing="ij"))
    d = pd.DataFrame({"k1": k1, "k2": k2, "shape_model": "box", "Ix": 1.0, "Iy": 0.9,
                      "Iz": 0.8, "gamma": _gamma(k1, k2)})
    d["err_derived"] = 10.0 ** (-3 + 2 * (k1 + 0.8) / 1.6)  # 1e-3 ... 1e-1 along k1
    d["err_printed"] = 0.05
    d["err_improved"] = 1e-4 + 0 * k1
    d["err_unperturbed"] = 0.2
    d["status"] = np.where((k1 == K[0]) & (k2 == K[0]), "integration failed", "")
    return d


@pytest.fixture(scope="module")
def pc_df():
    tau = np.linspace(0.0, 60.0, 601)
    d = {"tau": tau}
    amp = {"derived": 1e-3, "printed": 2e-2, "improved": 1e-4, "unperturbed": 5e-2}
    bases = {"wx_bar": np.cos(tau), "wy_bar": np.sin(tau),
             "wz_bar": 0.8973 + 1e-3 * np.cos(0.7 * tau), "alpha_bar": 0.1 * np.cos(0.3 * tau)}
    for v, base in bases.items():
        d[f"{v}_numerical"] = base
        for s, a in amp.items():
            d[f"{v}_{s}"] = base + a * np.sin(0.5 * tau + 0.1)
    d["wz_bar_unperturbed"] = np.full_like(tau, 0.8973)
    d["nutation_deg_numerical"] = 0.34 + 0.01 * np.cos(0.7 * tau)
    d["nutation_deg_derived"] = 0.34 + 0.011 * np.cos(0.7 * tau)
    d["nutation_deg_rigid"] = np.full_like(tau, 0.3377)
    return pd.DataFrame(d)


@pytest.fixture(scope="module")
def eps_tables():
    eps = np.array([0.02, 0.01, 0.005, 0.0025])
    order = {"derived": 2.0, "printed": 0.0, "improved": 2.0, "unperturbed": 1.0}
    rows, srows = [], []
    for w in ("fixed", "inverse_eps"):
        for v, p in order.items():
            p = p - (w == "inverse_eps") * (p > 0)
            for var in ("wx_bar", "wz_bar"):
                rows += [{"epsilon": e, "window": w, "variant": v, "variable": var,
                          "max_err": 3.0 * e**p} for e in eps]
                srows.append({"window": w, "variant": v, "variable": var, "slope": p + 0.01})
    return pd.DataFrame(rows), pd.DataFrame(srows)


@pytest.fixture(scope="module")
def nut_df(map_df):
    d = map_df[["k1", "k2", "shape_model", "variant", "flags"]].copy()
    d["peak_nutation_deg"] = 0.3 + (d["k2"] - 0.2) ** 2 + 0.1 * d["k1"] ** 2
    d.loc[d["flags"] != "", "peak_nutation_deg"] = np.nan
    return d


def _render(tmp_path, name, func, *args, **kw):
    """Render twice into separate files; return (result, pdf bytes, png bytes) after checks."""
    outs = []
    for i in range(2):
        pdf, png = tmp_path / f"{name}{i}.pdf", tmp_path / f"{name}{i}.png"
        res = func(*args, pdf, png, **kw)
        outs.append((res, pdf.read_bytes(), png.read_bytes()))
    (r0, pdf0, png0), (r1, pdf1, png1) = outs
    assert pdf0.startswith(b"%PDF") and len(pdf0) > 2000
    assert png0.startswith(b"\x89PNG") and len(png0) > 2000
    assert png0 == png1, "PNG bytes differ between two identical calls"
    assert pdf0 == pdf1, "PDF bytes differ between two identical calls"
    assert b"CreationDate" not in pdf0 and b"Matplotlib" not in png0
    assert r0 == r1
    assert not [p for p in tmp_path.iterdir() if p.suffix == ".part"], "temp file left over"
    return r0


def test_fig3(tmp_path, map_df):
    res = _render(tmp_path, "fig3", fig3.fig3, map_df, "box", "derived")
    valid = map_df[(map_df["variant"] == "derived") & (map_df["flags"] == "")]["rms_wx"]
    assert res["clip"] == pytest.approx(fig3.CLIP_MEDIAN_MULTIPLE * valid.median(), rel=1e-12)
    assert res["n_clipped"] == int((valid > res["clip"]).sum())
    assert res["rms_max"] == pytest.approx(valid.max(), rel=1e-12)
    assert res["resonances_drawn"] == ["gamma=1", "3gamma=1"]
    assert res["flags"] == {"not realisable": 4}
    assert res["grid"] == [9, 9]


def test_fig3_clip_option(tmp_path, map_df):
    res = fig3.fig3(map_df, "box", "printed", tmp_path / "a.pdf", tmp_path / "a.png", clip=0.2)
    assert res["clip"] == 0.2 and res["clip_rule"] == "given"
    with pytest.raises(ParameterError, match="clip"):
        fig3.fig3(map_df, "box", "printed", tmp_path / "b.pdf", tmp_path / "b.png", clip=0.0)


def test_fig4_nearest_minimum(tmp_path, cut_df):
    res = _render(tmp_path, "fig4", fig4.fig4, cut_df, MINIMA, "box", "derived")
    assert res["nearest_minimum"] == MINIMA["minima"][1]  # k2 = -0.19, not printed's -0.25
    assert res["minima_k2"] == [-0.6, -0.19, 0.5]
    assert res["paper_k2"] == -0.25
    assert res["logy"] is True  # the 1/|gamma^2 - 1| spike spans more than LOG_RANGE
    assert "3gamma=1" not in res["resonance_k2"]  # gamma(0, k2) = 0.8 + 0.25 k2 >= 0.6


def test_fig4_resonance_crossing(tmp_path, cut_df):
    cut = cut_df.copy()
    # gamma = 1 on the sample k2 = 0.3; 3 gamma = 1 at k2 = 0.3 - 1/3, between samples
    cut["gamma"] = 1.0 + 2.0 * (cut["k2"] - 0.3)
    res = fig4.fig4(cut, MINIMA, "box", "derived", tmp_path / "c.pdf", tmp_path / "c.png",
                       others=False, logy=False)
    assert res["resonance_k2"]["gamma=1"] == pytest.approx([0.3], abs=1e-12)
    assert res["resonance_k2"]["3gamma=1"] == pytest.approx([0.3 - 1 / 3], abs=1e-12)
    assert res["logy"] is False


def test_fig4_rejects_off_axis_cut(tmp_path, cut_df):
    bad = cut_df.assign(k1=0.1)
    with pytest.raises(ParameterError, match="k1"):
        fig4.fig4(bad, MINIMA, "box", "derived", tmp_path / "d.pdf", tmp_path / "d.png")


def test_trust_summary(num_df):
    s = trust_summary(num_df, "box", 1e-2)
    v = s["variants"]
    # err_derived = 10^(-3 + 2 (k1 + 0.8)/1.6): below 1e-2 for k1 < 0, i.e. 4 of 9 columns;
    # the failed point (k1 = k2 = -0.8) is excluded from the 80 valid points
    assert v["derived"]["frac_trusted"] == pytest.approx(35 / 80)
    assert v["improved"]["frac_trusted"] == 1.0 and v["unperturbed"]["frac_trusted"] == 0.0
    assert v["derived"]["err_at_paper"] == pytest.approx(1e-2, rel=1e-12)  # k1 = 0 column
    assert s["paper_grid_point"] == {"k1": 0.0, "k2": pytest.approx(-0.2)}
    assert v["printed"]["max_err"] == pytest.approx(0.05)
    assert s["n_failed"] == 1 and s["trust"] == 1e-2
    assert trust_summary(num_df, "box", 0.5)["variants"]["derived"]["frac_trusted"] == 1.0
    with pytest.raises(ParameterError, match="numerical_map.trust"):
        trust_summary(num_df, "box", 0.0)


def test_fig_validity(tmp_path, num_df, map_df):
    res = _render(tmp_path, "val", validity.fig_validity, num_df, map_df,
                  trust_summary(num_df, "box", 1e-2))
    assert res["shaded_failed"] == 1 and res["trust"] == 1e-2
    assert res["resonances_drawn"] == ["gamma=1", "3gamma=1"]


@pytest.mark.parametrize("variable", ["wx_bar", "wz_bar"])
def test_fig5_8(tmp_path, pc_df, variable):
    res = _render(tmp_path, variable, fig5_8.fig5_8, pc_df, variable)
    tau = pc_df["tau"].to_numpy()
    expect = np.max(np.abs(np.sin(0.5 * tau + 0.1)))
    assert res["max_abs_err"]["printed"] == pytest.approx(2e-2 * expect, rel=1e-9)
    if variable == "wz_bar":
        assert res["figure"] == 7 and res["centre"] == pytest.approx(0.8973)
    else:
        assert res["figure"] == 5 and res["centre"] is None
        assert res["max_abs_err"]["unperturbed"] == pytest.approx(5e-2 * expect, rel=1e-9)


def test_fig5_8_window_and_bad_variable(tmp_path, pc_df):
    res = fig5_8.fig5_8(pc_df, "alpha_bar", tmp_path / "e.pdf", tmp_path / "e.png", tau_max=20,
                         solutions=("derived", "improved"))
    assert res["tau_max"] == pytest.approx(20.0) and res["figure"] == 8
    assert set(res["max_abs_err"]) == {"derived", "improved"}
    with pytest.raises(ParameterError, match="variable"):
        fig5_8.fig5_8(pc_df, "omega", tmp_path / "f.pdf", tmp_path / "f.png")


def test_fig_epsilon(tmp_path, eps_tables):
    eps_df, slopes_df = eps_tables
    res = _render(tmp_path, "eps", epsilon.fig_epsilon, eps_df, slopes_df)
    assert res["slopes"]["fixed"]["derived"] == pytest.approx(2.01)
    assert res["slopes"]["inverse_eps"]["derived"] == pytest.approx(1.01)
    assert res["slopes"]["inverse_eps"]["printed"] == pytest.approx(0.01)
    assert set(res["slopes"]["fixed"]) == set(style.APPROXIMATIONS)


def test_least_nutation_on_cut(nut_df):
    case = load_case(PAPER)
    point = least_nutation_on_cut(nut_df, case, "box", "derived")
    # peak = 0.3 + (k2 - 0.2)^2 + 0.1 k1^2: minimum on k1 = 0 at the grid point k2 = 0.2
    assert point["minimum"] == {"k1": 0.0, "k2": pytest.approx(0.2), "peak_nutation_deg":
                                pytest.approx(0.3)}
    assert point["local_minima_k2"] == [pytest.approx(0.2)]
    assert point["k2_range"] == [pytest.approx(-0.8), pytest.approx(0.8)]
    assert point["theta_rigid_deg"] == pytest.approx(0.3377, abs=1e-4)
    tilted = nut_df.assign(peak_nutation_deg=nut_df["peak_nutation_deg"] - 2.0 * nut_df["k2"])
    edge = least_nutation_on_cut(tilted, case, "box", "derived")
    assert edge["minimum"]["k2"] == pytest.approx(0.8) and edge["local_minima_k2"] == []


def test_fig_pointing(tmp_path, pc_df, nut_df, map_df):
    point = least_nutation_on_cut(nut_df, load_case(PAPER), "box",
                                  "derived")
    res = _render(tmp_path, "pt", pointing.fig_pointing, pc_df, nut_df, point, map_df=map_df)
    assert res["resonances_drawn"] == ["gamma=1", "3gamma=1"]
    assert res["shape_model"] == "box" and res["variant"] == "derived"


def test_bad_inputs(tmp_path, map_df, pc_df):
    with pytest.raises(ParameterError, match="rms_wx"):
        fig3.fig3(map_df.drop(columns="rms_wx"), "box", "derived", tmp_path / "g.pdf",
                     tmp_path / "g.png")
    with pytest.raises(ParameterError, match="no rows"):
        fig3.fig3(map_df, "sphere", "derived", tmp_path / "g.pdf", tmp_path / "g.png")
    with pytest.raises(ParameterError, match="duplicate"):
        pointing.fig_pointing(pc_df, map_df.assign(peak_nutation_deg=1.0, variant="derived"),
                              {"shape_model": "box", "variant": "derived",
                               "minimum": {"k1": 0.0, "k2": 0.0}}, tmp_path / "g.pdf",
                              tmp_path / "g.png")
    with pytest.raises(ParameterError, match="out_png"):
        fig5_8.fig5_8(pc_df, "wx_bar", tmp_path / "g.pdf", tmp_path / "g.svg")
    assert list(tmp_path.iterdir()) == []  # nothing written, not even the PDF


def test_style_does_not_leak(tmp_path, pc_df):
    before = dict(matplotlib.rcParams)
    fig5_8.fig5_8(pc_df, "wy_bar", tmp_path / "h.pdf", tmp_path / "h.png")
    assert dict(matplotlib.rcParams) == before
    assert style.STYLE.is_file()
