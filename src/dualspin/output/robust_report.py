"""The report's section on a robust design: the design spec's answer, read from design.json.

:func:`markdown` renders what :func:`dualspin.output.commands.robust_finish` wrote: the
feasible count (with and without tolerances), the best robust design beside the nominal
optimum, the binding requirement of an infeasible spec, and per confirmed design the
requirement quantiles of the closed form and of the full equations with their verdicts and
the window they were measured over. It computes nothing.
"""

from __future__ import annotations

import math

UNITS = {"pointing": "deg", "rms_wx": "", "resonance_margin": "", "decay_time": "s",
         "tip_mass": "kg"}
NAMES = {"pointing": "pointing error (peak)", "rms_wx": "perturbation measure (RMS Ω̄ₓ)",
         "resonance_margin": "resonance margin (least of |γ − 1|, |3γ − 1|)".replace("|", "\\|"),
         "decay_time": "nutation decay time", "tip_mass": "tip mass"}
VARIABLES = {"spacecraft.K_y": "K_y [N m/rad]", "spacecraft.c_y": "c_y [N m s/rad]",
             "spacecraft.zeta": "ζ", "tip.shape.k1": "k₁", "tip.shape.k2": "k₂",
             "tip.shape.mass": "tip mass [kg]", "tip.shape.density": "tip density [kg/m³]"}


def _num(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.4g}"


def _design(row: dict) -> str:
    return ", ".join(f"{VARIABLES.get(k, k)} = {_num(v)}" for k, v in row["variables"].items())


def _limit(result: dict, name: str) -> str:
    req = result["requirements"].get(name)
    if req is None:
        return "objective"
    sense = "≤" if req["sense"] == "max" else "≥"
    return f"{sense} {_num(req['limit'])} {req['unit']}".rstrip()


def markdown(result: dict, figures: dict[str, str] | None = None) -> str:
    """The robust-design section of one spec as Markdown.

    Parameters
    ----------
    result : dict
        design.json of the spec (:func:`dualspin.output.commands.robust_finish`).
    figures : dict of str, optional
        Figure name (``region``, ``pareto``, ``histogram``) -> path to link, relative to
        where the section is shown.

    Returns
    -------
    str
        The section, starting with a level-3 heading naming the spec.
    """
    st = result["statistics"]
    p, c = st["confidence"], st["statement_confidence"]
    out = [f"### Robust design: `{result['spec']}`", ""]
    names = ", ".join(VARIABLES.get(v, v) for v in result["variables"])
    out.append(
        f"{result['candidates']} candidates over {names}, "
        f"each evaluated on {st['samples']} tolerance samples with the `{result['variant']}` "
        f"closed form and the damped linearisation. A candidate is feasible when every requirement "
        f"holds at the {p:g} quantile, stated with confidence {c:g} (order statistic "
        f"{st['ranks']['upper']} of {st['samples']}, distribution-free). "
        f"**{result['feasible']} feasible** under the tolerances, "
        f"{result['feasible_nominal']} without them.")
    out.append("")
    if result["best"] is None:
        b = result["no_feasible_design"]
        out.append(f"**No feasible design.** Binding requirement: **{b['requirement']}** "
                   f"({b['rule']}; failed by {b['counts'][b['requirement']]['failed_by']} "
                   "candidates).")
        return "\n".join(out) + "\n"
    out.append(f"- Best robust design: {_design(result['best'])}")
    nb = result.get("nominal_best")
    if nb is not None:
        held = "holds" if nb.get("robust_feasible") else "**fails**"
        same = " (the same design)" if not result["robust_differs_from_nominal"] else ""
        out.append(f"- Nominal optimum (no tolerances): {_design(nb)}{same}; under the "
                   f"tolerances it {held}.")
    if result.get("knee"):
        out.append(f"- Pareto front of {' and '.join(result['objective'])}: "
                   f"{len(result['pareto'])} designs, knee {_design(result['knee'])}")
    out.append("")
    for label, conf in result.get("confirmation", {}).items():
        w = conf["window"]
        word = conf["verdict"]
        extra = (f" — {conf['requirement']} missed by {_num(conf['by'])}"
                 if word == "refuted" else
                 f" — {conf['requirement']} undecided" if word == "inconclusive" else "")
        out.append(f"**{label}** ({_design(conf)}): full equations on {conf['samples']} "
                   f"independent samples: **{word}**{extra}. Window τ ≤ "
                   f"{_num(w['tau_end_min'])}–{_num(w['tau_end_max'])} (whole beat periods), "
                   f"step ≤ {_num(w['dtau_max'])} ({w['samples_per_fastest_period']} per "
                   "fastest period).")
        out.append("")
        out.append(f"| requirement | limit | closed form q{p:g} | full equations q{p:g} "
                   f"| bound (conf. {c:g}) | verdict |")
        out.append("|---|---|---|---|---|---|")
        for name, q in conf["full_equations"].items():
            cf = (conf.get("closed_form") or {}).get(name, {})
            v = conf["requirements"].get(name, {}).get("verdict", "—")
            unit = UNITS.get(name, "")
            out.append(f"| {NAMES.get(name, name)} | {_limit(result, name)} | "
                       f"{_num(cf.get('quantile'))} {unit} | {_num(q['quantile'])} {unit} | "
                       f"{_num(q['confident'])} {unit} | {v} |")
        out.append("")
    for name, path in (figures or {}).items():
        out.append(f"![{result['spec']}: {name}]({path})")
    return "\n".join(out).rstrip() + "\n"
