"""The model: cases, shapes, scaling, full equations, integration, CLI."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dualspin import ParameterError, load_case
from dualspin.cli import main
from dualspin.model import eom
from dualspin.model.integrate import Integrator, invariant_drift, simulate
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial, case_from_barred, from_barred, to_barred
from dualspin.model.shapes import SHAPE_MODELS, shape_k, tip_inertia

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "config/cases/paper_eq63.yaml"
TIGHT = Integrator("DOP853", 1e-12, 1e-14)


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


def _case_dict():
    return yaml.safe_load(PAPER.read_text())


# -- cases and shapes ------------------------------------------------------------------
def test_paper_case_loads(paper):
    assert (paper.A, paper.C, paper.I_r, paper.K_y) == (600.0, 1000.0, 200.0, 523.0)
    assert (paper.Ix, paper.Iy, paper.Iz) == (26.5, 21.2, 21.2)
    k1, k2 = paper.k
    assert k1 == 0.0 and k2 == pytest.approx(-0.25, abs=1e-12)


def test_shape_inverts_eq61():
    rng = np.random.default_rng(1)
    for k1, k2 in rng.uniform(-0.99, 0.99, size=(20, 2)):
        for model in SHAPE_MODELS:
            ii = [float(v) for v in tip_inertia(k1, k2, 20.0, 100.0, model)]
            assert shape_k(ii) == pytest.approx((k1, k2), abs=1e-12)


def test_shape_models_differ_by_a_constant_factor():
    """All three homogeneous models share the k-dependence; only the scale differs."""
    k = np.linspace(-0.9, 0.9, 7)
    k1, k2 = np.meshgrid(k, k)
    box = tip_inertia(k1, k2, 20.0, 100.0, "box")[0]
    for model in ("ellipsoid", "elliptic_cylinder"):
        ratio = tip_inertia(k1, k2, 20.0, 100.0, model)[0] / box
        assert np.ptp(ratio) < 1e-12 * ratio.mean()


def test_eq63_is_not_reproduced_by_the_stated_mass_and_density():
    """k1 = 0, k2 = -0.25, m = 20 kg, rho = 100 kg/m^3: ratios match Eq 63, magnitude does not."""
    box = np.array([float(v) for v in tip_inertia(0.0, -0.25, 20.0, 100.0, "box")])
    assert box / box[0] == pytest.approx(np.array([26.5, 21.2, 21.2]) / 26.5, rel=1e-12)
    assert box[0] == pytest.approx(1.3516, abs=1e-4)  # Eq 63 prints 26.5: 19.6 times larger
    # a box of edges a : b : c with b = c, a^2 = 0.6 c^2 and abc = 0.2 m^3, by hand:
    c = (0.2 / math.sqrt(0.6)) ** (1 / 3)
    assert box[0] == pytest.approx(20.0 * 2 * c**2 / 12, rel=1e-12)


def test_realisability_warnings(paper):
    w = paper.warnings()
    assert any("hub + rotor" in m and "violated" in m for m in w)
    assert any("whole satellite" in m and "borderline" in m for m in w)
    assert not any(m.startswith("tip:") for m in w)


@pytest.mark.parametrize(
    "mutate, key",
    [
        (lambda d: d["spacecraft"].pop("A"), "spacecraft.A"),
        (lambda d: d["spacecraft"].update(B=1.0), "spacecraft.B"),
        (lambda d: d["spacecraft"].update(C="big"), "spacecraft.C"),
        (lambda d: d["tip"].update(inertia=[26.5, -1.0, 21.2]), "tip.inertia[1]"),
        (lambda d: d.update(epsilon=0.0), "epsilon"),
        (lambda d: d.update(epsilon=-0.1), "epsilon"),
        (
            lambda d: d.update(tip={"shape": {"k1": 1.0, "k2": 0.0, "mass": 20, "density": 100}}),
            "tip.shape.k1",
        ),
        (
            lambda d: d.update(
                tip={"shape": {"k1": 0.0, "k2": 0.0, "mass": 20, "density": 100, "model": "sphere"}}
            ),
            "tip.shape.model",
        ),
        (lambda d: d["initial"].update(omega=[0.1, 0.0]), "initial.omega"),
    ],
)
def test_bad_case_names_the_key(mutate, key):
    d = _case_dict()
    mutate(d)
    with pytest.raises(ParameterError) as exc:
        Case.from_dict(d)
    assert exc.value.key == key


# -- scaling (Eq 14) --------------------------------------------------------------------
def test_scaling_values(paper):
    bar = barred(paper)
    wzp = (50.0 + 0.15) * 200.0 / 600.0
    assert bar.omega_z_prime == pytest.approx(wzp, rel=1e-15)
    assert bar.Ix == pytest.approx(26.5 / 6.0) and bar.C == pytest.approx(1000 / 600)
    assert bar.gamma == pytest.approx(math.sqrt(523.0 / (wzp**2 * 21.2)), rel=1e-14)
    ini = barred_initial(paper)
    assert ini.wx == pytest.approx(0.1 / (wzp * 0.01))
    assert ini.wz == pytest.approx(0.15 / (wzp * 0.01))


def test_scaling_round_trip(paper):
    rng = np.random.default_rng(2)
    t = rng.uniform(0, 100, 50)
    y = rng.normal(size=(6, 50))
    tau, yb = to_barred(paper, t, y)
    t2, y2 = from_barred(paper, tau, yb)
    assert np.allclose(t2, t, rtol=1e-15) and np.allclose(y2, y, rtol=1e-14, atol=0)


def test_case_from_barred_round_trip(paper):
    bar, ini = barred(paper), barred_initial(paper)
    for eps in (0.02, 0.005):
        c = case_from_barred(bar, ini, eps, paper.A, paper.I_r)
        b2, i2 = barred(c), barred_initial(c)
        for f in ("Ix", "Iy", "Iz", "C", "gamma", "omega_z_prime"):
            assert getattr(b2, f) == pytest.approx(getattr(bar, f), rel=1e-13)
        for f in ("wx", "wy", "wz", "alpha", "alpha_p"):
            assert getattr(i2, f) == pytest.approx(getattr(ini, f), rel=1e-13, abs=1e-15)


# -- equations of motion ----------------------------------------------------------------
def test_closed_form_solves_mass_matrix_system(paper):
    rng = np.random.default_rng(3)
    p = eom.Params.of(paper)._replace(T=0.7)
    for _ in range(20):
        y = rng.normal(size=6) * [0.2, 0.2, 0.2, 50, 0.5, 1.0]
        qdd = np.linalg.solve(eom.mass_matrix(y, p), eom.forcing(y, p))
        d = eom.rhs(0.0, y, p)
        assert np.allclose(d[[0, 1, 2, 3, 5]], qdd, rtol=1e-12, atol=1e-13)
        assert d[4] == y[5]


def test_invariants_conserved_over_120_s(paper):
    df = simulate(paper, 120.0, 0.05, TIGHT)
    drift = invariant_drift(df)
    assert drift["H_norm"] <= 1e-10 and drift["energy"] <= 1e-10


def test_rotor_torque_changes_energy_by_its_work(paper):
    """With T~ != 0, d(T+V)/dt = T~ omega_s and H_z grows at rate T~ only through the rotor."""
    from dataclasses import replace

    case = replace(paper, rotor_torque=0.5)
    df = simulate(case, 10.0, 0.001, TIGHT)
    work = np.trapezoid(0.5 * df.omega_s.to_numpy(), df.t.to_numpy())
    assert df.energy.iloc[-1] - df.energy.iloc[0] == pytest.approx(work, rel=1e-6)


def test_rigid_limit_matches_closed_form(paper):
    """Vanishing tip inertia (stiffness scaled to keep its frequency): rigid dual-spin motion."""
    from dataclasses import replace

    delta = 1e-11  # the tip perturbs the rates by O(delta / A): 1e-9 gives ~1e-9
    case = replace(
        paper, Ix=delta, Iy=delta, Iz=delta, K_y=523.0 / 21.2 * delta, alpha0=0.0, alpha_dot0=0.0
    )
    df = simulate(case, 100.0, 0.1, Integrator("DOP853", 1e-13, 1e-16))
    wz = case.omega0[2]
    lam = (case.I_r * (case.omega_s0 + wz) + (case.C - case.A) * wz) / case.A
    t = df.t.to_numpy()
    wx = case.omega0[0] * np.cos(lam * t)
    wy = case.omega0[0] * np.sin(lam * t)
    amp = case.omega0[0]
    assert np.max(np.abs(df.omega_x - wx)) / amp < 1e-9
    assert np.max(np.abs(df.omega_y - wy)) / amp < 1e-9
    assert np.max(np.abs(df.omega_z - wz)) / wz < 1e-9


def test_tip_oscillates_at_linearised_frequencies(paper):
    """omega(0) = 0, alpha(0) small: alpha is a sum of the two modes of the linear system.

    Linearised: A wx' + h wy = 0, A wy' + Iy a'' - h wx = 0, Iy (a'' + wy') + K a = 0, whose
    frequencies solve (A Iy - Iy^2) W^4 - A (K + Iy l^2) W^2 + A K l^2 = 0, l = h / A.
    """
    from dataclasses import replace

    case = replace(paper, omega0=(0.0, 0.0, 0.0), alpha0=1e-5)
    A, Iy, K = case.A, case.Iy, case.K_y
    lam = case.I_r * case.omega_s0 / A
    roots = np.roots([A * Iy - Iy**2, -A * (K + Iy * lam**2), A * K * lam**2])
    W = np.sqrt(np.sort(roots.real))
    df = simulate(case, 60.0, 0.01, TIGHT)
    t, a = df.t.to_numpy(), df.alpha.to_numpy()
    basis = np.stack([np.cos(W[0] * t), np.sin(W[0] * t), np.cos(W[1] * t), np.sin(W[1] * t)], 1)
    coef, *_ = np.linalg.lstsq(basis, a, rcond=None)
    assert np.max(np.abs(basis @ coef - a)) < 1e-6 * case.alpha0


def test_tighter_tolerance_changes_less_than_reported_bound(paper):
    """Reported bound: global error <= 300 rtol relative to amplitude for t <= 120 s."""
    a = simulate(paper, 120.0, 0.5, Integrator("DOP853", 1e-10, 1e-12))
    b = simulate(paper, 120.0, 0.5, Integrator("DOP853", 1e-12, 1e-14))
    for col in ("omega_x", "omega_y", "omega_z", "alpha"):
        diff = np.max(np.abs(a[col] - b[col])) / np.max(np.abs(b[col]))
        assert diff < 300 * 1e-10


# -- CLI --------------------------------------------------------------------------------
def test_cli_simulate_writes_table(tmp_path, paper):
    out = tmp_path / "traj.csv"
    assert main(["simulate", str(PAPER), "--t-end", "2", "--dt", "0.01", "--out", str(out)]) == 0
    import pandas as pd

    df = pd.read_csv(out)
    assert list(df.columns[:14]) == [
        "t",
        "tau",
        "omega_x",
        "omega_y",
        "omega_z",
        "omega_s",
        "alpha",
        "alpha_dot",
        "wx_bar",
        "wy_bar",
        "wz_bar",
        "alpha_bar",
        "H_norm",
        "energy",
    ]
    assert len(df) == 201 and df.t.iloc[-1] == pytest.approx(2.0)
    assert df.omega_x.iloc[0] == 0.1
    assert df.wx_bar.iloc[0] == pytest.approx(barred_initial(paper).wx)


def test_cli_check_prints_derived(capsys):
    import json

    assert main(["check", str(PAPER)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["gamma"] == pytest.approx(0.2971209, rel=1e-6)
    assert info["omega_z_prime"] == pytest.approx(16.716667, rel=1e-6)


@pytest.mark.parametrize(
    "args, key",
    [
        (["--t-end", "0", "--dt", "0.1"], "--t-end:"),
        (["--t-end", "1", "--dt", "-0.1"], "--dt:"),
        (["--t-end", "1", "--dt", "0.3"], "--t-end:"),
    ],
)
def test_cli_bad_times_exit_2(tmp_path, capsys, args, key):
    out = tmp_path / "x.csv"
    assert main(["simulate", str(PAPER), *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0] and "Traceback" not in err[0]
    assert not out.exists()


def test_cli_bad_case_exit_2(tmp_path, capsys):
    d = _case_dict()
    d["epsilon"] = 0
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(d))
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["dualspin: error: epsilon: must be > 0, got 0.0"]
    assert main(["check", str(tmp_path / "missing.yaml")]) == 2
