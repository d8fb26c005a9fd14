"""What every claim is made of: the :class:`Claim` record, its template, shared helpers.

A claim's sentence template (Jinja2) is a file of ``dualspin/output/templates/claims/``
(:func:`template`); the helpers here are the ones several claim checks share: whether numbers
are finite, the resolution of a value the paper quotes, the spacing of a sampled axis.
"""

from __future__ import annotations

import importlib.resources
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal
from functools import cache

import numpy as np

from dualspin.verdict import Outcome, Verdict

TEMPLATES = importlib.resources.files("dualspin.output") / "templates" / "claims"

STATUS_VERDICT = {
    Verdict.CONFIRMED: Verdict.REPRODUCED,
    Verdict.DIFFERS: Verdict.DIFFERS,
    Verdict.INCOMPLETE: Verdict.DIFFERS,
    Verdict.NOT_CHECKABLE: Verdict.INCONCLUSIVE,
}


@dataclass(frozen=True)
class Claim:
    """One checkable statement of the paper."""

    key: str
    statement: str  # the paper's words (quoted or paraphrased) with the Eq / Fig number
    paper: str  # what the paper gives, short
    reads: tuple[str, ...]  # "<result name>: <column or key>", names from RESULTS
    tolerance: str  # how the tolerance of the check follows from the method
    template: str  # Jinja2 sentence over the outcome's values
    check: Callable[[Mapping], Outcome]
    case: str | None = None  # fills <case> in the RESULTS file names it reads

    @property
    def results_read(self) -> list[str]:
        """Names (keys of RESULTS) of the results the claim reads, in order, no repeats."""
        return list(dict.fromkeys(r.split(":")[0] for r in self.reads))


@cache
def template(name: str) -> str:
    """The Jinja2 source of the sentence template ``templates/claims/<name>.md.j2``."""
    return (TEMPLATES / f"{name}.md.j2").read_text(encoding="utf-8").strip()


def finite(*xs) -> bool:
    """True when every value is a finite number (None is not)."""
    return all(x is not None and math.isfinite(float(x)) for x in xs)


def quoted_resolution(value: float) -> float:
    """One unit in the last printed decimal of a value the paper quotes (-0.25 -> 0.01)."""
    return float(Decimal(1).scaleb(Decimal(str(value)).normalize().as_tuple().exponent))


def grid_spacing(x) -> float:
    """Largest spacing of a sampled axis."""
    return float(np.max(np.diff(np.unique(np.asarray(x, dtype=float)))))
