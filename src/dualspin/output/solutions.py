"""One colour and one label per solution, shared by the figures and the Rerun recordings.

Okabe-Ito colours (distinguishable with the common colour-vision deficiencies).
"""

from __future__ import annotations

from typing import NamedTuple


class Solution(NamedTuple):
    label: str
    color: str  # hex #RRGGBB

    @property
    def rgb(self) -> tuple[int, int, int]:
        return tuple(int(self.color[i : i + 2], 16) for i in (1, 3, 5))


SOLUTIONS = {
    "numerical": Solution("numerical", "#000000"),
    "derived": Solution("KBM, derived", "#0072B2"),
    "printed": Solution("KBM, as printed", "#D55E00"),
    "improved": Solution("KBM, improved", "#009E73"),
    "unperturbed": Solution("unperturbed", "#808080"),
}
