"""The one vocabulary of verdicts: every computed judgement of the package is a :class:`Verdict`.

Three kinds of comparison use it, each with its own subset of words:

* a printed equation against its symbolic derivation (:mod:`dualspin.audit`):
  ``confirmed``, ``differs``, ``incomplete``, ``not checkable``;
* a claim of the paper against the reproduced numbers (:mod:`dualspin.output.claims`,
  :mod:`dualspin.analysis.maneuver`, :mod:`dualspin.analysis.peer`): ``reproduced``,
  ``differs``, ``not reproducible``, ``inconclusive``;
* a finding of the closed form against the full equations (the design tool):
  ``confirmed``, ``refuted``, ``inconclusive``.

Each verdict is computed from result files with a tolerance that follows from the method;
``inconclusive`` is the word for data that cannot decide.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum


class Verdict(StrEnum):
    """A computed judgement; the value is the word written to result files and reports."""

    REPRODUCED = "reproduced"  # the numbers agree with the paper within the method's tolerance
    DIFFERS = "differs"  # they disagree beyond it (or printed - derived is nonzero)
    NOT_REPRODUCIBLE = "not reproducible"  # the paper's data cannot produce its statement
    INCONCLUSIVE = "inconclusive"  # the data cannot decide (e.g. no resonance on a cut)
    CONFIRMED = "confirmed"  # printed - derived simplifies to zero; or the full equations agree
    INCOMPLETE = "incomplete"  # the printed terms are right but terms are missing
    NOT_CHECKABLE = "not checkable"  # no derivation to compare with
    REFUTED = "refuted"  # the full equations contradict the closed form's finding


#: the equation audit's words (:mod:`dualspin.audit`)
EQUATION_VERDICTS = (Verdict.CONFIRMED, Verdict.DIFFERS, Verdict.INCOMPLETE,
                     Verdict.NOT_CHECKABLE)
#: the claims' words, least to most severe (:func:`worst`)
CLAIM_VERDICTS = (Verdict.REPRODUCED, Verdict.INCONCLUSIVE, Verdict.DIFFERS,
                  Verdict.NOT_REPRODUCIBLE)
#: the design tool's words for a closed-form finding checked by the full equations
CHECK_VERDICTS = (Verdict.CONFIRMED, Verdict.REFUTED, Verdict.INCONCLUSIVE)


def worst(verdicts) -> Verdict:
    """The most severe of several claim verdicts (a group is only as good as its worst member)."""
    return max(verdicts, key=CLAIM_VERDICTS.index)


@dataclass(frozen=True)
class Outcome:
    """A claim's verdict and the numbers its sentence template is rendered with."""

    verdict: Verdict
    values: dict = field(default_factory=dict)
