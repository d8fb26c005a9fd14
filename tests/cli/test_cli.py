"""CLI: the kbm subcommand, view, and the simulate --rrd path."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from dualspin import DualspinError, kbm, load_case
from dualspin.cli import main
from dualspin.io import read_table

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"


def test_kbm_table_matches_library(tmp_path):
    out = tmp_path / "kbm.csv"
    args = ["kbm", str(PAPER), "--variant", "derived", "--tau-end", "200", "--dtau", "0.5"]
    assert main([*args, "--out", str(out)]) == 0
    df = pd.read_csv(out)
    assert list(df.columns) == ["tau", "wx_bar", "wy_bar", "wz_bar", "alpha_bar"]
    assert len(df) == 401 and df.tau.iloc[-1] == 200.0
    ev = kbm.solve_case(load_case(PAPER), "derived").evaluate(df.tau.to_numpy())
    for col in ("wx_bar", "wy_bar", "wz_bar", "alpha_bar"):
        assert np.allclose(df[col], ev[col], rtol=0, atol=1e-15)


def test_kbm_coefficients_json(capsys):
    assert main(["kbm", str(PAPER), "--variant", "printed", "--coefficients"]) == 0
    coef = json.loads(capsys.readouterr().out)
    for key in ("a", "b", "e", "beta_x", "beta_a", "f_x", "f_y", "gamma", "xi1", "psi1",
                "Omega_x0", "Omega_x5", "Omega_y5", "Omega_z3", "A0", "A1", "A2"):
        assert key in coef
    assert coef["gamma"] == pytest.approx(0.2971209, rel=1e-6)
    assert coef["e"] == pytest.approx(0.1) and coef["b"] == pytest.approx(0.8973081, rel=1e-6)


def test_kbm_singular_case_exits_2(tmp_path, capsys):
    """gamma = 1: K_y = omega_z'^2 Iy puts the beam at resonance with the precession."""
    d = yaml.safe_load(PAPER.read_text())
    wzp = (50.0 + 0.15) * 200.0 / 600.0
    d["spacecraft"]["K_y"] = wzp**2 * 21.2
    bad = tmp_path / "resonant.yaml"
    bad.write_text(yaml.safe_dump(d))
    assert main(["kbm", str(bad), "--coefficients"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("dualspin: error: ")]
    assert errors == err[-1:] and "gamma" in err[-1] and "Traceback" not in err[-1]
    assert err[-1].startswith("dualspin: error: spacecraft.K_y:")


def test_kbm_bad_variant_exits_2(capsys):
    assert main(["kbm", str(PAPER), "--variant", "second", "--coefficients"]) == 2
    assert "--variant" in capsys.readouterr().err


def test_simulate_writes_recording(tmp_path):
    from dualspin.output.recording import read_scalar_series

    out, rrd = tmp_path / "traj.parquet", tmp_path / "traj.rrd"
    args = ["simulate", str(PAPER), "--t-end", "3", "--dt", "0.01", "--out", str(out)]
    assert main([*args, "--rrd", str(rrd)]) == 0
    df = read_table(out)
    assert {"nutation_deg", "pointing_deg"} <= set(df.columns)
    _, wx = read_scalar_series(rrd, "/omega_bar/x/numerical")
    assert np.allclose(wx, df.wx_bar, rtol=0, atol=1e-12)


def test_view_without_display_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(tmp_path / "none.rrd")]) == 2
    assert "no such recording" in capsys.readouterr().err
    rrd = tmp_path / "x.rrd"
    rrd.write_bytes(b"")
    assert main(["view", str(rrd)]) == 2  # not a recording
    assert "is not a Rerun recording" in capsys.readouterr().err
    assert main(["simulate", str(PAPER), "--t-end", "0.5", "--dt", "0.25", "--out",
                 str(tmp_path / "x.csv"), "--rrd", str(rrd), "--no-kbm"]) == 0
    capsys.readouterr()
    assert main(["view", str(rrd)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "rerun --web-viewer" in err[0]


def _case(tmp_path, name="case", **changes) -> Path:
    d = yaml.safe_load(PAPER.read_text())
    for key, value in changes.items():
        section, _, leaf = key.partition("__")
        if leaf:
            d[section][leaf] = value
        else:
            d[section] = value
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def _err(capsys) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def test_yaml_12_numbers_accepted(tmp_path, capsys):
    text = PAPER.read_text().replace("epsilon: 0.01", "epsilon: 1e-2").replace(
        "K_y: 523.0", "K_y: 5.23E2")
    path = tmp_path / "yaml12.yaml"
    path.write_text(text)
    assert main(["check", str(path)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["epsilon"]["value"] == 0.01 and info["barred"]["K_y"] == pytest.approx(
        json.loads(_check_json(PAPER, capsys))["barred"]["K_y"], rel=1e-15)


def _check_json(path, capsys) -> str:
    assert main(["check", str(path)]) == 0
    return capsys.readouterr().out


def test_duplicate_key_named(tmp_path, capsys):
    path = tmp_path / "dup.yaml"
    path.write_text(PAPER.read_text().replace("A: 600.0,", "A: 800.0, A: 900.0,"))
    assert main(["simulate", str(path), "--t-end", "1", "--dt", "0.5", "--out",
                 str(tmp_path / "x.csv")]) == 2
    err = _err(capsys)
    assert len(err) == 1 and "dup.yaml:4:" in err[0] and "duplicate key 'A'" in err[0]


def test_non_utf8_case_is_one_line(tmp_path, capsys):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(PAPER.read_bytes() + "# masse \xe9 \n".encode("latin-1"))
    for argv in (["check", str(path)], ["kbm", str(path), "--coefficients"]):
        assert main(argv) == 2
        err = _err(capsys)
        assert len(err) == 1 and "is not UTF-8 text" in err[0]


def test_kbm_refuses_rotor_torque(tmp_path, capsys):
    """The KBM solution assumes a free rotor: it must not be written for a driven one."""
    path = _case(tmp_path, rotor_torque=5.0)
    out = tmp_path / "k.csv"
    assert main(["kbm", str(path), "--out", str(out)]) == 2
    err = _err(capsys)
    assert err[-1].startswith("dualspin: error: rotor_torque:") and "free rotor" in err[-1]
    assert not out.exists()
    rrd = tmp_path / "x.rrd"  # the recording's overlays would be the same free-rotor curves
    out = tmp_path / "x.csv"
    args = ["simulate", str(path), "--t-end", "0.5", "--dt", "0.25", "--out", str(out)]
    assert main([*args, "--rrd", str(rrd)]) == 2
    assert "--no-kbm" in _err(capsys)[-1]
    assert main([*args, "--rrd", str(rrd), "--no-kbm"]) == 0


@pytest.mark.parametrize("eps", [1e-300, 1e-320, 2.0])
def test_epsilon_outside_range_explained(eps, tmp_path, capsys):
    path = _case(tmp_path, epsilon=eps)
    for argv in (["check", str(path)],
                 ["simulate", str(path), "--t-end", "1", "--dt", "0.5", "--out",
                  str(tmp_path / "x.csv")],
                 ["kbm", str(path), "--coefficients"]):
        assert main(argv) == 2
        err = _err(capsys)[-1]
        assert err.startswith("dualspin: error: epsilon: must be in") and "bookkeeping" in err
    assert not (tmp_path / "x.csv").exists()


def test_overflowing_case_names_key(tmp_path, capsys):
    path = _case(tmp_path, initial__omega_s=1e200)
    assert main(["check", str(path)]) == 2
    assert _err(capsys)[-1].startswith("dualspin: error: initial.omega_s: gives omega_z_prime")


def test_realisability_warnings_on_every_subcommand(tmp_path, capsys):
    """The paper case's hub violates the triangle inequality: every subcommand says so."""
    for argv in (["check", str(PAPER)], ["kbm", str(PAPER), "--coefficients"],
                 ["simulate", str(PAPER), "--t-end", "0.5", "--dt", "0.25", "--out",
                  str(tmp_path / "x.csv")]):
        assert main(argv) == 0
        err = _err(capsys)
        assert any(line.startswith("dualspin: warning: hub + rotor") for line in err), argv
    tip = _case(tmp_path, tip={"inertia": [1.0, 1.0, 5.0]})
    assert main(["kbm", str(tip), "--coefficients"]) == 0
    assert any("warning: tip" in line for line in _err(capsys))


def test_check_warns_at_resonance(tmp_path, capsys):
    wzp = (50.0 + 0.15) * 200.0 / 600.0
    for k_y in (wzp**2 * 21.2, wzp**2 * 21.2 / 9):  # gamma = 1 and 3 gamma = 1
        path = _case(tmp_path, spacecraft__K_y=k_y)
        assert main(["check", str(path)]) == 0
        captured = capsys.readouterr()
        info = json.loads(captured.out)
        assert any("resonance" in w for w in info["warnings"])
        assert "resonance" in captured.err
    assert main(["check", str(PAPER)]) == 0
    assert "resonance" not in capsys.readouterr().err


def test_errors_name_the_flags(tmp_path, capsys):
    assert main(["kbm", str(PAPER), "--tau-end", "10", "--dtau", "-1", "--out",
                 str(tmp_path / "k.csv")]) == 2
    assert _err(capsys) == ["dualspin: error: --dtau: must be a finite number > 0, got -1.0"]


def test_unwritable_outputs_fail_before_integration(tmp_path, capsys, monkeypatch):
    """--out and --rrd are checked before the (long) integration starts."""
    import dualspin.model.integrate as integrate

    def no_integration(*args, **kwargs):
        raise AssertionError("integration started")

    monkeypatch.setattr(integrate, "integrate_state", no_integration)
    base = ["simulate", str(PAPER), "--t-end", "1000", "--dt", "0.01"]
    for extra in (["--out", "/proc/x.csv"], ["--out", f"{PAPER}/x.csv"],
                  ["--out", str(tmp_path / "x.csv"), "--rrd", "/proc/x.rrd"]):
        assert main([*base, *extra]) == 2
        assert _err(capsys)[-1].startswith(f"dualspin: error: {extra[-2]}:")


def test_outputs_committed_together(tmp_path, capsys, monkeypatch):
    """A failing recording leaves the previous table in place and no .part file."""
    import dualspin.output.recording as recording

    out, rrd = tmp_path / "x.csv", tmp_path / "x.rrd"
    out.write_text("previous\n")

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(recording, "write_recording", broken)
    with pytest.raises(OSError):
        main(["simulate", str(PAPER), "--t-end", "0.5", "--dt", "0.25", "--out", str(out),
              "--rrd", str(rrd)])
    assert out.read_text() == "previous\n" and not rrd.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv"]


def test_size_and_time_refused_fast(tmp_path, capsys):
    for argv, flag in ((["simulate", str(PAPER), "--t-end", "1e8", "--dt", "0.01"], "--t-end"),
                       (["simulate", str(PAPER), "--t-end", "1e6", "--dt", "1"], "--t-end"),
                       (["kbm", str(PAPER), "--tau-end", "1e9"], "--tau-end")):
        t0 = time.perf_counter()
        assert main([*argv, "--out", str(tmp_path / "x.csv")]) == 2
        assert time.perf_counter() - t0 < 1.0
        err = _err(capsys)[-1]
        assert err.startswith(f"dualspin: error: {flag}:")
        assert ("rows" in err and "B, above --max-rows" in err) or "estimated run time" in err


def test_run_time_estimate_scales_with_the_case():
    """Twice the end time, twice the estimate; a stiffer beam (higher gamma) costs more."""
    from dataclasses import replace

    from dualspin.model.integrate import estimate_seconds

    case = load_case(PAPER)
    base = estimate_seconds(case, 100.0)
    assert estimate_seconds(case, 200.0) == pytest.approx(2 * base)
    assert estimate_seconds(replace(case, K_y=100 * case.K_y), 100.0) > 2 * base
    assert 1e4 < estimate_seconds(case, 1e6) < 1e5  # 9 h measured for this run
    # a rotor spun up by T~ precesses faster (omega_z' grows with I_r (omega_s + omega_z))
    spun = replace(case, rotor_torque=200.0)
    assert estimate_seconds(spun, 100.0) > 1.5 * base
    assert estimate_seconds(replace(spun, torque_until=1.0), 100.0) == pytest.approx(base, rel=0.03)


def test_success_summary_and_no_progress_off_terminal(tmp_path, capsys):
    out = tmp_path / "x.csv"
    assert main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.5", "--out", str(out)]) == 0
    err = _err(capsys)
    assert err[-1].startswith(f"dualspin: wrote {out}: 3 rows, |H| drift ")
    assert "energy drift" in err[-1] and err[-1].endswith(" s")
    assert not any("integrating" in line for line in err)
    df = pd.read_csv(out)
    assert np.all(np.isfinite(df.to_numpy()))


def test_help_for_every_option(capsys):
    from dualspin.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        for action in p._actions:
            assert action.help, (name, action.dest)
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("dualspin ")
    assert main(["kbm", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "{printed,derived,improved}" in text and "(default: derived)" in text


def test_docs_document_every_output_column(tmp_path):
    """Every column of the simulate and kbm tables is named (with its unit) in the docs."""
    readme = (REPO / "docs" / "guide" / "library.md").read_text()
    out = tmp_path / "x.csv"
    assert main(["simulate", str(PAPER), "--t-end", "1", "--dt", "0.5", "--out", str(out)]) == 0
    for col in pd.read_csv(out).columns:
        assert f"| `{col}` |" in readme, col


def test_simulate_rrd_has_pipeline_overlays(tmp_path):
    from dualspin.output.recording import read_scalar_series

    out, rrd = tmp_path / "x.csv", tmp_path / "x.rrd"
    assert main(["simulate", str(PAPER), "--t-end", "2", "--dt", "0.1", "--out", str(out),
                 "--rrd", str(rrd)]) == 0
    df = pd.read_csv(out)
    tau, kbm_x = read_scalar_series(rrd, "/omega_bar/x/kbm_derived")
    ev = kbm.solve_case(load_case(PAPER), "derived").evaluate(df.tau.to_numpy())
    assert np.allclose(kbm_x, ev["wx_bar"], rtol=0, atol=1e-12)
    _, err = read_scalar_series(rrd, "/error/omega_bar/x/kbm_derived")
    assert np.allclose(err, ev["wx_bar"] - df.wx_bar, rtol=0, atol=1e-12)
    for name in ("kbm_printed", "kbm_improved", "unperturbed"):
        read_scalar_series(rrd, f"/alpha_bar/{name}")
    assert main(["simulate", str(PAPER), "--t-end", "2", "--dt", "0.1", "--out", str(out),
                 "--rrd", str(rrd), "--no-kbm"]) == 0
    with pytest.raises(DualspinError):
        read_scalar_series(rrd, "/omega_bar/x/kbm_derived")


def _subprocess(argv, **kwargs):
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    return subprocess.Popen([sys.executable, "-m", "dualspin", *argv], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            **kwargs)


@pytest.mark.parametrize(("argv", "flag"), [
    (["--t-end", "1e8", "--dt", "0.01", "--out", "{tmp}/x.csv"], "--t-end"),
    (["--t-end", "10", "--dt", "0.01", "--out", "/proc/x.csv"], "--out"),
])
def test_refused_within_a_second_in_a_real_process(argv, flag, tmp_path):
    """Checked before scipy and pandas are even imported: well under a second of CPU time
    (wall time on a shared machine says little)."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = _subprocess(["simulate", str(PAPER), *(a.format(tmp=tmp_path) for a in argv)])
    _, err = p.communicate(timeout=60)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert p.returncode == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"dualspin: error: {flag}:")
    assert (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime) < 1.0


@pytest.mark.slow  # a real run (60 s of flight, 60,001 samples) interrupted while it writes
def test_ctrl_c_exits_130_and_leaves_nothing(tmp_path):
    out, rrd = tmp_path / "x.csv", tmp_path / "x.rrd"
    p = _subprocess(["simulate", str(PAPER), "--t-end", "60", "--dt", "0.001", "--out", str(out),
                     "--rrd", str(rrd), "--no-kbm"])
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".*")) and time.monotonic() < deadline:
        time.sleep(0.05)  # wait until the run has passed the checks (it probes the directory)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert err.strip().splitlines()[-1] == "dualspin: interrupted; no output written"
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_progress_bar_only_on_a_terminal(tmp_path, monkeypatch):
    import io

    import dualspin.cli.shared as cli_shared

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(cli_shared, "PROGRESS_AFTER", 0.0)  # show it even for this short run
    argv = ["simulate", str(PAPER), "--t-end", "2", "--dt", "0.5", "--out", str(tmp_path / "x.csv")]
    for stream, shown in ((Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr(sys, "stderr", stream)
        assert main(argv) == 0
        text = stream.getvalue()
        assert ("integrating: 100%" in text) == shown, text
        assert text.splitlines()[-1].startswith("dualspin: wrote ")


def test_near_resonance_refused_unless_asked(tmp_path, capsys):
    """gamma = 0.95: inside the band where the first-order terms are not small."""
    wzp = (50.0 + 0.15) * 200.0 / 600.0
    path = _case(tmp_path, spacecraft__K_y=(0.95 * wzp) ** 2 * 21.2)
    out = tmp_path / "k.csv"
    assert main(["kbm", str(path), "--out", str(out)]) == 2
    err = _err(capsys)[-1]
    assert err.startswith("dualspin: error: spacecraft.K_y:") and "gamma = 0.95" in err
    assert "near_singular" in err and "< gamma <" in err and "--allow-near-resonance" in err
    assert not out.exists()
    assert main(["kbm", str(path), "--out", str(out), "--allow-near-resonance"]) == 0
    assert np.all(np.isfinite(pd.read_csv(out).to_numpy()))
    capsys.readouterr()
    assert main(["check", str(path)]) == 0
    assert any("near_singular" in w for w in json.loads(capsys.readouterr().out)["warnings"])
    args = ["simulate", str(path), "--t-end", "0.5", "--dt", "0.25", "--out",
            str(tmp_path / "x.csv"), "--rrd", str(tmp_path / "x.rrd")]
    assert main(args) == 2
    assert "--no-kbm" in _err(capsys)[-1]
    assert main([*args, "--allow-near-resonance"]) == 0


def test_atomic_paths_all_or_nothing(tmp_path):
    """An interrupted block leaves the targets as they were and no temporary file."""
    from dualspin.io import atomic_paths

    a, b = tmp_path / "a.csv", tmp_path / "sub" / "b.rrd"
    a.write_text("old\n")
    with pytest.raises(KeyboardInterrupt), atomic_paths(a, b) as (ta, tb):
        ta.write_text("new\n")
        tb.write_text("new\n")
        raise KeyboardInterrupt
    assert a.read_text() == "old\n" and not b.exists()
    assert [p.name for p in tmp_path.rglob("*") if p.is_file()] == ["a.csv"]
    with atomic_paths(a, b) as (ta, tb):
        ta.write_text("new\n")
        tb.write_text("new\n")
    assert a.read_text() == b.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == ["a.csv", "b.rrd"]
