"""The maneuver claims on their own: ``results/maneuver/claims.json`` and ``claims.md``.

The same claims the report evaluates (:data:`dualspin.output.claims.MANEUVER_CLAIMS`, whose
verdicts :mod:`dualspin.analysis.maneuver` computes), evaluated by the report's own
:func:`dualspin.output.report.evaluate` and sentence templates, so the rule
``maneuver_claims`` and the report cannot disagree: one claims path.
"""

from __future__ import annotations

from collections.abc import Mapping

from dualspin.output import report
from dualspin.output.claims import MANEUVER_CLAIMS

FIGURES = ("energy_momentum", "spinup_torque", "nutation_envelope", "resonance")


def evaluate(results: Mapping) -> list[report.Row]:
    """The maneuver claims evaluated on the studies' rows.

    Parameters
    ----------
    results : mapping
        ``maneuver_spin_up``, ``maneuver_energy_sink`` and ``maneuver_resonance``: the rows of
        the three studies (their JSON result files).

    Returns
    -------
    list of Row
        One evaluated claim per maneuver claim whose studies are in ``results``.
    """
    claims = [c for c in MANEUVER_CLAIMS if all(r in results for r in c.results_read)]
    return report.evaluate(claims, results, report.environment())


def records(rows: list[report.Row]) -> list[dict]:
    """``claims.json``: per claim its key (``id``), statement, verdict, tolerance, sentence,
    the verdict's numbers and the study rows it was computed from (``numbers``)."""
    out = []
    for r in rows:
        values = {k: v for k, v in r.outcome.values.items() if k not in ("rows", "deg")}
        out.append({"id": r.claim.key, "claim": r.claim.statement,
                    "verdict": str(r.outcome.verdict), "tolerance": r.claim.tolerance,
                    "sentence": r.sentence, **values, "numbers": r.outcome.values["rows"]})
    return out


def render(rows: list[report.Row], figure_dir: str = "figures") -> str:
    """``claims.md``: one subsection per claim (badge, statement, sentence, tolerance) and
    the maneuver figures, ``figure_dir`` relative to the document."""
    return report.environment().get_template("maneuver_claims.md.j2").render(
        rows=rows, figures=FIGURES, figure_dir=figure_dir)
