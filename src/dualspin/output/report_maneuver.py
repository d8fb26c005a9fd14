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


FIGURES = ("energy_momentum", "spinup_torque", "nutation_envelope", "resonance")


def _closing(claims: list[dict]) -> str:
    """One paragraph of the claims' key numbers, each read from the claims."""
    by = {c["id"]: c for c in claims}
    spin, avg = by["spinup_flexible_vs_rigid"]["numbers"], by["averaged_vs_full"]["numbers"]
    sink, res = by["energy_sink"]["numbers"], by["resonance_passage"]["numbers"]
    deg = 180.0 / math.pi
    flex = ", ".join(f"{r['theta_full'] * deg:.4f} deg at {r['torque']:g} N m" for r in spin)
    err = ", ".join(f"{r['energy_error']:.2g} at {r['torque']:g} N m" for r in avg)
    taus = ", ".join(f"{r['craft']} zeta {r['zeta']:g}: {r['time_constant_slow']:.4g} s vs "
                     f"{r['time_constant_full']:.4g} s ({'grows' if r['grows_full'] else 'decays'})"
                     for r in sink)
    slow, fast = res[0], res[-1]
    return (f"**Numbers.** Final rms nutation after the spin-up, flexible: {flex}; rigid "
            f"{spin[0]['theta_rigid'] * deg:.4f} deg. Relative error of the averaged flow's "
            f"final nutation energy: {err}. Nutation-energy time constants, averaged vs full: "
            f"{taus}. Through gamma = 1 the flexible craft ends with "
            f"{slow['theta_full'] * deg:.4f} deg (T = {slow['torque']:g} N m) to "
            f"{fast['theta_full'] * deg:.4f} deg (T = {fast['torque']:g} N m) of nutation "
            f"against the rigid craft's {slow['theta_rigid'] * deg:.4f} deg, and a free torsion "
            f"of {slow['free_torsion_amplitude'] * deg:.3f} to "
            f"{fast['free_torsion_amplitude'] * deg:.3f} deg; the nutation-like share of the "
            f"modal action is {slow['nutation_share']:.3g} to {fast['nutation_share']:.3g} "
            f"(Landau-Zener {slow['landau_zener_share']:.3g} to "
            f"{fast['landau_zener_share']:.3g}).")


def render(claims: list[dict], figure_dir: str = "figures") -> str:
    """Markdown: one subsection per claim with its verdict, tolerance and numbers, the
    figures (``figure_dir`` relative to the document) and a closing paragraph of numbers."""
    lines = ["## Beyond the paper: spin-up, damping, passage through resonance", ""]
    for c in claims:
        lines += [f"### {c['id']}: **{c['verdict']}**", "", c["claim"] + ".", ""]
        detail = {k: v for k, v in c.items()
                  if k not in ("id", "claim", "verdict", "numbers")}
        lines += [", ".join(f"{k} = {_fmt(v)}" for k, v in detail.items()), ""]
        lines += _table(c["numbers"]) + [""]
    lines += [f"![{name}]({figure_dir}/fig_{name}.png)" for name in FIGURES] + [""]
    lines += [_closing(claims), ""]
    return "\n".join(lines)
