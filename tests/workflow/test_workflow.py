"""The pipeline end to end on config/test.yaml, through the Snakemake CLI.

The session's one local run of the whole DAG in a temporary copy of the workflow
(``workflow_run``); the tests assert on the values in its outputs and on incremental
behaviour. Runs that must stop are in test_failing_runs.py.
"""

from __future__ import annotations

import contextlib
import csv
import importlib.util
import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from workflow_run import smk

from dualspin.io import read_table

pytestmark = pytest.mark.slow  # runs the DAG


@pytest.fixture(scope="module")
def run(workflow_run):
    return workflow_run


def test_second_run_has_nothing_to_do(run):
    res = smk(run, "-n")
    assert "Nothing to be done" in res.stdout + res.stderr


def test_derivation_outputs(run):
    checks = json.loads((run / "results/derivation/checks.json").read_text())
    status = {c["equation"]: c["status"] for c in checks}
    assert status["7"] == "confirmed" and status["8"] == "differs" and status["9"] == "differs"
    assert {"15", "16", "19", "21", "36", "57"} <= set(status)
    errata = (run / "results/derivation/errata.md").read_text()
    assert "| [8](#eq-8-differs) | ✗ **differs** |" in errata
    tip = json.loads((run / "results/derivation/tip_inertia.json").read_text())
    box = next(m for m in tip["models"] if m["model"] == "box")
    assert box["inertia"][0] == pytest.approx(1.3516, abs=1e-4) and not box["reproduces_eq63"]


def test_sweep_outputs(run):
    df = read_table(run / "results/sweep/kbm_map.parquet")
    assert len(df) == 7 * 7 * 2 * 3  # k1 x k2 x shape models x variants
    ok = df["flags"] == ""
    assert ok.any() and df.loc[ok, "rms_wx"].gt(0).all()
    assert df.loc[~ok, "rms_wx"].isna().all()
    # gamma follows Eq 14 from Iy with the rest of the paper case fixed
    wzp = 50.15 * 200 / 600
    assert np.allclose(df.gamma, np.sqrt(523.0 / (wzp**2 * df.Iy)), rtol=1e-12)
    minimum = json.loads((run / "results/sweep/minimum.json").read_text())
    assert minimum["paper"] == {"k2": -0.25, "inertia": [26.5, 21.2, 21.2]}
    num = read_table(run / "results/sweep/numerical_map.parquet")
    # only the near-singular band at the gamma = 1 resonance is masked
    assert len(num) == 9 and set(num["status"]) <= {"", "near_singular"}
    assert ((num.gamma - 1).abs()[num["status"] != ""] < 0.05).all()
    off = (num.gamma - 1).abs() > 0.2  # away from the gamma = 1 resonance
    assert off.sum() >= 4
    assert (num.err_derived[off] < num.err_unperturbed[off]).all()
    assert (num.err_improved[off] < num.err_derived[off]).all()


def test_validation_outputs(run):
    integ = pd.read_csv(run / "results/validation/integrators.csv")
    assert set(integ.method) == {"DOP853", "LSODA"} and (integ.max_rel_diff < 1e-3).all()
    fit = pd.read_csv(run / "results/validation/fit_metrics.csv")
    d = fit[(fit.solution == "derived") & (fit.variable == "wx_bar")].iloc[0]
    u = fit[(fit.solution == "unperturbed") & (fit.variable == "wx_bar")].iloc[0]
    assert d.max_err_rel_amplitude < u.max_err_rel_amplitude
    slopes = pd.read_csv(run / "results/validation/epsilon_slopes.csv")
    s = slopes[
        (slopes.window == "fixed") & (slopes.variant == "derived") & (slopes.variable == "wx_bar")
    ].slope.iloc[0]
    assert 1.6 < s < 2.4


def test_figures_and_recordings(run):
    for n in range(3, 9):
        for ext in ("pdf", "png"):
            assert (run / f"paper_figures/fig{n}.{ext}").stat().st_size > 5000
    from dualspin.output.recording import read_scalar_series

    pc = read_table(run / "results/validation/comparison_paper_eq63_long.parquet")
    tau, wx = read_scalar_series(run / "results/rerun/paper_eq63.rrd", "/omega_bar/x/numerical")
    assert len(wx) == len(pc)
    assert np.allclose(wx, pc.wx_bar_numerical, rtol=0, atol=1e-12)
    # the optional per-point recording of the numerical map (config/test.yaml lists one point)
    from dualspin.output.recording import read_properties

    point = run / "results/rerun/map/box_k1_0_k2_-0.25.rrd"
    props = read_properties(point)
    assert float(props["map_point"]["k2"]) == -0.25
    _, wx = read_scalar_series(point, "/omega_bar/x/kbm_derived")
    assert len(wx) == 81  # tau in [0, 40] at dtau 0.5


@pytest.mark.skipif(
    importlib.util.find_spec("Basilisk") is None,
    reason="Basilisk not installed (pip install 'dualspin[peer]'): the peer rules are skipped",
)
def test_peer_outputs(run):
    """The pipeline builds each peer case in Basilisk and compares it (short runs): a free
    craft and one spun up by rotor torque with a damped beam."""
    for case in ("paper_eq63", "spinup_paper"):
        s = json.loads((run / f"results/peer/{case}.json").read_text())
        assert s["initial_mismatch"]["H_norm"] < 1e-14
        assert s["verdict"] == "reproduced", s
        assert s["max_rate_diff"] <= s["target"]
        diff = read_table(run / f"results/peer/{case}_diff.parquet")
        assert np.abs(diff["d_omega_x"]).max() == pytest.approx(s["max_abs"]["omega_x"])
    assert (run / "results/figures/fig_peer.png").stat().st_size > 10_000


def test_report(run):
    md = (run / "results/report.md").read_text()
    assert "| Eq 63" in md or "Eq 63:" in md
    assert "../paper_figures/fig3.png" in md
    html = (run / "results/report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and "data:image/png;base64" in html


@contextlib.contextmanager
def _edited(path: Path, edit):
    """Temporarily edit a source file of the finished run (dry runs only; restored after)."""
    original = path.read_text()
    path.write_text(edit(original))
    try:
        yield
    finally:
        path.write_text(original)


def test_library_edit_reruns_dependents(run):
    def edit(src):
        return src + "\n# edited\n"

    with _edited(run / "src/dualspin/kbm/closed_form.py", edit):
        out = smk(run, "-n", "--quiet", "rules").stdout
    assert "sweep_chunk" in out and "report" in out
    assert "Nothing to be done" in smk(run, "-n").stdout


def test_library_edit_reruns_only_the_rules_whose_scripts_reach_it(run):
    """The robust design tool's module is imported by the robust rules' scripts and the design
    rule's, not by the map's, the validation's or the derivation's: editing it plans those
    rules and what reads their outputs, and none of the others."""
    with _edited(run / "src/dualspin/analysis/robust.py", lambda src: src + "\n# edited\n"):
        jobs = _planned_jobs(smk(run, "-n", "--quiet", "rules").stdout)
    assert {"robust_search", "robust_confirm", "robust_design", "design"} <= set(jobs)
    assert not {"sweep_chunk", "numerical_map_chunk", "integrator_study", "peer_case",
                "derive_eom", "comparison"} & set(jobs)


def _planned_jobs(stdout: str) -> dict[str, int]:
    """Job counts per rule from the stats table of ``snakemake -n --quiet rules``."""
    jobs = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in ("total", "all"):
            jobs[parts[0]] = int(parts[1])
    return jobs


def _dependent_jobs(wd: Path, path: str) -> dict[str, int]:
    """Job counts per rule of every job that reads ``path``, directly or through other jobs.

    Computed from the DAG (``--detailed-summary``: each output with its rule, log and input
    files); a job is one log file, so counting distinct logs counts jobs.
    """
    res = smk(wd, "--detailed-summary")
    rows = list(csv.DictReader(io.StringIO(res.stdout), delimiter="\t"))
    changed, grown = {path}, True
    while grown:
        reached = {r["output_file"] for r in rows if changed & set(r["input-file(s)"].split(","))}
        grown = not reached <= changed
        changed |= reached
    logs = {(r["rule"], r["log-file(s)"]) for r in rows if r["output_file"] in changed}
    jobs = {}
    for rule, _ in logs:
        jobs[rule] = jobs.get(rule, 0) + 1
    return jobs


def test_case_edit_reruns_exactly_the_jobs_that_read_it(run):
    case = "config/cases/far_box.yaml"
    expected = _dependent_jobs(run, case)
    assert "validate_integrators" in expected and "record_case" in expected
    assert "sweep_chunk" not in expected and "derive_eom" not in expected  # read the other case
    with _edited(run / case, lambda s: s.replace("epsilon: ", "epsilon: 0.0101 #", 1)):
        planned = _planned_jobs(smk(run, "-n", "--quiet", "rules").stdout)
    assert planned == expected
    assert "Nothing to be done" in smk(run, "-n").stdout


def test_snakemake_report_zip(run, tmp_path):
    zip_path = tmp_path / "snakemake-report.zip"  # outside the shared run: it stays as it ran
    res = smk(run, "--report", str(zip_path))
    with zipfile.ZipFile(zip_path) as z:
        names = z.namelist()
        assert any(n.endswith("report.html") for n in names)
        assert any(n.endswith("fig3.png") for n in names)
        assert any(n.endswith("integrators.csv") for n in names)
        text = "".join(
            z.read(n).decode("utf-8", "replace") for n in names if n.endswith((".html", ".js"))
        )
    # the captions are rendered with the config's values
    assert "Made by rule" in text and "validate_integrators" in text
    assert "Error" not in res.stderr.split("Building report")[-1]


def _restyle(text, function):
    """``text`` with a comment added at the top of ``function``'s body."""
    head = text.index(f"def {function}(")
    body = text.index(":\n", text.index(")", head)) + 2
    return text[:body] + "    # restyled\n" + text[body:]


FIGURE_RULES = ("fig3", "fig4", "fig5_8", "fig_validity", "fig_epsilon", "fig_pointing")


def test_figure_edit_reruns_only_that_figure(run):
    path = run / "src/dualspin/output/figures/fig4.py"
    with _edited(path, lambda src: _restyle(src, "fig4")):
        jobs = _planned_jobs(smk(run, "-n", "--quiet", "rules").stdout)
    assert {r for r in jobs if r in FIGURE_RULES} == {"fig4"}
    assert "sweep_chunk" not in jobs and "numerical_map_chunk" not in jobs


def test_shared_figure_style_edit_reruns_every_figure_and_nothing_else(run):
    """The style module is imported by every figure module: editing it re-runs each figure
    rule (and the design rule, which draws), but no rule that computes."""
    path = run / "src/dualspin/output/figures/style.py"
    with _edited(path, lambda src: _restyle(src, "save")):
        jobs = _planned_jobs(smk(run, "-n", "--quiet", "rules").stdout)
    assert set(FIGURE_RULES) <= set(jobs) and "design" in jobs
    assert "sweep_chunk" not in jobs and "comparison" not in jobs


def test_maneuver_claims_and_figures(run):
    claims = json.loads((run / "results/maneuver/claims.json").read_text())
    assert [c["id"] for c in claims] == [
        "spinup_flexible_vs_rigid", "averaged_vs_full", "energy_sink", "resonance_passage"]
    assert all(c["verdict"] in ("reproduced", "differs") for c in claims)
    sink = {(r["craft"], r["grows_full"]) for r in claims[2]["numbers"]}
    assert sink == {("paper", False), ("counter_spin", True)}
    md = (run / "results/maneuver/claims.md").read_text()
    assert all(f"**{c['verdict']}**" in md for c in claims)
    for name in ("energy_momentum", "nutation_envelope", "spinup_torque", "resonance"):
        assert (run / f"results/figures/fig_{name}.png").stat().st_size > 10_000
    for study in ("spin_up", "energy_sink", "resonance"):
        assert (run / f"results/rerun/maneuver/{study}.rrd").stat().st_size > 1_000


def test_design_outputs(run):
    for case in ("paper_eq63", "far_box"):
        res = json.loads((run / f"results/design/{case}.json").read_text(),
                         parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
        assert res["case"] == case and set(res["minima"]) == {"rms_wx", "peak_nutation_deg"}
        checked = [m for ms in res["minima"].values() for m in ms if "full_equations" in m]
        assert checked and all(m["full_equations"]["verdict"] in
                               ("confirmed", "refuted", "inconclusive") for m in checked)
        assert (run / f"results/figures/design_{case}.png").stat().st_size > 5000
        assert (run / f"results/rerun/design/{case}_best.rrd").stat().st_size > 0
    paper = json.loads((run / "results/design/paper_eq63.json").read_text())
    assert paper["tip"] == {"mass": 20.0, "density": 100.0, "model": "box"}
    assert any(m["search"] == "k1=0" for m in paper["minima"]["rms_wx"])
