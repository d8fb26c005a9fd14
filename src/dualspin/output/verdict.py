"""Verdicts of the report's claims, computed from result files by :mod:`dualspin.output.claims`."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum


class Verdict(StrEnum):
    REPRODUCED = "reproduced"  # the numbers agree with the paper within the method's tolerance
    DIFFERS = "differs"  # they disagree beyond it
    NOT_REPRODUCIBLE = "not reproducible"  # the paper's data cannot produce its statement
    INCONCLUSIVE = "inconclusive"  # the data cannot decide (e.g. no resonance on a cut)


SEVERITY = (Verdict.REPRODUCED, Verdict.INCONCLUSIVE, Verdict.DIFFERS, Verdict.NOT_REPRODUCIBLE)


def worst(verdicts) -> Verdict:
    """The most severe of several verdicts (a group is only as good as its worst member)."""
    return max(verdicts, key=SEVERITY.index)


@dataclass(frozen=True)
class Outcome:
    """A claim's verdict and the numbers its sentence template is rendered with."""

    verdict: Verdict
    values: dict = field(default_factory=dict)
