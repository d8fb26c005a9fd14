"""How a verdict is shown: a symbol and the word, readable without colour, and a colour.

Every verdict of :class:`dualspin.verdict.Verdict` has one :class:`Badge`; the equation
audit's and the design tool's words share the look of the claim verdict they amount to
(``confirmed`` looks like ``reproduced``, ``incomplete`` and ``refuted`` like ``differs``,
``not checkable`` like ``inconclusive``). The colours are Okabe-Ito, distinct for
colour-blind readers; the symbol and the word carry the verdict without them.
"""

from __future__ import annotations

from typing import NamedTuple

from dualspin.verdict import Verdict


class Badge(NamedTuple):
    """A verdict's symbol (Unicode) and colour (hex)."""

    symbol: str
    colour: str


_REPRODUCED = Badge("\u2713", "#009E73")  # check mark, bluish green
_DIFFERS = Badge("\u2717", "#D55E00")  # ballot x, vermillion
_NOT_REPRODUCIBLE = Badge("\u2298", "#CC79A7")  # circled slash, reddish purple
_INCONCLUSIVE = Badge("?", "#6E6E6E")  # grey

#: verdict -> its badge
BADGES = {
    Verdict.REPRODUCED: _REPRODUCED,
    Verdict.CONFIRMED: _REPRODUCED,
    Verdict.DIFFERS: _DIFFERS,
    Verdict.INCOMPLETE: _DIFFERS,
    Verdict.REFUTED: _DIFFERS,
    Verdict.NOT_REPRODUCIBLE: _NOT_REPRODUCIBLE,
    Verdict.INCONCLUSIVE: _INCONCLUSIVE,
    Verdict.NOT_CHECKABLE: _INCONCLUSIVE,
}


def markdown(verdict) -> str:
    """A verdict as Markdown: symbol and bold word.

    Parameters
    ----------
    verdict : Verdict or str
        A verdict or its word.

    Returns
    -------
    str

    Examples
    --------
    >>> markdown("differs")
    '✗ **differs**'
    """
    v = Verdict(verdict)
    return f"{BADGES[v].symbol} **{v}**"


def html(verdict) -> str:
    """A verdict as an HTML badge: coloured pill with symbol (hidden from screen readers)
    and word."""
    v = Verdict(verdict)
    b = BADGES[v]
    return (f'<span class="badge" style="background:{b.colour}">'
            f'<span aria-hidden="true">{b.symbol}</span> {v}</span>')
