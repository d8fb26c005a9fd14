"""The paper's checkable claims as data: statement, the results read, the check, the sentence.

Each :class:`Claim` quotes or paraphrases the paper (with its Eq / Fig number), names the
result files and columns it reads (:data:`dualspin.output.results.RESULTS` maps each name to
its rule and file), and computes an :class:`~dualspin.verdict.Outcome` from those numbers
with a tolerance that follows from the method (said in ``tolerance``). Its ``template``
(Jinja2, a file of ``dualspin/output/templates/claims/``) turns the outcome's values into the
report's sentence. Nothing here is a verdict, a status or a result typed in: a test feeds
every claim altered results and sees its verdict flip.

One module per topic, the claims re-exported here:

* :mod:`~dualspin.output.claims.base`: :class:`Claim`, the template loader, shared helpers;
* :mod:`~dualspin.output.claims.equations`: Eqs 7-60 (the audit) and Eq 63 (tip inertias);
* :mod:`~dualspin.output.claims.shape_map`: Figs 3-4 (the ridge, the minimum near k2 = -0.25);
* :mod:`~dualspin.output.claims.closed_form`: Figs 5-8 and Eqs 36-37;
* :mod:`~dualspin.output.claims.pointing`: the conclusions' design tool for pointing;
* :mod:`~dualspin.output.claims.design`: the design tool's minima on k1 = 0;
* :mod:`~dualspin.output.claims.maneuver`: rotor torque and beam damping (beyond the paper);
* :mod:`~dualspin.output.claims.peer`: the Basilisk cross-check (beyond the paper).

The science the checks need (where a ridge peaks, the sampling error of a peak-to-peak, the
nearest minimum) is in :mod:`dualspin.analysis`.
"""

from __future__ import annotations

from collections.abc import Mapping

from dualspin.output.claims.base import (
    STATUS_VERDICT,
    Claim,
    finite,
    grid_spacing,
    quoted_resolution,
    template,
)
from dualspin.output.claims.closed_form import (
    FIT_VARIABLES,
    FREQUENCIES,
    FREQUENCY_CLAIM,
    OVERESTIMATE_CLAIM,
    fit_claim,
)
from dualspin.output.claims.design import DESIGN_CLAIM
from dualspin.output.claims.equations import (
    EQUATION_GROUPS,
    TIP_CLAIM,
    equation_claim,
    equation_range,
    group_of,
)
from dualspin.output.claims.maneuver import MANEUVER_CLAIMS
from dualspin.output.claims.peer import peer_claim, peer_claims
from dualspin.output.claims.pointing import POINTING_CLAIM
from dualspin.output.claims.shape_map import minimum_claim, resonance_claim

__all__ = [
    "DESIGN_CLAIM", "EQUATION_GROUPS", "FIT_VARIABLES", "FREQUENCIES", "FREQUENCY_CLAIM",
    "MANEUVER_CLAIMS", "OVERESTIMATE_CLAIM", "POINTING_CLAIM", "STATUS_VERDICT", "TIP_CLAIM",
    "Claim", "claims_for", "equation_claim", "equation_range", "finite", "fit_claim",
    "grid_spacing", "group_of", "minimum_claim", "peer_claim", "peer_claims",
    "quoted_resolution", "resonance_claim", "template",
]


def claims_for(results: Mapping) -> list[Claim]:
    """The claims the given results can address, in the report's order.

    Parameters
    ----------
    results : mapping
        Loaded result files by their :data:`~dualspin.output.results.RESULTS` name, and
        ``config`` (:func:`dualspin.output.report.load_results`).

    Returns
    -------
    list of Claim
        The paper's claims; the maneuver claims when their studies ran, the design claim
        when the design result is there.
    """
    shapes = sorted(results["cut"].shape_model.unique())
    return [
        *(equation_claim(eqs, what) for eqs, what in EQUATION_GROUPS),
        TIP_CLAIM,
        minimum_claim("printed", "with the printed coefficients (as the authors computed)"),
        minimum_claim("derived", "with the derived (corrected) coefficients"),
        *(resonance_claim(s) for s in shapes),
        *(fit_claim(v) for v in FIT_VARIABLES),
        OVERESTIMATE_CLAIM,
        FREQUENCY_CLAIM,
        POINTING_CLAIM,
        *(c for c in MANEUVER_CLAIMS if all(r in results for r in c.results_read)),
        *((DESIGN_CLAIM,) if "design" in results else ()),
    ]
