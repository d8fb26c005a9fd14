"""The KBM solution: printed transcription, symbolic re-derivation, fast numeric library."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from dualspin import kbm
from dualspin.audit import derivation_kbm as dk
from dualspin.audit import kbm_numeric as kn
from dualspin.audit import kbm_verdicts as kv
from dualspin.audit import paper_kbm as pk
from dualspin.errors import ParameterError, SingularParameterError
from dualspin.model.integrate import simulate_tau
from dualspin.model.parameters import load_case
from dualspin.model.scaling import barred, barred_initial, case_from_barred

CASE = Path(__file__).resolve().parents[2] / "config" / "cases" / "paper_eq63.yaml"
VARS = ("wx_bar", "wy_bar", "wz_bar", "alpha_bar")


@pytest.fixture(scope="module")
def case():
    return load_case(CASE)


def random_inputs(n: int, seed: int = 0):
    """Random barred parameters and initial states (alpha' != 0: beta_a != 0), no exact
    singularity; some are near-singular (pass max_first_order=None to keep them)."""
    rng = np.random.default_rng(seed)
    bar = {"Ix": rng.uniform(1, 6, n), "Iy": rng.uniform(1, 6, n), "Iz": rng.uniform(1, 6, n),
           "C": rng.uniform(0.5, 2, n), "gamma": rng.uniform(0.1, 2.5, n),
           "epsilon": rng.uniform(0.002, 0.03, n)}
    ini = {"wx": rng.normal(size=n), "wy": rng.normal(size=n), "wz": rng.normal(size=n),
           "alpha": rng.normal(0, 0.1, n), "alpha_p": rng.normal(0, 0.1, n)}
    return bar, ini


def max_error(sol, df):
    tau = df.tau.to_numpy()
    ev = sol.evaluate(tau)
    return max(float(np.max(np.abs(ev[v] - df[v].to_numpy()))) for v in VARS)


# -- printed transcription --------------------------------------------------------------
def test_printed_coefficients_are_in_the_base_symbols():
    co = pk.printed_coefficients()
    base = set(pk.BASE_SYMBOLS)
    assert set(pk.COEFFICIENT_NAMES) <= set(co)
    for name, expr in co.items():
        assert expr.free_symbols <= base, name


def test_eq58_reading_differs_from_the_ocr_literal():
    fixed = pk.printed_equations()["Omega_x1"][1]
    assert sp.simplify(pk.omega_x1_ocr_literal() - fixed) != 0
    assert any(f["equation"] == "58" for f in pk.OCR_FIXES)


# -- symbolic derivation ----------------------------------------------------------------
def test_rates_and_zeroth_order():
    r = dk.rates()
    assert r["A1_rate"] == r["B1_rate"] == r["E1_rate"] == 0
    lt = pk.long_term()
    assert sp.simplify(r["xi1"] - lt["xi1"]) == 0
    assert sp.simplify(r["psi1"] - lt["psi1"]) == 0
    zo = dk.zeroth_order()
    assert all(sp.simplify(zo[k] - pk.eq26()[k]) == 0 for k in ("f_x", "f_y"))


def test_derived_solution_has_no_first_order_residual():
    """Zero O(eps) residual in every harmonic, whatever the homogeneous coefficients."""
    assert dk.first_order_residual("derived") == {}


def test_printed_solution_residual_harmonics():
    res = dk.first_order_residual("printed")
    assert set(res) == {("15", "s", (0, 1)), ("15", "s", (1, -2)), ("16", "c", (0, 1)),
                        ("16", "s", (0, 1))}


def test_verdicts():
    status = {c["equation"]: c["status"] for c in kv.kbm_checks()}
    assert status["22-25"] == status["27-34"] == status["40"] == status["41"] == "confirmed"
    differs = {"47", "48", "50", "55", "56", "57", "58"}
    incomplete = {"38", "39", "49"}
    assert {k for k, v in status.items() if v == "differs"} == differs
    assert {k for k, v in status.items() if v == "incomplete"} == incomplete
    assert all(v == "confirmed" for k, v in status.items() if k not in differs | incomplete)
    assert set(status) >= {"22-25", "26", "27-34", "35", "36", "37", *map(str, range(38, 61))}


def test_computed_statuses_flip_on_other_input():
    printed = set(pk.SHORT_TERMS.values())
    derived = dk.derived_terms()
    x_p, x_d = ({t for t in s if t[0] == "x"} for s in (printed, derived))
    assert kv.form_status(x_p, x_d) == "incomplete"  # Omega_x6 sin(psi)
    assert kv.form_status(x_p | x_d, x_d) == "confirmed"
    assert kv.form_status(x_p | x_d | {("x", "s", (0, 3))}, x_d) == "differs"
    z = {t for t in printed if t[0] == "z"}
    assert kv.form_status(z - {("z", "c", (0, 2))}, z) == "incomplete"
    f = pk.eq26()
    assert dk.zeroth_order_residual(f["f_x"], f["f_y"]) == {}
    wrong = dk.zeroth_order_residual(-f["f_x"], f["f_y"])
    assert wrong and kv.residual_status(wrong) == "differs"
    assert kv.ansatz_status({}, []) == "confirmed"
    assert kv.ansatz_status({"15": {(2, 0)}}, []) == "differs"
    assert kv.ansatz_status({}, [(1, 0)]) == "differs"
    assert dk.forcing_outside() == {} and dk.unsolved_harmonics() == []


def test_linear_frequencies_are_roots_of_the_characteristic_polynomial():
    """The generated (c4, c2, c0) are used by kbm; here the symbolic ones, lambdified."""
    f = sp.lambdify((dk.Ix, dk.Iy, dk.Iz, dk.C, dk.g, dk.eps, dk.b),
                    dk.characteristic_coefficients())
    bar, ini = random_inputs(30, seed=7)
    args = (bar["Ix"], bar["Iy"], bar["Iz"], bar["C"], bar["gamma"], bar["epsilon"], ini["wz"])
    nu_x, nu_a, ok = kbm.linear_frequencies(*args)
    c4, c2, c0 = f(*args)
    assert ok.all()
    for nu in (nu_x, nu_a):
        w = nu * nu
        scale = np.abs(c4) * w * w + np.abs(c2) * w + np.abs(c0)
        assert np.all(np.abs(c4 * w * w - c2 * w + c0) <= 1e-12 * scale)
    small = kbm.linear_frequencies(*args[:5], 1e-6, args[6])
    np.testing.assert_allclose(small[0], 1.0, atol=1e-4)
    np.testing.assert_allclose(small[1], bar["gamma"], atol=1e-4)


def test_first_order_frequency_shifts():
    sh, r = dk.linear_frequency_shifts(), dk.rates()
    assert sp.simplify(sh["nu_x1"] - r["xi1"].subs(dk.e, 0)) == 0
    assert sp.simplify(sh["nu_a1"] - r["psi1"]) == 0


# -- numeric library vs symbolic ----------------------------------------------------------
def test_generated_module_is_regenerated_byte_for_byte():
    """A difference names the sympy versions when the installed one is not the header's."""
    from dualspin.audit import kbm_codegen

    committed = kbm_codegen.TARGET.read_text(encoding="utf-8")
    assert kbm_codegen.generate() == committed, kbm_codegen.version_note(committed)


def test_generated_header_names_the_sympy_version():
    import sympy

    from dualspin.audit import kbm_codegen

    text = kbm_codegen.HEADER.format(sympy=sympy.__version__)  # the header generate() writes
    assert kbm_codegen.sympy_version_of(text) == sympy.__version__
    assert kbm_codegen.version_note(text) == ""
    other = text.replace(f"sympy {sympy.__version__}:", "sympy 0.0.1:", 1)
    note = kbm_codegen.version_note(other)
    assert "sympy 0.0.1" in note and f"installed sympy is {sympy.__version__}" in note


def test_library_runs_without_sympy_and_numba():
    """The core install has neither: kbm imports and maps on the numpy path."""
    import subprocess
    import sys

    code = ("import sys; sys.modules['sympy'] = None; sys.modules['numba'] = None\n"
            "from dualspin import kbm\n"
            "bar = dict(Ix=4.4, Iy=3.5, Iz=3.5, C=5 / 3, gamma=[0.3, 1 + 1e-9], epsilon=0.01)\n"
            "ini = dict(wx=0.6, wy=0.1, wz=0.9, alpha=0.1, alpha_p=0.02)\n"
            "rms, flags = kbm.map_rms(bar, ini)\n"
            "assert list(flags) == [0, 128] and rms['rms_wx'][0] > 0, (rms, flags)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def _kernel_inputs():
    bar, ini = random_inputs(400, seed=11)
    g = bar["gamma"]
    g[:6] = [0.0, 1.0, 1.0 / 3.0, 1.0 + 1e-9, 1.0 + 1e-3, -1.0]
    bar["C"][6] = 0.0
    bar["epsilon"][7], bar["Iy"][7] = 0.3, 5.0  # 1 - eps Iy < 0
    ini["alpha"][8] = ini["alpha_p"][8] = 0.0  # e = 0
    bar["Ix"][9] = 1e300  # coefficients overflow to inf
    return bar, ini


@pytest.mark.parametrize("variant", kbm.VARIANTS)
@pytest.mark.slow  # numba compile of the map kernel (once per variant, then the disk cache)
def test_compiled_map_kernel_equals_the_numpy_path(variant):
    pytest.importorskip("numba")
    bar, ini = _kernel_inputs()
    for limit in (kbm.MAX_FIRST_ORDER, None, 0.05):
        r1, f1 = kbm.map_rms(bar, ini, variant, limit, compiled=True)
        r0, f0 = kbm.map_rms(bar, ini, variant, limit, compiled=False)
        np.testing.assert_array_equal(f1, f0)
        assert f1.any() and not f1.all()
        # same expressions, different round-off (numba's scalar powers): 1e-12 where the
        # first-order ratio is bounded; the unmasked near-singular points amplify it
        for k in r0:
            np.testing.assert_allclose(r1[k], r0[k], rtol=1e-12 if limit else 1e-8, err_msg=k)
            assert np.array_equal(np.isnan(r1[k]), f1 != 0)


@pytest.mark.slow  # numba compile of the map kernel (once per variant, then the disk cache)
def test_compiled_map_kernel_has_one_signature_for_scalars_and_arrays():
    """Scalars, size-1, broadcast, read-only and n-d inputs all reach the one compiled
    signature (no second compile) and give the bits of full arrays; improved reads the most
    inputs."""
    pytest.importorskip("numba")
    from dualspin.kbm import kernel

    variant = "improved"
    bar, ini = _kernel_inputs()
    scalar_ini = {k: v[20] for k, v in ini.items()}
    scalar_bar = {**bar, "C": bar["C"][21], "epsilon": np.array([bar["epsilon"][22]])}
    full = bar["Ix"].shape
    r0, f0 = kbm.map_rms({k: np.array(np.broadcast_to(v, full)) for k, v in scalar_bar.items()},
                         {k: np.full(full, v) for k, v in scalar_ini.items()}, variant)
    mixed = [(scalar_bar, scalar_ini),
             ({k: np.broadcast_to(v, full) for k, v in scalar_bar.items()}, scalar_ini),
             ({k: np.repeat(v, 2)[::2] if np.ndim(v) else v for k, v in scalar_bar.items()},
              {k: np.full((1,), v) for k, v in scalar_ini.items()})]  # strided, size 1
    for b, i in mixed:
        r1, f1 = kbm.map_rms(b, i, variant)
        np.testing.assert_array_equal(f1, f0)
        for k in r0:
            np.testing.assert_array_equal(r1[k], r0[k], err_msg=k)
    grid = {k: np.reshape(np.broadcast_to(v, full), (20, 20)) for k, v in scalar_bar.items()}
    r2, f2 = kbm.map_rms(grid, scalar_ini, variant)
    np.testing.assert_array_equal(f2.ravel(), f0)
    np.testing.assert_array_equal(r2["rms_wx"].ravel(), r0["rms_wx"])
    loop = kernel.compiled_loop(variant)
    assert loop.signatures == [kernel.LOOP_SIGNATURE.args]
    with pytest.raises(TypeError):  # other argument types are refused, not compiled
        loop(*[1.0] * kernel.N_INPUTS, 0.5, *np.empty((4, 2)), np.empty(2, np.uint8))


def _optimised_ir(dispatcher) -> str:
    """LLVM IR of a dispatcher's one overload after optimisation, also when it was loaded
    from numba's disk cache (where ``inspect_llvm`` returns nothing): the module numba keeps
    for linking, which it caches next to the object code."""
    library = dispatcher.overloads[dispatcher.signatures[0]].library
    return str(library._get_module_for_linking())


@pytest.mark.parametrize("variant", kbm.VARIANTS)
@pytest.mark.slow  # numba compile of the map kernel (once per variant, then the disk cache)
def test_compiled_map_loop_is_vectorised(variant):
    """The loop body has no branch or dynamic tuple index left: LLVM emits vector code (read
    from the loop map_rms runs, compiled or loaded from the cache)."""
    pytest.importorskip("numba")
    from dualspin.kbm import kernel

    ir = _optimised_ir(kernel.compiled_loop(variant))
    assert "define" in ir and "fadd" in ir, "no optimised code found for the map loop"
    assert re.search(r"<[2-9] x double>", ir), "the map loop compiles to scalar code only"


@pytest.mark.slow  # numba compile of the map kernel (once per variant, then the disk cache)
def test_map_rms_shapes_and_fallback(monkeypatch):
    from dualspin.kbm import kernel

    bar, ini = random_inputs(12, seed=12)
    grid = {k: v.reshape(3, 4) for k, v in bar.items()}
    rms, flags = kbm.map_rms(grid, {k: v[0] for k, v in ini.items()})
    assert rms["rms_wx"].shape == flags.shape == (3, 4)
    with pytest.raises(ParameterError, match="variant"):
        kbm.map_rms(grid, ini, "exact", compiled=True)
    monkeypatch.setattr(kernel, "numba", None)
    r0, f0 = kbm.map_rms(grid, {k: v[0] for k, v in ini.items()})
    np.testing.assert_array_equal(f0, flags)
    np.testing.assert_allclose(r0["rms_wx"], rms["rms_wx"], rtol=1e-12)
    with pytest.raises(ParameterError, match="compiled"):
        kbm.map_rms(grid, ini, compiled=True)
    with pytest.raises(ParameterError, match="variant"):
        kbm.map_rms(grid, ini, "exact", compiled=False)


@pytest.mark.parametrize("variant", kbm.VARIANTS)
def test_coefficients_agree_with_symbolic(variant):
    bar, ini = random_inputs(40, seed=1)
    sol = kbm.solve(bar, ini, variant, max_first_order=None)
    c = sol.constants
    args = [c["a"], c["b"], c["e"], c["beta_x"], c["beta_a"], bar["gamma"], bar["Ix"],
            bar["Iy"], bar["Iz"], bar["C"]]
    if variant == "printed":
        ref = dk.lambdified_printed()(*args)
    else:
        kappa = (c["nu_torsion"] - bar["gamma"]) / bar["epsilon"]
        ref = dk.lambdified_derived()(*args, c["nu_precession"], c["nu_torsion"], kappa)
    for name, v in ref.items():
        got = sol.coefficients.get(name, c.get(name))
        # round-off of the cse'd symbolic expressions vs the hand-coded ones
        np.testing.assert_allclose(got, v, rtol=1e-10, atol=1e-12, err_msg=name)
    if variant == "printed":
        assert np.all(sol.coefficients["Omega_x6"] == 0)


def test_vectorised_equals_scalar_loop():
    bar, ini = random_inputs(12, seed=2)
    grid = {k: v.reshape(3, 4) for k, v in bar.items()}
    grid_ini = {k: v.reshape(3, 4) for k, v in ini.items()}
    tau = np.linspace(0, 50, 7)
    for variant in kbm.VARIANTS:
        vec = kbm.solve(grid, grid_ini, variant, max_first_order=None)
        ev = vec.evaluate(tau)
        assert ev["wx_bar"].shape == (3, 4, 7)
        for i in range(3):
            for j in range(4):
                one = kbm.solve({k: v[i, j] for k, v in grid.items()},
                                {k: v[i, j] for k, v in grid_ini.items()}, variant, None)
                for n, v in one.coefficients.items():
                    assert vec.coefficients[n][i, j] == pytest.approx(float(v), rel=1e-14,
                                                                      abs=1e-15)
                e1 = one.evaluate(tau)
                for v in VARS:
                    np.testing.assert_allclose(ev[v][i, j], e1[v], rtol=1e-14, atol=1e-14)


def test_evaluate_shapes_and_scalar_tau():
    bar, ini = random_inputs(6, seed=3)
    sol = kbm.solve(bar, {k: v[0] for k, v in ini.items()})
    assert sol.evaluate(1.5)["wz_bar"].shape == (6,)
    assert sol.evaluate(np.zeros((2, 5)))["alpha_bar"].shape == (6, 2, 5)
    assert sol.unperturbed(np.arange(4.0))["wx_bar"].shape == (6, 4)


def test_rms_definition():
    bar, ini = random_inputs(5, seed=4)
    sol = kbm.solve(bar, ini)
    k, r = sol.coefficients, sol.rms()
    x = np.sqrt(sum(k[f"Omega_x{i}"] ** 2 for i in range(7)) / 6)
    z = np.sqrt(sum(k[f"Omega_z{i}"] ** 2 for i in range(4)) / 4)
    a = np.sqrt(sum(k[n] ** 2 for n in ("A0", "A1", "A2")) / 3)
    np.testing.assert_allclose(r["rms_wx"], x, rtol=1e-14)
    np.testing.assert_allclose(r["rms_wz"], z, rtol=1e-14)
    np.testing.assert_allclose(r["rms_alpha"], a, rtol=1e-14)
    one = kbm.solve({n: v[2] for n, v in bar.items()}, {n: v[2] for n, v in ini.items()}).rms()
    assert np.shape(one["rms_wx"]) == () and one["rms_wx"] == r["rms_wx"][2]


# -- masks and errors ---------------------------------------------------------------------
def test_masks_flag_exactly_the_singular_points():
    g = np.array([0.0, 1.0, 1.0 / 3.0, 0.5, 0.3, 1.0 + 1e-9, 2.0, 1.0 / 3.0 + 1e-12])
    bar = {"Ix": 4.4, "Iy": 3.5, "Iz": 3.5, "C": 5 / 3, "gamma": g, "epsilon": 0.01}
    ini = {"wx": 0.6, "wy": 0.1, "wz": 0.9, "alpha": 0.1, "alpha_p": 0.02}
    expected = np.array([True, True, True, False, False, False, False, False])
    for variant in kbm.VARIANTS:
        sol = kbm.solve(bar, ini, variant, max_first_order=None)
        np.testing.assert_array_equal(sol.mask, expected)
        reason = sol.reason
        # (improved: at gamma = 0 the linearised torsion frequency is 0 too, also reported)
        assert reason[0].startswith("gamma=0")
        assert list(reason[1:3]) == ["gamma=1 resonance", "3*gamma=1 resonance"]
        assert np.all(reason[3:] == "")
        for v in sol.coefficients.values():
            assert np.all(np.isnan(v[expected]))
            assert np.all(np.isfinite(v[~expected]))
        assert np.all(np.isfinite(sol.rms()["rms_wx"][~expected]))


def test_solve_case_raises_on_a_singular_case(case):
    bar, ini = barred(case), barred_initial(case)
    res = case_from_barred(dataclasses.replace(bar, gamma=1.0), ini, case.epsilon, case.A,
                           case.I_r)
    with pytest.raises(SingularParameterError, match="gamma=1 resonance"):
        kbm.solve_case(res, "derived")


def test_near_singular_points_are_masked():
    """gamma = 1 + 1e-9: no exact zero, but the first-order terms dwarf the zeroth order."""
    bar = {"Ix": 4.4, "Iy": 3.5, "Iz": 3.5, "C": 5 / 3, "gamma": np.array([1.0 + 1e-9, 0.3]),
           "epsilon": 0.01}
    ini = {"wx": 0.6, "wy": 0.1, "wz": 0.9, "alpha": 0.1, "alpha_p": 0.02}
    for variant in kbm.VARIANTS:
        raw = kbm.solve(bar, ini, variant, max_first_order=None)
        assert not np.any(raw.mask)
        assert kbm.first_order_ratio(raw)[0] > 1e12
        sol = kbm.solve(bar, ini, variant)
        np.testing.assert_array_equal(sol.mask, [True, False])
        assert list(sol.reason) == [kbm.REASONS[128], ""]
        assert np.isnan(sol.coefficients["Omega_x1"][0])
        assert np.isnan(kbm.first_order_ratio(sol)[0])
        # a threshold is a threshold: above the ratio of the point, it is kept
        r = float(kbm.first_order_ratio(raw)[0])
        assert not kbm.solve(bar, ini, variant, max_first_order=2 * r).mask[0]


def test_first_order_ratio_grows_towards_the_resonance():
    dg = np.array([0.3, 0.1, 1e-2, 1e-3, 1e-4, 1e-6])
    bar = {"Ix": 4.4, "Iy": 3.5, "Iz": 3.5, "C": 5 / 3, "gamma": np.concatenate([1 - dg, 1 + dg]),
           "epsilon": 0.01}
    ini = {"wx": 0.6, "wy": 0.1, "wz": 0.9, "alpha": 0.1, "alpha_p": 0.02}
    for variant in kbm.VARIANTS:
        r = kbm.first_order_ratio(kbm.solve(bar, ini, variant, max_first_order=None))
        for side in (r[:6], r[6:]):
            assert np.all(np.diff(side) > 0)
            # eps / |gamma - 1|^2 close to the resonance
            assert side[-1] / side[-2] == pytest.approx(1e4, rel=0.05)


def test_first_order_ratio_by_hand(case):
    sol = kbm.solve_case(case, "printed")
    c, k = sol.constants, sol.coefficients
    top = max(abs(float(v)) for v in k.values())
    zeroth = max(float(c["a"] + abs(c["f_x"])), float(c["a"] + abs(c["f_y"])),
                 abs(float(c["b"])), float(c["e"]))
    assert float(kbm.first_order_ratio(sol)) == pytest.approx(case.epsilon * top / zeroth,
                                                              rel=1e-14)
    zero = kbm.solve({"Ix": 4.4, "Iy": 3.5, "Iz": 3.5, "C": 5 / 3, "gamma": 0.3,
                      "epsilon": 0.01}, {"wx": 0.0, "wy": 0.0, "wz": 0.0, "alpha": 0.0,
                                         "alpha_p": 0.0})
    assert float(kbm.first_order_ratio(zero)) == 0.0 and not zero.mask


def test_paper_case_is_not_near_singular(case):
    for variant in kbm.VARIANTS:
        sol = kbm.solve_case(case, variant)
        assert not sol.mask
        assert float(kbm.first_order_ratio(sol)) < 0.05 * kbm.MAX_FIRST_ORDER


def test_near_singular_criterion_marks_where_the_closed_form_fails(case):
    """Against the full equations over tau in [0, 100]: gamma = 0.9 (ratio 0.8 > 0.5) is
    masked and its closed form is off by more than the amplitude; gamma = 0.6 (0.03) is kept
    and within 10 %."""
    bar, ini = barred(case), barred_initial(case)
    for g, masked in ((0.9, True), (0.6, False)):
        c = case_from_barred(dataclasses.replace(bar, gamma=g), ini, case.epsilon, case.A,
                             case.I_r)
        assert bool(kbm.solve(barred(c), barred_initial(c), "derived").mask) is masked
        df = simulate_tau(c, 100.0, 0.1)
        err = max_error(kbm.solve_case(c, "derived", max_first_order=None), df)
        amp = max(float(np.max(np.abs(df[v]))) for v in ("wx_bar", "wy_bar"))
        assert (err > amp) if masked else (err < 0.1 * amp)


def test_solve_case_raises_near_the_resonance(case):
    bar, ini = barred(case), barred_initial(case)
    res = case_from_barred(dataclasses.replace(bar, gamma=1.0 + 1e-9), ini, case.epsilon,
                           case.A, case.I_r)
    with pytest.raises(SingularParameterError, match="near_singular"):
        kbm.solve_case(res, "derived")
    with pytest.raises(ParameterError, match="max_first_order"):
        kbm.solve_case(case, "derived", max_first_order=0.0)


def test_bad_inputs():
    bar, ini = random_inputs(3)
    with pytest.raises(ParameterError, match="variant"):
        kbm.solve(bar, ini, "exact")
    with pytest.raises(ParameterError, match="bar.Iy"):
        kbm.solve({**bar, "Iy": np.array([1.0, np.nan, 2.0])}, ini)
    with pytest.raises(ParameterError, match="init.alpha_p"):
        kbm.solve(bar, {k: v for k, v in ini.items() if k != "alpha_p"})
    with pytest.raises(ParameterError, match="epsilon"):
        kbm.solve({**bar, "epsilon": 0.0}, ini)
    with pytest.raises(ParameterError, match="shape"):
        kbm.solve({**bar, "C": np.ones(2)}, ini)


# -- initial conditions and residual --------------------------------------------------------
@pytest.mark.parametrize("variant", ["derived", "improved"])
def test_initial_conditions_matched_exactly(variant):
    bar, ini = random_inputs(30, seed=5)
    sol = kbm.solve(bar, ini, variant, max_first_order=None)
    ev = sol.evaluate(0.0)
    # round-off of eps * (sum of coefficients that cancel at tau = 0); near gamma = 1 they
    # are large (gamma = 1.0017 is among these points: coefficients up to 3e7), and the
    # generated expanded polynomials in gamma lose a few more digits there (4e-14 of it)
    scale = bar["epsilon"] * np.max(np.abs(np.stack(list(sol.coefficients.values()))), axis=0)
    for v, k in (("wx_bar", "wx"), ("wy_bar", "wy"), ("wz_bar", "wz"), ("alpha_bar", "alpha"),
                 ("alpha_p_bar", "alpha_p")):
        assert np.all(np.abs(ev[v] - ini[k]) <= 1e-14 * (1 + np.abs(ini[k])) + 1e-13 * scale), v


def test_printed_initial_mismatch_is_first_order():
    bar, ini = random_inputs(30, seed=5)
    sol = kbm.solve(bar, ini, "printed", max_first_order=None)
    err = np.abs(sol.evaluate(0.0)["wx_bar"] - ini["wx"]) / bar["epsilon"]
    assert np.median(err) > 1e-3  # an O(eps) mismatch, not round-off


def test_residual_is_second_order_in_eps(case):
    """Max residual of Eqs 15-21 over the phases: derived ~ eps^2, printed ~ eps."""
    rs = kn.residual_scaling(barred(case), barred_initial(case), epsilons=(0.02, 0.01))
    assert rs["derived"][0] / rs["derived"][1] == pytest.approx(4.0, rel=0.1)
    assert rs["printed"][0] / rs["printed"][1] < 3.0


# -- against the full equations ---------------------------------------------------------------
def test_paper_case_against_numerical(case):
    """tau in [0, 100], eps = 0.01: measured max errors 0.054 (derived), 4.1e-4 (improved).

    The derived error is the secular O(eps^2 tau) phase drift of xi (its O(eps^2) rate
    error is 8.7e-4, about 8.7 eps^2), so it is ~5 eps^2 tau here; the improved rates
    remove it, leaving the O(eps^2) amplitude error.
    """
    df = simulate_tau(case, 100.0, 0.05)
    assert max_error(kbm.solve_case(case, "derived"), df) < 0.07
    assert max_error(kbm.solve_case(case, "improved"), df) < 1e-3
    un = kbm.solve_case(case, "derived").unperturbed(df.tau.to_numpy())
    assert np.max(np.abs(un["wx_bar"] - df.wx_bar.to_numpy())) > 0.5


def test_halving_eps_quarters_the_error(case):
    """Barred parameters fixed, tau in [0, 100]: error ratio 4 per halving (slope 2)."""
    bar, ini = barred(case), barred_initial(case)
    errs = []
    for eps in (0.02, 0.01, 0.005):
        c = case_from_barred(bar, ini, eps, case.A, case.I_r, case.L)
        errs.append(max_error(kbm.solve_case(c, "derived"), simulate_tau(c, 100.0, 0.05)))
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    np.testing.assert_allclose(slopes, 2.0, atol=0.15)


def test_improved_rates_cut_the_long_time_phase_error(case):
    """tau = 2000: xi phase error 1.68 rad (derived) -> 0.010 rad (improved)."""
    pe = kn.phase_errors(case, 2000.0, 0.5)
    assert abs(pe["derived"]["xi"]) > 1.0
    assert abs(pe["improved"]["xi"]) < 0.05
    assert abs(pe["improved"]["psi"]) < 0.5 * abs(pe["derived"]["psi"])


def test_initial_constants_reproduce_the_state():
    """Eqs 22-25 at tau = 0 (and d/dtau of Eq 25) with the constants of initial_constants."""
    ic = dk.initial_constants()
    sym = (dk.WX0, dk.WY0, dk.WZ0, dk.AL0, dk.ALP0, pk.gamma, pk.I_y_bar)
    f = sp.lambdify(sym, [ic[k] for k in ("a", "e", "a_cos_beta_x", "a_sin_beta_x",
                                          "e_cos_beta_a", "e_sin_beta_a", "b")])
    bar, ini = random_inputs(8, seed=6)
    a, e, acx, asx, ecx, esx, b = f(ini["wx"], ini["wy"], ini["wz"], ini["alpha"],
                                    ini["alpha_p"], bar["gamma"], bar["Iy"])
    fx = e * bar["gamma"] ** 2 * bar["Iy"] / (bar["gamma"] ** 2 - 1)
    np.testing.assert_allclose(acx + fx * ecx / e, ini["wx"], rtol=1e-13)
    np.testing.assert_allclose(asx + bar["gamma"] * fx * esx / e, ini["wy"], rtol=1e-13)
    np.testing.assert_allclose(-bar["gamma"] * esx, ini["alpha_p"], rtol=1e-13)
    sol = kbm.solve(bar, ini, max_first_order=None)
    np.testing.assert_allclose(sol.constants["a"], a, rtol=1e-13)
    np.testing.assert_allclose(sol.constants["e"], e, rtol=1e-13)
    np.testing.assert_allclose(sol.constants["a"] * np.cos(sol.constants["beta_x"]), acx,
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(b, ini["wz"])


def test_compiled_loops_are_keyed_by_the_sources_they_inline(tmp_path):
    """numba's disk cache keys a loop by its own bytecode and closure, not by what it
    inlines: each loop holds the digest of the sources it inlines in its closure, so an edit
    of the coefficients or the generated expressions compiles it again."""
    import types

    from dualspin.kbm import generated, kernel, screen

    assert kernel.SOURCE_DIGEST == kernel.source_digest(kernel, generated)
    assert screen.SOURCE_DIGEST == kernel.source_digest(screen, kernel, generated)
    for loop, digest in ((kernel.loop_for(0), kernel.SOURCE_DIGEST),
                         (screen._loop_for(0), screen.SOURCE_DIGEST)):
        assert digest in [cell.cell_contents for cell in loop.__closure__]
    module = types.SimpleNamespace(__file__=str(tmp_path / "m.py"))
    (tmp_path / "m.py").write_text("x = 1\n")
    before = kernel.source_digest(module)
    (tmp_path / "m.py").write_text("x = 2\n")
    assert kernel.source_digest(module) != before
