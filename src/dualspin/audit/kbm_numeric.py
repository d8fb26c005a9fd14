"""The KBM derivation applied to numbers: residuals of the numeric solutions in Eqs 15-21,
phase errors against the full equations, and the tie of :mod:`dualspin.kbm` to the symbols."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from dualspin.audit import derivation_kbm as DK
from dualspin.audit import paper as P
from dualspin.audit import paper_kbm as PK


def _solution_functions(sol, i):
    """(wx, wy, wz, alpha, d/dtau) of point i of a KBMSolution, as sympy in xi, psi."""
    c = {k: float(np.ravel(v)[i]) for k, v in sol.constants.items()}
    k = {n: float(np.ravel(v)[i]) for n, v in sol.coefficients.items()}
    x, p = PK.xi, PK.psi
    form = PK.solution_form(c["a"], c["b"], c["e"], c["f_x"], c["f_y"], c["epsilon"],
                            DK.short_term_expressions(k))
    nx, na = c["nu_precession"], c["nu_torsion"]

    def ddtau(f):
        return nx * sp.diff(f, x) + na * sp.diff(f, p)

    return form["wx"], form["wy"], form["wz"], form["alpha"], ddtau


def solution_residual(sol, n_points: int = 200, seed: int = 0) -> np.ndarray:
    """Max |residual| of Eqs 15, 16, 19, 21 (printed, eps kept as in the solution) over
    random phases (xi, psi), for every point of a (flattened) KBMSolution: shape (n, 4).

    Evaluated with the solution's own eps, rates and coefficients; a first-order-consistent
    solution leaves O(eps^2).
    """
    rng = np.random.default_rng(seed)
    xs, ps = rng.uniform(0, 2 * np.pi, (2, n_points))
    nd = P.printed_nondim()
    out = []
    for i in range(sol.mask.size):
        par = {s: float(np.ravel(sol.parameters[k])[i]) for s, k in (
            (DK.eps, "epsilon"), (DK.g, "gamma"), (DK.Ix, "Ix"), (DK.Iy, "Iy"), (DK.Iz, "Iz"),
            (DK.C, "C"))}
        wx, wy, wz, al, dd = _solution_functions(sol, i)
        row = []
        for k in DK.EQUATIONS:
            r = DK.substitute(nd[k], wx, wy, wz, al, dd).xreplace(par)
            f = sp.lambdify((PK.xi, PK.psi), r, modules="numpy")
            row.append(float(np.max(np.abs(f(xs, ps)))))
        out.append(row)
    return np.array(out)


def residual_scaling(bar, init, epsilons=(0.02, 0.01, 0.005)) -> dict[str, list[float]]:
    """Max residual (over Eqs 15-21 and phases) of each variant at each eps (barred fixed)."""
    from dualspin import kbm

    bar = dict(bar.__dict__) if hasattr(bar, "__dict__") else dict(bar)
    out = {}
    for v in kbm.VARIANTS:
        res = []
        for ep in epsilons:
            sol = kbm.solve({**bar, "epsilon": ep}, init, v)
            res.append(float(solution_residual(sol).max()))
        out[v] = res
    return out


def phase_errors(case, tau_end: float = 2000.0, dtau: float = 0.5,
                 window: float = 100.0) -> dict[str, dict[str, float]]:
    """Phase errors [rad] of the xi and psi motions of each variant against the full
    equations (:func:`dualspin.model.integrate.simulate_tau`), averaged over the last ``window``.

    xi: the phase of (wx + i wy)_numerical * conj(wx + i wy)_variant (dominated by the
    a e^{i xi} term); psi: the same with alpha - i alpha'/gamma ~ e e^{i psi}. Both are
    unwrapped along tau; also the max |wx_bar error| over the window.
    """
    from dualspin import kbm
    from dualspin.model.integrate import simulate_tau
    from dualspin.model.scaling import omega_z_prime

    num = simulate_tau(case, tau_end, dtau)
    tau = num.tau.to_numpy()
    sel = tau >= tau_end - window
    zn = num.wx_bar.to_numpy() + 1j * num.wy_bar.to_numpy()
    gam = float(kbm.solve_case(case, "derived").constants["gamma"])
    an = num.alpha_bar.to_numpy() - 1j * num.alpha_dot.to_numpy() / omega_z_prime(case) / gam
    out = {}
    for v in (*kbm.VARIANTS, "unperturbed"):
        sol = kbm.solve_case(case, "derived" if v == "unperturbed" else v)
        ev = sol.unperturbed(tau) if v == "unperturbed" else sol.evaluate(tau)
        zm = ev["wx_bar"] + 1j * ev["wy_bar"]
        am = ev["alpha_bar"] - 1j * ev["alpha_p_bar"] / gam
        out[v] = {
            "xi": float(np.mean(np.unwrap(np.angle(zn * np.conj(zm)))[sel])),
            "psi": float(np.mean(np.unwrap(np.angle(an * np.conj(am)))[sel])),
            "max_wx_error": float(np.max(np.abs(ev["wx_bar"] - num.wx_bar.to_numpy())[sel])),
        }
    return out




#: a generic regular point (barred; beta_x, beta_a != 0) for checks that need numbers
PROBE_BAR = {"Ix": 4.4, "Iy": 3.5, "Iz": 3.2, "C": 5 / 3, "gamma": 0.3, "epsilon": 0.01}
PROBE_INIT = {"wx": 0.6, "wy": 0.1, "wz": 0.9, "alpha": 0.1, "alpha_p": 0.02}


def numeric_tie(n: int = 50, seed: int = 0) -> dict:
    """Max relative difference of :mod:`dualspin.kbm` from the lambdified symbolic
    coefficients (every variant, random regular points with beta_x, beta_a != 0)."""
    from dualspin import kbm

    rng = np.random.default_rng(seed)
    bar = {"Ix": rng.uniform(1, 6, n), "Iy": rng.uniform(1, 6, n), "Iz": rng.uniform(1, 6, n),
           "C": rng.uniform(0.5, 2, n), "gamma": rng.choice([0.25, 0.6, 1.7], n)
           * rng.uniform(0.8, 1.2, n), "epsilon": rng.uniform(0.002, 0.03, n)}
    ini = {"wx": rng.normal(size=n), "wy": rng.normal(size=n), "wz": rng.normal(size=n),
           "alpha": rng.normal(0, 0.1, n), "alpha_p": rng.normal(0, 0.1, n)}
    worst = 0.0
    for v in kbm.VARIANTS:
        sol = kbm.solve(bar, ini, v, max_first_order=None)
        c = sol.constants
        args = [c["a"], c["b"], c["e"], c["beta_x"], c["beta_a"], bar["gamma"], bar["Ix"],
                bar["Iy"], bar["Iz"], bar["C"]]
        if v == "printed":
            ref = DK.lambdified_printed()(*args)
        else:
            kap = (c["nu_torsion"] - bar["gamma"]) / bar["epsilon"]
            ref = DK.lambdified_derived()(*args, c["nu_precession"], c["nu_torsion"], kap)
        for name, val in ref.items():
            got = sol.coefficients.get(name, c.get(name))
            worst = max(worst, float(np.max(np.abs(got - val) / (1.0 + np.abs(val)))))
    return {"max_rel_diff": worst, "points": n, "variants": list(kbm.VARIANTS),
            "what": "dualspin.kbm coefficients vs lambdified derivation_kbm / paper_kbm "
                    "(|diff| / (1 + |value|))"}


@lru_cache(maxsize=1)
def residual_summary() -> dict[str, str]:
    """Readable residual and initial-condition facts of the three variants (JSON-ready)."""
    from dualspin import kbm

    pr = DK.first_order_residual("printed")
    out = {
        "derived, O(eps) residual of Eqs 15, 16, 19, 21 (symbolic, every harmonic)":
            "0" if DK.first_order_residual("derived") == {} else "NONZERO",
        "printed, O(eps) residual (symbolic)": "; ".join(
            f"Eq {k[0]} {'cos' if k[1] == 'c' else 'sin'}({k[2][0]} xi + {k[2][1]} psi): {v}"
            for k, v in pr.items()),
    }
    eps_list = (0.02, 0.01, 0.005)
    rs = residual_scaling(PROBE_BAR, PROBE_INIT, eps_list)
    for v, r in rs.items():
        slope = np.log2(r[0] / r[-1]) / np.log2(eps_list[0] / eps_list[-1])
        out[f"{v}, max residual at eps = {eps_list} (probe point)"] = (
            ", ".join(f"{x:.3g}" for x in r) + f" (order {slope:.2f})")
    for v in kbm.VARIANTS:
        ev = kbm.solve(PROBE_BAR, PROBE_INIT, v).evaluate(0.0)
        mis = {k: (float(ev[k]) - PROBE_INIT[i]) / PROBE_BAR["epsilon"] for k, i in (
            ("wx_bar", "wx"), ("wy_bar", "wy"), ("wz_bar", "wz"), ("alpha_bar", "alpha"),
            ("alpha_p_bar", "alpha_p"))}
        out[f"{v}, initial mismatch / eps (probe point)"] = ", ".join(
            f"{k} {x:.3g}" for k, x in mis.items())
    out["probe point"] = f"bar {PROBE_BAR}, init {PROBE_INIT}"
    return out
