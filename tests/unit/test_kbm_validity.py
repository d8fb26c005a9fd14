"""The library refuses what the KBM closed form does not model, with explicit opt-ins."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from dualspin import kbm
from dualspin.errors import KBMRefusal, ResonanceRefusal, SingularParameterError
from dualspin.model.parameters import load_case
from dualspin.model.scaling import barred, barred_initial, case_from_barred

CASE = Path(__file__).resolve().parents[2] / "config" / "cases" / "paper_eq63.yaml"


@pytest.fixture(scope="module")
def case():
    return load_case(CASE)


def at_gamma(case, gamma):
    """The case with K_y set for ``gamma`` (every other barred quantity fixed)."""
    bar, ini = barred(case), barred_initial(case)
    return case_from_barred(dataclasses.replace(bar, gamma=gamma), ini, case.epsilon, case.A,
                            case.I_r, name=f"gamma_{gamma:g}")


def ratio(case, variant, gamma):
    bar = barred(case)
    p = {**{k: getattr(bar, k) for k in kbm.PARAMETER_KEYS}, "gamma": np.asarray(gamma)}
    return kbm.first_order_ratio(kbm.solve(p, barred_initial(case), variant, None))


@pytest.mark.parametrize(("change", "key"), [({"rotor_torque": 5.0}, "rotor_torque"),
                                             ({"c_y": 0.2}, "spacecraft.c_y")])
def test_torque_and_damping_are_refused_unless_allowed(case, change, key):
    forced = dataclasses.replace(case, **change)
    with pytest.raises(KBMRefusal) as exc:
        kbm.solve_case(forced, "derived")
    assert exc.value.key == key and exc.value.opt_in == "allow_unmodelled"
    assert not isinstance(exc.value, SingularParameterError)
    # opted in: the free, undamped solution of the same craft
    sol = kbm.solve_case(forced, "derived", allow_unmodelled=True)
    free = kbm.solve_case(case, "derived")
    for name in kbm.COEFFICIENT_NAMES:
        assert float(sol.coefficients[name]) == float(free.coefficients[name])
    assert [k for k, _ in kbm.unmodelled(forced)] == [key]
    assert kbm.unmodelled(case) == []


def test_near_resonance_refused_with_its_band_unless_allowed(case):
    near = at_gamma(case, 0.95)
    for variant in kbm.VARIANTS:
        with pytest.raises(ResonanceRefusal) as exc:
            kbm.solve_case(near, variant)
        e = exc.value
        assert e.key == "spacecraft.K_y" and e.opt_in == "allow_near_resonance"
        assert "near_singular" in e.reason and "gamma = 0.95" in e.reason
        lo, hi = e.band
        assert lo < 0.95 < 1.0 < hi
        assert f"{lo:.4g} < gamma < {hi:.4g}" in e.reason
        assert e.band == kbm.resonance_band(near, variant, 0.95)
        sol = kbm.solve_case(near, variant, allow_near_resonance=True)
        assert not sol.mask and float(kbm.first_order_ratio(sol)) > kbm.MAX_FIRST_ORDER
        assert not kbm.solve_case(near, variant, max_first_order=None).mask


def test_exact_resonance_has_no_opt_in(case):
    res = at_gamma(case, 1.0)
    with pytest.raises(ResonanceRefusal, match="gamma=1 resonance") as exc:
        kbm.solve_case(res, "derived", allow_near_resonance=True)
    assert exc.value.opt_in is None and exc.value.key == "spacecraft.K_y"


@pytest.mark.parametrize("variant", kbm.VARIANTS)
@pytest.mark.parametrize("around", [1.0, 1.0 / 3.0])
def test_band_limits_are_where_the_ratio_reaches_its_limit(case, variant, around):
    lo, hi = kbm.resonance_band(case, variant, around)
    assert lo < around < hi
    limit = kbm.MAX_FIRST_ORDER
    for g, out_side in ((lo, -1), (hi, 1)):
        r = ratio(case, variant, np.array([g * (1 - 1e-9 * out_side), g,
                                           g * (1 + 1e-9 * out_side)]))
        assert r[0] > limit >= r[2]  # inside, then outside
        assert r[1] == pytest.approx(limit, rel=1e-6)
    # every scanned gamma strictly inside the band is refused
    inside = np.exp(np.linspace(np.log(lo), np.log(hi), 401)[1:-1])
    assert np.all(~(ratio(case, variant, inside) <= limit))
    # a stricter limit widens the band
    lo2, hi2 = kbm.resonance_band(case, variant, around, max_first_order=0.1)
    assert lo2 < lo and hi2 > hi


def test_no_band_where_the_case_is_fine(case):
    assert kbm.resonance_band(case, "derived", float(barred(case).gamma)) is None
    for variant in kbm.VARIANTS:
        assert not kbm.solve_case(case, variant).mask


def test_design_search_refuses_a_forced_craft_before_work(case):
    from dualspin.analysis.design import TipFamily, design

    spec = {"k1": {"min": -0.5, "max": 0.5, "n": 3}, "k2": {"min": -0.5, "max": 0.5, "n": 3},
            "cut_n": 3, "candidates": 1, "tau_end": 1.0, "dtau": 0.5}
    with pytest.raises(KBMRefusal, match="rotor_torque"):
        design(dataclasses.replace(case, rotor_torque=1.0), TipFamily(20.0, 100.0), spec,
               "derived", {"rtol": 1e-8, "atol": 1e-10})
