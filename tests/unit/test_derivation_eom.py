"""Ties dualspin.model.eom (hand-derived, numeric) to dualspin.audit.derivation (sympy, from
Eq 4 + Eq 6) and checks the verdicts on the printed Eqs 7-11, 15-21."""

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from dualspin.audit import derivation as d
from dualspin.audit import paper as P
from dualspin.model import eom
from dualspin.model.parameters import load_case

CASE = Path(__file__).resolve().parents[2] / "config" / "cases" / "paper_eq63.yaml"


def _random_samples(n=20, seed=1993):
    """Random parameters (A > Ix, Iy; C > Iz; nonzero rotor torque and damping) and states."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        A, C = rng.uniform(300, 900), rng.uniform(400, 1500)
        Ix, Iy, Iz = rng.uniform(5, 60, size=3)
        p = eom.Params(A, C, rng.uniform(50, 300), rng.uniform(100, 1000), Ix, Iy, Iz,
                       rng.uniform(-5, 5), rng.uniform(0, 20))
        y = np.array([*rng.uniform(-1, 1, 3), rng.uniform(-60, 60), rng.uniform(-1.5, 1.5),
                      rng.uniform(-2, 2)])
        out.append((y, p))
    return out


SAMPLES = _random_samples()
# Relative agreement of two double-precision evaluations of the same closed forms; the
# accelerations pass through a 5x5 solve (condition number ~ A / (A - Iy) < 10^2 here).
RTOL = 1e-12


def _close(a, b, rtol=RTOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
    assert np.max(np.abs(a - b)) <= rtol * scale, (a, b)


@pytest.fixture(scope="module")
def lam():
    return d.lambdified_eom()


@pytest.mark.parametrize("k", range(len(SAMPLES)))
def test_eom_matches_symbolic_derivation(lam, k):
    y, p = SAMPLES[k]
    _close(eom.mass_matrix(y, p), lam.mass_matrix(y, p))
    _close(eom.forcing(y, p), lam.forcing(y, p))
    _close(eom.rhs(0.0, y, p), lam.rhs(0.0, y, p))
    _close(eom.angular_momentum(y, p), lam.angular_momentum(y, p))
    _close(eom.energy(y, p), lam.energy(y, p))


def test_derived_equations_conserve_energy_and_momentum_identically():
    rates = d.invariant_rates()
    assert rates["derived_energy"] == 0
    assert rates["derived_H_squared"] == 0
    assert rates["printed_energy"].subs(P.T_tilde, 0) != 0


def test_printed_and_derived_share_the_mass_matrix():
    Mp, _ = d.printed_system()
    M, _ = d.derived_system()
    assert all(sp.simplify(e) == 0 for e in (Mp - M))


def test_eom_verdicts():
    checks = {c["equation"]: c for c in d.eom_checks()}
    assert list(checks) == ["7", "8", "9", "10", "11"]
    assert {k: c["status"] for k, c in checks.items()} == {
        "7": "confirmed", "8": "differs", "9": "differs", "10": "confirmed", "11": "confirmed",
    }
    for c in checks.values():
        assert set(c) == {"equation", "status", "printed", "derived", "evidence", "effect",
                          "formulas"}
        assert all(isinstance(v, str) for k, v in c.items() if k != "formulas")
        # the effect's formulas are whole sympy expressions, the prose does not cut them
        assert all(sp.sympify(f["expr"], locals={"gamma": sp.Symbol("gamma")}) != 0
                   for f in c["formulas"])
        assert bool(c["formulas"]) == (c["status"] == "differs")
    assert d.eom_checks() == d.eom_checks()  # deterministic


def test_eq8_eq9_misprinted_terms():
    comp = d.compare_dimensional()
    assert {k: c.combination for k, c in comp.items()} == {
        "7": {"omega_x": 1}, "8": {"omega_y": 1}, "9": {"omega_z": 1}, "10": {"rotor": 1},
        "11": {"alpha": 1},
    }
    s = sp.sin(d.ALPHA)
    c = sp.cos(d.ALPHA)
    wx, wy, wz, _ = d.RATES
    ad, A, C = d.ALPHA_DOT, P.A, P.C
    # Eq 8: [A - C - 2 D s^2] omega_z alpha' printed where the derivation has omega_x omega_z
    D = P.I_x - P.I_z
    r8 = comp["8"].printed - comp["8"].derived
    assert d.term_differences(r8, (A - C - 2 * D * s**2) * wz * (ad - wx)) == []
    # Eq 9: D s^2 omega_z alpha' printed for D s^2 omega_x omega_y; -2 D s c omega_z alpha'
    # printed for +2 D s c omega_z alpha'
    r9 = comp["9"].printed - comp["9"].derived
    expected = D * s**2 * (wz * ad - wx * wy) - 4 * D * s * c * wz * ad
    assert d.term_differences(r9, expected) == []
    assert len(d.term_differences(r9, 0)) == 2  # two monomials: omega_z alpha', omega_x omega_y


def test_printed_rhs_differs_from_derived_by_the_residual(lam):
    """M (qdd_printed - qdd_derived) = -(printed - derived) at random states."""
    M, _ = d.derived_system()
    comp = d.compare_dimensional()
    resid = [comp[k].residual_expr() for k in P.DIMENSIONAL_IDS]
    rfun = sp.lambdify((d.STATE, d.PARAMS), resid, modules="numpy")
    case = load_case(CASE)
    p = eom.Params.of(case)
    rhs = d.printed_rhs(case)
    for y, _ in SAMPLES[:5]:
        dq = rhs(0.0, y) - lam.rhs(0.0, y, p)
        qdd = np.array([dq[0], dq[1], dq[2], dq[3], dq[5]])
        lhs = lam.mass_matrix(y, p) @ qdd
        _close(lhs, -np.array(rfun(tuple(y), tuple(p)), float), rtol=1e-9)
        assert dq[4] == 0.0


def test_nondimensional_verdicts():
    checks = {c["equation"]: c for c in d.nondim_checks()}
    assert list(checks) == ["15", "16", "17", "18", "19", "21"]
    assert all(c["status"] == "confirmed" for c in checks.values())
    # the printed dimensional Eqs 8, 9 scaled by Eq 14 do NOT give Eqs 16, 17: the misprint
    # is on the dimensional side
    nd_pr = d.nondim_of_printed()
    paper = {k: d.to_symbols(v) for k, v in P.printed_nondim().items()}
    for eq in ("15", "18", "19"):
        assert sp.expand(nd_pr[eq] - paper[eq]) == 0
    wx, wz, ap = d.BARRED[0], d.BARRED[2], d.ALPHA_BAR_P
    # Eq 8's omega_z alpha' becomes an O(1) term; its missing omega_x omega_z an O(eps) one
    assert sp.expand(nd_pr["16"] - paper["16"]
                     - (1 - P.C_bar) * (wz * ap - P.epsilon * wx * wz)) == 0
    a = d.ALPHA_BAR
    assert sp.expand(nd_pr["17"] - paper["17"]
                     + 4 * P.epsilon * (P.I_x_bar - P.I_z_bar) * wz * a * ap) == 0


def test_eq17_ocr_literal_reading_is_inconsistent():
    lit = d.to_symbols(P.printed_eq17_ocr_literal())
    assert sp.expand(lit - d.nondim_derived()["17"]) != 0
    assert {f["equation"] for f in P.OCR_FIXES} >= {"9", "17", "19"}
    for f in P.OCR_FIXES:
        assert set(f) == {"equation", "printed", "read_as", "reason"}


def test_printed_eom_drift_short_run():
    drift = d.printed_eom_drift(load_case(CASE), t_end=20.0)
    # derived equations: invariants to round-off of DOP853 at rtol 1e-12
    assert drift["derived"]["H_norm"] < 1e-12 and drift["derived"]["energy"] < 1e-12
    # printed equations: misprints break both invariants by many orders of magnitude more
    assert drift["printed"]["H_norm"] > 1e5 * max(drift["derived"]["H_norm"], 1e-16)
    assert drift["printed"]["energy"] > 1e5 * max(drift["derived"]["energy"], 1e-16)
    assert drift["printed"]["H_norm"] > 1e-6
