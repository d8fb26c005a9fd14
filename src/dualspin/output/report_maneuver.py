"""The maneuver section of the report: the claims of :func:`dualspin.analysis.maneuver.claims`
as Markdown, every number read from the claims file."""

from __future__ import annotations

import math


def _fmt(v) -> str:
    if isinstance(v, bool) or not isinstance(v, float):
        return str(v)
    return f"{v:.4g}" if math.isfinite(v) else "n/a"


def _table(rows: list[dict]) -> list[str]:
    keys = list(rows[0])
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    out += ["| " + " | ".join(_fmt(r[k]) for k in keys) + " |" for r in rows]
    return out


def render(claims: list[dict]) -> str:
    """Markdown: one subsection per claim with its verdict, tolerance and numbers."""
    lines = ["## Beyond the paper: spin-up, damping, passage through resonance", ""]
    for c in claims:
        lines += [f"### {c['id']}: **{c['verdict']}**", "", c["claim"] + ".", ""]
        detail = {k: v for k, v in c.items()
                  if k not in ("id", "claim", "verdict", "numbers")}
        lines += [", ".join(f"{k} = {_fmt(v)}" for k, v in detail.items()), ""]
        lines += _table(c["numbers"]) + [""]
    return "\n".join(lines)
