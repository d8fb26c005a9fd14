"""dualspin's full equations against the same craft built in Basilisk."""

import dataclasses

import numpy as np
import pytest

from dualspin.analysis import peer
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case

pytestmark = pytest.mark.slow  # builds the craft in Basilisk

TIGHT = Integrator("DOP853", 1e-12, 1e-14)
needs_basilisk = pytest.mark.skipif(
    not peer.available(), reason="Basilisk not installed (pip install 'dualspin[peer]')"
)


@pytest.fixture(scope="module")
def case():
    return load_case("config/cases/paper_eq63.yaml")


@pytest.mark.parametrize(
    ("diff", "peer_err", "own_err", "expected"),
    [
        (5e-9, 1e-9, 1e-11, "reproduced"),
        (5e-7, 1e-9, 1e-11, "differs"),  # resolved: far above both codes' errors
        (5e-7, 1e-6, 1e-11, "inconclusive"),  # Basilisk not converged enough to tell
        (5e-9, 2e-8, 1e-11, "inconclusive"),  # within target, but Basilisk's error is not
        (float("nan"), 1e-9, 1e-11, "inconclusive"),
    ],
)
def test_verdict_flips_with_the_numbers(diff, peer_err, own_err, expected):
    assert peer.verdict(diff, peer_err, own_err, 1e-8) == expected


@needs_basilisk
def test_mapping_gives_the_same_invariants_at_t0(case):
    run = peer.run(case, 1.0, 0.5, "RKF78", 1e-10)
    _, s = peer.compare(case, run, TIGHT)
    assert s["initial_mismatch"]["H_norm"] < 1e-14
    assert s["initial_mismatch"]["energy"] < 1e-14


@needs_basilisk
@pytest.mark.parametrize(
    ("torque", "until", "c_y"),
    [(0.0, np.inf, 0.0), (5.0, np.inf, 0.0), (5.0, 2.5, 0.0), (0.0, np.inf, 2.1), (5.0, 2.5, 2.1)],
)
def test_short_run_agrees_and_keeps_the_balance_laws(case, torque, until, c_y):
    """Free, torqued (also switched off inside the run), damped: the same states in both
    codes, |H| conserved, and the same change of T + V (the work of T~ and of c_y)."""
    c = dataclasses.replace(case, rotor_torque=torque, torque_until=until, c_y=c_y)
    run = peer.run(c, 5.0, 0.5, "RKF78", 1e-11)
    _, s = peer.compare(c, run, TIGHT)
    assert s["max_rate_diff"] < 1e-8
    assert s["drift"]["basilisk"]["H_norm"] < 1e-11
    if torque or c_y:  # work is done: T + V changes, identically in both codes
        assert s["drift"]["basilisk"]["energy"] > 1e-6
    assert abs(s["drift"]["basilisk"]["energy"] - s["drift"]["dualspin"]["energy"]) < 1e-9


@needs_basilisk
def test_rk4_converges_at_fourth_order(case):
    rows, _ = peer.convergence(case, 5.0, 0.5, "RK4", [0.02, 0.01, 0.005], 0.0)
    r1, r2 = rows[1]["max_rate_change"], rows[2]["max_rate_change"]
    assert 3.3 < np.log2(r1 / r2) < 4.7


@needs_basilisk
def test_a_wrong_hinge_convention_is_rejected(case):
    """Building the tip hinge about -y while reading its angle as alpha must not pass."""
    settings = {"t_end": 5.0, "sample": 0.5, "method": "RKF78", "ladder": [1e-9, 1e-11],
                "target": 1e-6}
    run = peer.run(case, 5.0, 0.5, "RKF78", 1e-11, flip_tip_axis=True)
    _, s = peer.compare(case, run, TIGHT)
    assert peer.verdict(s["max_rate_diff"], 1e-9, 1e-12, settings["target"]) == "differs"
    _, ok = peer.study(case, settings, Integrator("DOP853", 1e-11, 1e-13))
    assert ok["verdict"] == "reproduced"
