"""The reproduction report: every checkable claim of the paper beside the reproduced value.

:func:`load_results` reads the pipeline's result files (paths given by the caller),
:func:`evaluate` runs each claim of :mod:`dualspin.output.claims` on them, :func:`context`
gathers the numbers the prose needs, and the Jinja2 template ``templates/report.md.j2``
renders both ``report.md`` (formulas as ``$LaTeX$``) and ``report.html`` (formulas as
presentation MathML, images inlined: one self-contained page).
"""

from __future__ import annotations

import base64
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from dualspin.errors import missing_extra
from dualspin.io import read_table
from dualspin.output import claims as C
from dualspin.output.results import RESULTS
from dualspin.verdict import Outcome, Verdict

try:
    import jinja2
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "report") from None

TEMPLATES = jinja2.PackageLoader("dualspin.output", "templates")
IMAGES = re.compile(r'src="([^"]+\.png)"')


@dataclass(frozen=True)
class Row:
    """One evaluated claim: the claim, its outcome, the rendered sentence, (rule, file) read."""

    claim: C.Claim
    outcome: Outcome
    sentence: str
    sources: list[tuple[str, str]]


def load_results(paths: Mapping, config: dict) -> dict:
    """Every result named in both ``paths`` and :data:`~dualspin.output.results.RESULTS`,
    loaded; plus config."""
    out = {"config": config}
    for name in RESULTS:
        if name not in paths:
            continue
        if name == "peer":  # one summary per case compared with Basilisk
            out[name] = {Path(p).stem: json.loads(Path(p).read_text()) for p in paths[name]}
            continue
        path = Path(paths[name])
        out[name] = json.loads(path.read_text()) if path.suffix == ".json" else read_table(path)
    return out


# -- formatting ---------------------------------------------------------------------------
def num(x, digits: int = 3) -> str:
    """Significant digits; n/a for a missing or non-finite value."""
    if x is None or not math.isfinite(float(x)):
        return "n/a"
    return f"{float(x):.{digits}g}"


def fix(x, decimals: int = 3) -> str:
    if x is None or not math.isfinite(float(x)):
        return "n/a"
    return f"{float(x):.{decimals}f}"


def pct(x, digits: int = 2) -> str:
    if x is None or not math.isfinite(float(x)):
        return "n/a"
    return f"{100 * float(x):.{digits}g} %"


def signed_pct(x, digits: int = 3) -> str:
    if x is None or not math.isfinite(float(x)):
        return "n/a"
    return f"{100 * float(x):+.{digits}g} %"


MARKDOWN_SPECIALS = re.compile(r"([\\`*_|\[\]])")


def prose(text) -> str:
    """Plain text for Markdown (a table cell too): whitespace collapsed and every character
    Markdown would read as markup escaped, so sympy text like a*b_c stays literal."""
    return MARKDOWN_SPECIALS.sub(r"\\\1", " ".join(str(text).split()))


def md_table(df: pd.DataFrame, floatfmt: str = ".3g") -> str:
    cols = [str(c) for c in df.columns]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        cells = [format(v, floatfmt) if isinstance(v, float) else str(v).replace("|", "\\|")
                 for v in row]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


class _Math:
    """The ``math`` filter: LaTeX between ``$`` for Markdown; for HTML a placeholder that
    :meth:`restore` replaces by MathML after the Markdown conversion (so no Markdown rule
    can touch the formula)."""

    def __init__(self, html: bool):
        self.html = html
        self.stash: list[str] = []

    def __call__(self, text: str, display: bool = False) -> str:
        from dualspin.audit import formulas

        if not self.html:
            return formulas.markdown_math(str(text))
        expr = formulas.parse(str(text))
        if expr is None:
            return "`" + " ".join(str(text).split()) + "`"
        self.stash.append(formulas.mathml(expr, display))
        return f"MATH{len(self.stash) - 1}END"

    def restore(self, html: str) -> str:
        return re.sub(r"MATH(\d+)END", lambda m: self.stash[int(m.group(1))], html)


def environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=TEMPLATES, undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, autoescape=False)
    env.filters |= {"num": num, "fix": fix, "pct": pct, "signed_pct": signed_pct,
                    "table": md_table, "cell": prose}
    return env


# -- claims -------------------------------------------------------------------------------
def evaluate(claims: list[C.Claim], results: Mapping, env: jinja2.Environment,
             paths: Mapping | None = None) -> list[Row]:
    """Check every claim and render its sentence; files are named as the caller gave them
    when relative (the pipeline's layout), else by their place in
    :data:`~dualspin.output.results.RESULTS`."""
    rows = []
    for claim in claims:
        outcome = claim.check(results)
        sentence = env.from_string(claim.template).render(**outcome.values)
        sources = []
        for name in claim.results_read:
            rule, file = RESULTS[name]
            if claim.case is not None:
                file = file.replace("<case>", claim.case)
            given = (paths or {}).get(name, file)
            given = Path(file if isinstance(given, list | tuple) else given)
            sources.append((rule, str(given) if not given.is_absolute() else file))
        rows.append(Row(claim, outcome, " ".join(sentence.split()), sources))
    return rows


def counts(rows: list[Row]) -> dict[Verdict, int]:
    return {v: sum(r.outcome.verdict == v for r in rows) for v in Verdict}


# -- the numbers the prose needs -----------------------------------------------------------
def _validity(num_df: pd.DataFrame, trust: float) -> list[dict]:
    """Per solution: median error, share below ``trust``, where (in |gamma - 1|) it fails."""
    out = []
    ok = num_df["status"] == ""
    for v in ("printed", "derived", "improved", "unperturbed"):
        col = f"err_{v}"
        if col not in num_df:
            continue
        err = num_df.loc[ok, col].dropna()
        if err.empty:
            continue
        bad = num_df.loc[ok & (num_df[col] >= trust), "gamma"]
        dist = (bad - 1).abs()
        out.append({"solution": v, "median": float(err.median()), "n": int(len(err)),
                    "below": float((err < trust).mean()), "n_bad": int(len(bad)),
                    "gamma_bad": [float(bad.min()), float(bad.max())] if len(bad) else None,
                    "distance_bad": [float(dist.min()), float(dist.max())] if len(bad) else None})
    return out


def context(results: Mapping, rows: list[Row], paths: Mapping) -> dict:
    """Everything the report template renders, computed from the results."""
    by = {r.claim.key: r for r in rows}
    cfg = results["config"]
    freq = results["frequencies"].set_index("solution")
    gamma = float(freq.loc["unperturbed", "torsion"])
    precession = float(freq.loc["numerical", "precession"])
    pc = results["comparison"]
    span = float(pc.tau.max() - pc.tau.min())
    nut = pc.nutation_deg_numerical.to_numpy(float)
    dn = float(np.max(np.abs(pc.nutation_deg_derived - pc.nutation_deg_numerical)))
    fit = results["fit"].set_index(["variable", "solution"])
    drift = results["eom_audit"]["printed_eom_drift"]
    verdict = results["verdict"]
    cut = results["cut"]
    anchored = cut[(cut.shape_model == "eq63_anchored") & cut.gamma.notna()]
    tip = results["tip_inertia"]
    trust = float(results["validity"]["trust"])
    root = Path(paths["rrd_root"]).parent
    return {
        "rows": rows,
        "by": by,
        "counts": counts(rows),
        "V": Verdict,
        "figures": cfg["figures"],
        "paper_case": cfg["paper_case"],
        "checks": results["checks"],
        "not_confirmed": [c for c in results["checks"] if c["status"] != Verdict.CONFIRMED],
        "drift": drift,
        "drift_bound": float(verdict["drift_bound"]),
        "tip": tip,
        "ref_model": by["eq63"].outcome.values["ref"],
        "anchored_gamma": ([float(anchored.gamma.min()), float(anchored.gamma.max())]
                           if len(anchored) else None),
        "anchored_min": C.nearest_minimum(results["minimum"], "eq63_anchored", "printed"),
        "gamma": gamma,
        "torsion_period": 2 * math.pi / gamma,
        "precession_period": 2 * math.pi / precession,
        "span": span,
        "fit": results["fit"],
        "fit_long": results["fit_long"],
        "frequencies": results["frequencies"].drop(columns=["epsilon", "fit_window"]),
        "slopes": results["slopes"],
        "integrators": results["integrators"].drop(columns=["atol"]),
        "verdict": verdict,
        "validity": _validity(results["numerical_map"], trust),
        "trust": trust,
        "nutation": {"rigid": float(pc.nutation_deg_rigid.iloc[0]), "min": float(nut.min()),
                     "max": float(nut.max()), "dn": dn, "dn_rel": dn / float(np.ptp(nut)),
                     "rates_err": float(fit.loc[("wx_bar", "derived"), "max_err_rel_amplitude"])},
        "rrds": [str(Path(p).relative_to(root)) for p in paths["rrds"]],
    }


# -- rendering ----------------------------------------------------------------------------
def _render(results: Mapping, paths: Mapping, html: bool) -> tuple[str, _Math]:
    env = environment()
    maths = _Math(html)
    env.filters["math"] = maths
    env.filters["effect"] = lambda c: _effect(c, maths)
    rows = evaluate(C.claims_for(results), results, env, paths)
    peer_rows = evaluate(C.peer_claims(results), results, env, paths)
    text = env.get_template("report.md.j2").render(**context(results, rows, paths),
                                                  peer_rows=peer_rows,
                                                  peer_counts=counts(peer_rows))
    return text, maths


def _effect(check: dict, maths: _Math) -> str:
    """The effect cell: the prose, then each formula typeset (pipes escaped for the table)."""
    parts = [prose(check["effect"])]
    parts += [f"{prose(f['name'])} = {maths(f['expr'], display=True)}"
              for f in check.get("formulas", ())]
    return "; ".join(parts)


def render_markdown(results: Mapping, paths: Mapping) -> str:
    return _render(results, paths, html=False)[0]


def render_html(results: Mapping, paths: Mapping, base: Path) -> str:
    """One self-contained page: the same template, MathML formulas, images as data URIs.

    An image the report refers to that does not exist is an error, not a silent gap.
    """
    try:
        import markdown
    except ModuleNotFoundError as exc:
        raise missing_extra(exc, "report") from None

    text, maths = _render(results, paths, html=True)
    body = maths.restore(markdown.markdown(text, extensions=["tables", "toc"]))

    def inline(m):
        path = (base / m.group(1)).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"report image {m.group(1)} not found at {path}")
        return f'src="data:image/png;base64,{base64.b64encode(path.read_bytes()).decode()}"'

    body = IMAGES.sub(inline, body)
    return environment().get_template("report.html.j2").render(body=body)


def build_report(paths: Mapping, config: dict, base: Path) -> tuple[str, str]:
    """(Markdown, HTML) of the report from the result files named in ``paths``."""
    results = load_results(paths, config)
    return render_markdown(results, paths), render_html(results, paths, base)
