"""The maneuver verdicts are printed with the coast windows they were measured over."""

import copy
import math

import pytest

from dualspin.output import badges, report
from dualspin.output import report_maneuver as rm


def _window(slow, fast, beats=2, spp=32):
    duration = beats * 2 * math.pi / slow
    n = math.ceil(spp * fast * duration / (2 * math.pi))
    return {"duration": duration, "dt": duration / n, "samples": n, "slow": slow, "fast": fast,
            "modes": [slow / 2, fast / 2], "beats": beats, "samples_per_period": spp}


def _results():
    spin_window = _window(9.77, 38.3)
    spin = [{"torque": t, "until": 2000.0 / t, "window": spin_window, "theta_full": 0.00524,
             "theta_rigid": 0.005236, "energy_error": 1e-7 * t ** 0.1, "theta_error": 1e-7}
            for t in (2.0, 50.0)]
    res_window = _window(0.906, 11.3)
    resonance = [{"torque": t, "duration": 1430.0 / t, "window": res_window,
                  "sweep_rate": t / 600.0, "gap": 0.82, "torsion_frequency": 4.97,
                  "nutation_share": 0.001, "landau_zener_share": 0.002, "theta_full": 0.0029,
                  "theta_rigid": 0.005236, "free_torsion_amplitude": 0.02}
                 for t in (20.0, 100.0)]
    sink = [{"craft": c, "zeta": 0.01, "platform_rate": rate, "H_over_A": h,
             "grows_slow": grows, "grows_full": grows, "time_constant_slow": 228.0,
             "time_constant_full": 228.1, "time_constant_error": 1e-3,
             "fit": {"start": 0.0, "end": 228.0, "dt": 0.285, "samples": 801, "spans": 1.0,
                     "beats": 360, "slow": 9.91, "fast": 34.3, "samples_per_period": 32}}
            for c, rate, h, grows in (("paper", 0.15, 17.0, False),
                                      ("counter_spin", 5.0, 2.0, True))]
    return {"maneuver_spin_up": spin, "maneuver_resonance": resonance,
            "maneuver_energy_sink": sink}


def test_coast_windows_start_where_the_torque_ends():
    rows = _results()["maneuver_spin_up"] + _results()["maneuver_resonance"]
    windows = report.coast_windows(rows)
    assert [w["torque"] for w in windows] == [2.0, 50.0, 20.0, 100.0]
    assert [w["start"] for w in windows] == [1000.0, 40.0, 71.5, 14.3]
    for w, r in zip(windows, rows, strict=True):
        assert w["end"] == pytest.approx(w["start"] + r["window"]["duration"])
        assert w["dt"] * w["samples"] == pytest.approx(r["window"]["duration"])
        assert (w["beats"], w["samples_per_period"]) == (2, 32)
    assert report.coast_windows(_results()["maneuver_energy_sink"]) == []


def test_a_window_without_its_start_is_refused():
    row = dict(_results()["maneuver_spin_up"][0])
    del row["until"]
    with pytest.raises(ValueError, match="torque 2.0"):
        report.coast_windows([row])


def test_maneuver_claims_print_each_window_beside_the_verdict():
    results = _results()
    text = rm.render(rm.evaluate(results))
    spin = text[text.index("### spinup_flexible_vs_rigid"):text.index("### averaged_vs_full")]
    w = report.coast_windows(results["maneuver_spin_up"])[0]
    assert "✓ **reproduced**" in spin
    assert (f"- 2 N m: t = 1000.000 s to {report.fix(w['end'], 3)} s, step "
            f"{report.num(w['dt'], 4)} s ({w['samples']} samples; 2 periods of 9.77 rad/s, "
            "32 samples per period of 38.3 rad/s)") in spin
    assert "- 50 N m: t = 40.000 s to" in spin
    passage = text[text.index("### resonance_passage"):]
    assert "- 20 N m: t = 71.500 s to" in passage and "0.906 rad/s" in passage
    sink = text[text.index("### energy_sink"):text.index("### resonance_passage")]
    assert ("- paper, ζ = 0.01: t = 0.000 s to 228.000 s, step 0.285 s (801 samples; 360 "
            "periods of 9.91 rad/s covering 1 averaged time constants of 228 s, 32 samples per "
            "period of 34.3 rad/s)") in sink
    assert "- counter_spin, ζ = 0.01: t = 0.000 s to" in sink and "N m" not in sink


def test_fit_windows_are_the_energy_sink_rows():
    rows = copy.deepcopy(_results()["maneuver_energy_sink"])
    assert [w["craft"] for w in report.fit_windows(rows)] == ["paper", "counter_spin"]
    rows[1]["fit"]["samples"] = 1601
    rows[1]["fit"]["dt"] = 0.1425
    w = report.fit_windows(rows)[1]
    assert (w["samples"], w["dt"], w["end"], w["time_constant"]) == (1601, 0.1425, 228.0, 228.0)
    before = rm.render(rm.evaluate(_results()))
    changed = _results()
    changed["maneuver_energy_sink"] = rows
    assert rm.render(rm.evaluate(changed)) != before
    assert report.fit_windows(_results()["maneuver_spin_up"]) == []


def test_the_printed_window_is_the_result_files():
    results = _results()
    before = rm.render(rm.evaluate(results))
    changed = copy.deepcopy(results)
    for r in changed["maneuver_spin_up"]:
        r["window"] = _window(9.77, 38.3, beats=3, spp=64)
    after = rm.render(rm.evaluate(changed))
    assert after != before
    w = report.coast_windows(changed["maneuver_spin_up"])[0]
    assert f"step {report.num(w['dt'], 4)} s ({w['samples']} samples; 3 periods" in after
    assert "64 samples per period" in after


def test_report_section_tables_the_windows_with_the_verdicts():
    rows = rm.evaluate(_results())
    env = report.environment()
    env.globals["figure"] = lambda src, caption: ""
    text = env.get_template("sections/maneuver.md.j2").render(by={r.claim.key: r for r in rows})
    lines = [ln for ln in text.splitlines() if ln.startswith("| `")]
    assert len(lines) == 2 + 2 + 2 + 2  # two torques per claim with windows, two sink crafts
    first = lines[0].split(" | ")
    assert first[0] == "| `spinup_flexible_vs_rigid`" and first[1] == "✓ **reproduced**"
    assert first[2] == "2 N m" and first[3].startswith("t = 1000.000 s to ")
    passage = [ln for ln in lines if ln.startswith("| `resonance_passage`")]
    verdict = {r.claim.key: r for r in rows}["resonance_passage"].outcome.verdict
    assert all(badges.markdown(verdict) in ln for ln in passage)
    sink = [ln.split(" | ") for ln in lines if ln.startswith("| `energy_sink`")]
    assert [(c[2], c[3]) for c in sink] == [("paper", "0.01"), ("counter_spin", "0.01")]
    assert sink[0][4] == "t = 0.000 s to 228.000 s" and sink[0][6] == "801"
    assert sink[0][7] == ("360 periods of 9.91 rad/s (≥ 1 time constants of 228 s), 32 "
                          "samples per period of 34.3 rad/s |")
