"""The reproduction report: every checkable claim of the paper beside the reproduced value.

:func:`load_results` reads the pipeline's result files (paths given by the caller),
:func:`evaluate` runs each claim of :mod:`dualspin.output.claims` on them, :func:`context`
gathers the numbers the prose needs, and the Jinja2 template ``templates/report.md.j2`` (one
file per section under ``templates/sections/``) renders both ``report.md`` (formulas as
``$LaTeX$``, long ones as fenced ``math`` blocks below the tables) and ``report.html``
(formulas as presentation MathML, images inlined: one self-contained page).

What a reader looks at first: a table of contents, the claims-at-a-glance figure (drawn
from ``results/claims.json``, :func:`claims_table`), verdicts as badges (symbol and word,
:mod:`dualspin.output.badges`), the errata as printed and derived equation side by side with
the differing terms marked (:func:`dualspin.audit.formulas.term_marks`), in the paper's
notation (ω̄ₓ, ᾱ′), long derived formulas folded, every figure numbered with a caption.
"""

from __future__ import annotations

import base64
import json
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from html import escape as html_escape
from pathlib import Path

import numpy as np
import pandas as pd

from dualspin.analysis.sweep import nearest_minimum
from dualspin.audit import formulas
from dualspin.errors import missing_extra
from dualspin.io import read_table
from dualspin.output import badges, glance, robust_report
from dualspin.output import claims as C
from dualspin.output.results import RESULTS
from dualspin.verdict import CLAIM_VERDICTS, Outcome, Verdict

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
        if name == "robust":  # one design.json per design spec
            out[name] = [json.loads(Path(p).read_text()) for p in paths[name]]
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


def prose(text) -> str:
    """Plain text for Markdown (a table cell too): whitespace collapsed and every character
    Markdown would read as markup escaped, so sympy text like a*b_c stays literal."""
    return formulas.markdown_escape(" ".join(str(text).split()))


def coast_windows(rows) -> list[dict]:
    """The coast windows a maneuver study measured its final nutation over, one per row.

    Parameters
    ----------
    rows : list of dict
        The rows of a maneuver study (``results/maneuver/spin_up.json``, ``resonance.json``):
        ``torque`` [N m], the end of the torque phase, where the coast starts (``until`` of a
        spin-up, ``duration`` of a passage) [s], and ``window``
        (:class:`dualspin.analysis.maneuver.CoastWindow` as a dict).

    Returns
    -------
    list of dict
        Per row that has a window: ``torque`` [N m], ``start`` and ``end`` of the window [s],
        its sample step ``dt`` [s] and ``samples``; what it was sized from: ``beats`` whole
        periods of ``slow``, ``samples_per_period`` of ``fast`` (the slowest and fastest
        frequency of ``|H_perp|^2`` at the final spin) [rad/s]. Empty when no row has a window
        (the energy-sink study fits its rates over the whole run: :func:`fit_windows`).

    Raises
    ------
    ValueError
        For a row with a window but neither ``until`` nor ``duration`` (naming its torque).
    """
    out = []
    for r in rows:
        w = r.get("window")
        if w is None:
            continue
        start = r.get("until", r.get("duration"))
        if start is None:
            raise ValueError(f"maneuver row at torque {r.get('torque')!r}: a window but "
                             "neither until nor duration (where the coast starts)")
        out.append({"torque": float(r["torque"]), "start": float(start),
                    "end": float(start) + float(w["duration"]), "dt": float(w["dt"]),
                    "samples": int(w["samples"]), "beats": int(w["beats"]),
                    "slow": float(w["slow"]), "fast": float(w["fast"]),
                    "samples_per_period": int(w["samples_per_period"])})
    return out


def fit_windows(rows) -> list[dict]:
    """The spans the energy-sink study fitted its decay or growth rates over, one per row.

    Parameters
    ----------
    rows : list of dict
        The rows of ``results/maneuver/energy_sink.json``: ``craft``, damping ratio ``zeta``,
        the averaged time constant ``time_constant_slow`` [s] and ``fit`` (the fitted span,
        :func:`dualspin.analysis.maneuver.energy_sink`).

    Returns
    -------
    list of dict
        Per row that has a span: ``craft``, ``zeta``, ``start``, ``end``, step ``dt`` [s],
        ``samples``; what it was sized from: ``beats`` whole periods of ``slow`` covering
        ``spans`` averaged time constants of ``time_constant`` [s], ``samples_per_period``
        of ``fast`` [rad/s].
    """
    return [{"craft": r["craft"], "zeta": float(r["zeta"]), "start": float(f["start"]),
             "end": float(f["end"]), "dt": float(f["dt"]), "samples": int(f["samples"]),
             "spans": float(f["spans"]), "time_constant": float(r["time_constant_slow"]),
             "beats": int(f["beats"]), "slow": float(f["slow"]), "fast": float(f["fast"]),
             "samples_per_period": int(f["samples_per_period"])}
            for r in rows if (f := r.get("fit")) is not None]


def md_table(df: pd.DataFrame, floatfmt: str = ".3g") -> str:
    cols = [str(c) for c in df.columns]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        cells = [format(v, floatfmt) if isinstance(v, float) else str(v).replace("|", "\\|")
                 for v in row]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


class _Raw:
    """What the template sets differently for Markdown and HTML: formulas (``$LaTeX$`` or
    MathML), verdict badges, figures with captions, side-by-side equations, folds. For HTML
    each is a placeholder that :meth:`restore` replaces after the Markdown conversion (so no
    Markdown rule can touch it)."""

    def __init__(self, html: bool):
        self.html = html
        self.stash: list[str] = []
        self.n_figures = 0

    def _keep(self, raw: str) -> str:
        self.stash.append(raw)
        return f"RAW{len(self.stash) - 1}END"

    def restore(self, html: str) -> str:
        # a stashed piece may hold placeholders of its own (a formula inside an equation pair)
        while re.search(r"RAW\d+END", html):
            html = re.sub(r"RAW(\d+)END", lambda m: self.stash[int(m.group(1))], html)
        return html

    # -- formulas
    def expr(self, expr, display: bool = False, marks=frozenset()) -> str:
        if self.html:
            return self._keep(formulas.mathml(expr, display, marks))
        if display:
            return f"\n{formulas.markdown_display(expr, marks)}\n"
        return f"${formulas.latex(expr, marks)}$"

    def __call__(self, text: str, display: bool = False) -> str:
        """The ``math`` filter: sympy text typeset, or as code when it is not one formula."""
        expr = formulas.parse(str(text))
        if expr is None:
            return "`" + " ".join(str(text).split()) + "`"
        return self.expr(expr, display)

    def notation(self, text) -> str:
        """The ``notation`` filter: prose with its symbol names and products in the paper's
        notation (:func:`dualspin.audit.formulas.prose`)."""
        return formulas.prose(str(text), math=self.expr)

    def title(self, text) -> str:
        """The ``title`` filter: prose for an HTML element Markdown does not convert (a fold's
        summary line): names in the paper's notation, HTML-escaped, formulas as MathML in
        HTML and as text in Markdown."""
        return formulas.prose(str(text), math=self.expr if self.html else None,
                              escape=lambda s: html_escape(s, quote=False))

    # -- verdicts, figures, equations
    def badge(self, verdict) -> str:
        """A verdict (claim or equation) as symbol and word; in HTML also coloured."""
        if not self.html:
            return badges.markdown(verdict)
        return self._keep(badges.html(verdict))

    def figure(self, src: str, caption: str) -> str:
        """A numbered figure with its caption."""
        self.n_figures += 1
        n = self.n_figures
        if not self.html:
            return f"![Figure {n}]({src})\n\n*Figure {n}. {caption}*"
        return self._keep(f'<figure id="figure-{n}"><img src="{src}" alt="Figure {n}: '
                          f'{html_escape(caption)}"><figcaption><strong>Figure {n}.</strong> '
                          f"{caption}</figcaption></figure>")

    def pair(self, check: dict) -> str:
        """A check's printed and derived equations, differing terms marked: side by side in
        HTML, one above the other in Markdown; as code when a side is no formula."""
        if not self.html:
            return formulas.markdown_pair(str(check["printed"]), str(check["derived"]))
        p, d = formulas.parse(str(check["printed"])), formulas.parse(str(check["derived"]))
        if p is None or d is None:
            return f"printed: {self(check['printed'])}; derived: {self(check['derived'])}"
        mp, md = formulas.term_marks(p, d)
        cells = "".join(f'<div class="side"><div class="side-title">{name}</div>'
                        f"{formulas.mathml(e, True, marks)}</div>"
                        for name, e, marks in (("printed", p, mp), ("derived", d, md)))
        return self._keep(f'<div class="pair">{cells}</div>')

    def fold(self, summary: str, body: str) -> str:
        """Content folded under a summary line (``<details>``, which GitHub renders too;
        Markdown inside it is converted in HTML as well)."""
        attr = ' markdown="1"' if self.html else ""
        return f"<details{attr}><summary>{summary}</summary>\n\n{body}\n\n</details>"

    @staticmethod
    def n_terms(text: str) -> int:
        """The ``n_terms`` filter: how many terms a formula is set with."""
        expr = formulas.parse(str(text))
        return 0 if expr is None else len(formulas.terms(expr))


def environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=TEMPLATES, undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, autoescape=False)
    env.filters |= {"num": num, "fix": fix, "pct": pct, "signed_pct": signed_pct,
                    "table": md_table, "cell": prose, "slug": formulas.github_slug,
                    "badge": badges.markdown, "coast_windows": coast_windows,
                    "fit_windows": fit_windows}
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
    """How many rows have each claim verdict (:data:`~dualspin.verdict.CLAIM_VERDICTS`)."""
    return {v: sum(r.outcome.verdict == v for r in rows) for v in CLAIM_VERDICTS}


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
        "anchored_min": nearest_minimum(results["minimum"], "eq63_anchored", "printed"),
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
        "glance": (Path(os.path.relpath(paths["claims_figure"], paths["rrd_root"])).as_posix()
                   if "claims_figure" in paths else None),
    }


# -- the claims table (results/claims.json) the glance figure draws ----------------------
def claims_table(rows: list[Row], peer_rows: list[Row] = ()) -> list[dict]:
    """One record per claim: key, statement, verdict and its numbers.

    Parameters
    ----------
    rows, peer_rows : list of Row
        The paper's evaluated claims and the Basilisk comparisons (:func:`evaluate`).

    Returns
    -------
    list of dict
        Per claim ``key``, ``table`` (``paper`` or ``peer``), ``statement``, ``verdict``,
        ``tolerance`` and the fields of :class:`dualspin.output.glance.Measure` (``label``,
        ``quantity``, ``paper``, ``reproduced``, ``band``), the paper's claims first.
    """
    return [{"key": r.claim.key, "table": table, "statement": r.claim.statement,
             "verdict": str(r.outcome.verdict), "tolerance": r.claim.tolerance,
             **glance.measure(r.claim.key, r.outcome).as_dict()}
            for table, rs in (("paper", rows), ("peer", peer_rows)) for r in rs]


def _evaluate_all(results: Mapping, paths: Mapping, env: jinja2.Environment):
    rows = evaluate(C.claims_for(results), results, env, paths)
    return rows, evaluate(C.peer_claims(results), results, env, paths)


def build_claims_table(paths: Mapping, config: dict) -> list[dict]:
    """``results/claims.json`` from the result files named in ``paths`` (:func:`claims_table`)."""
    results = load_results(paths, config)
    return claims_table(*_evaluate_all(results, paths, environment()))


def check_claims_table(table: list[dict] | None, rows: list[Row], peer_rows: list[Row]) -> None:
    """Raise ValueError when the claims table (the glance figure's data) is not these claims
    with these verdicts; nothing to check for ``table`` None."""
    if table is None:
        return
    have = [(t["key"], t["verdict"]) for t in table]
    want = [(r.claim.key, str(r.outcome.verdict)) for r in (*rows, *peer_rows)]
    if have != want:
        raise ValueError(f"claims table (glance figure) {have} is not the report's claims {want}")


# -- rendering ----------------------------------------------------------------------------
def _render(results: Mapping, paths: Mapping, html: bool,
            table: list[dict] | None = None) -> tuple[str, _Raw]:
    env = environment()
    raw = _Raw(html)
    env.filters |= {"math": raw, "notation": raw.notation, "title": raw.title,
                    "badge": raw.badge, "n_terms": raw.n_terms}
    env.globals |= {"figure": raw.figure, "pair": raw.pair, "fold": raw.fold, "html": html}
    rows, peer_rows = _evaluate_all(results, paths, env)
    check_claims_table(table, rows, peer_rows)
    robust = [robust_report.markdown(r, {k: f"figures/robust_{r['spec']}_{k}.png"
                                         for k in ("region", "pareto", "histogram")})
              for r in results.get("robust", ())]
    text = env.get_template("report.md.j2").render(**context(results, rows, paths),
                                                  peer_rows=peer_rows,
                                                  peer_counts=counts(peer_rows),
                                                  robust_sections=robust)
    return text, raw


def markdown_toc(text: str) -> str:
    """The ``[TOC]`` line replaced by a list of the ``##`` sections (GitHub anchors)."""
    items = [f"- [{t}](#{formulas.github_slug(t)})" for t in re.findall(r"^## (.+)$", text, re.M)]
    return text.replace("[TOC]", "**Contents**\n\n" + "\n".join(items), 1)


def render_markdown(results: Mapping, paths: Mapping, table: list[dict] | None = None) -> str:
    """``report.md``: GitHub Markdown, formulas as LaTeX, no display formula in a table."""
    return markdown_toc(_render(results, paths, html=False, table=table)[0])


def render_html(results: Mapping, paths: Mapping, base: Path,
                table: list[dict] | None = None) -> str:
    """One self-contained page: the same template, MathML formulas, images as data URIs.

    An image the report refers to that does not exist is an error, not a silent gap.
    """
    try:
        import markdown
    except ModuleNotFoundError as exc:
        raise missing_extra(exc, "report") from None

    text, raw = _render(results, paths, html=True, table=table)
    converter = markdown.Markdown(extensions=["tables", "toc", "md_in_html"],
                                  extension_configs={"toc": {"title": "Contents",
                                                             "toc_depth": "2-2"}})
    body = raw.restore(converter.convert(text))

    def inline(m):
        path = (base / m.group(1)).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"report image {m.group(1)} not found at {path}")
        return f'src="data:image/png;base64,{base64.b64encode(path.read_bytes()).decode()}"'

    body = IMAGES.sub(inline, body)
    return environment().get_template("report.html.j2").render(body=body)


def build_report(paths: Mapping, config: dict, base: Path) -> tuple[str, str]:
    """(Markdown, HTML) of the report from the result files named in ``paths``; when
    ``paths`` names the claims table (``claims``), it must hold the report's claims."""
    results = load_results(paths, config)
    table = results.get("claims")
    return (render_markdown(results, paths, table),
            render_html(results, paths, base, table))
