"""The claims at a glance: per claim the number compared, the paper's and the reproduced one.

:func:`measure` reads a claim's computed :class:`~dualspin.verdict.Outcome` (the
numbers its check used, nothing recomputed) and states them as one :class:`Measure`: the
quantity, the paper's value, the reproduced value and the band of reproduced values the check
counts as agreement (open ends as None). The report writes one such row per claim to
``results/claims.json`` (:func:`dualspin.output.report.claims_table`), which the glance figure
(:func:`dualspin.output.figures.claims.fig_claims`) draws.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from dualspin.audit import formulas
from dualspin.model.shapes import EQ63_RTOL
from dualspin.verdict import Outcome


@dataclass(frozen=True)
class Measure:
    """A claim as numbers. ``band`` is [low, high] of the reproduced value that agrees
    (None: open; ``band`` None: the check has no numeric band, see its tolerance)."""

    label: str  # short name of the row, with the Eq / Fig number
    quantity: str  # what the numbers are, with unit
    paper: float | None
    reproduced: float | None
    band: tuple[float | None, float | None] | None

    def as_dict(self) -> dict:
        d = asdict(self)
        d["band"] = list(self.band) if self.band is not None else None
        return d


def _get(d, *path):
    for p in path:
        if d is None:
            return None
        d = d.get(p) if isinstance(d, dict) else None
    return d


FIT_SYMBOLS = {"fit_wx_bar": "omega_x_bar", "fit_wy_bar": "omega_y_bar",
               "fit_alpha_bar": "alpha_bar"}


def _symbol(name: str) -> str:
    """A symbol of the paper as matplotlib mathtext (the notation of formulas.latex)."""
    return f"${formulas.latex(formulas.parse(name))}$"


def _float(x) -> float | None:
    return None if x is None else float(x)


def _equations(key: str, v: dict) -> Measure:
    return Measure(f"Eqs {key.removeprefix('eqs_')}", "equations confirmed (of those checked)",
                   _float(v["n"]), _float(v["n_confirmed"]), (_float(v["n"]), _float(v["n"])))


def _eq63(key: str, v: dict) -> Measure:
    paper = float(v["paper"]["inertia"][0])
    band = (paper * (1 - EQ63_RTOL), paper * (1 + EQ63_RTOL))
    return Measure("Eq 63", f"tip inertia Ix (kg m², {v['ref']['model']})", paper,
                   float(v["ref"]["inertia"][0]), band)


def _fig4(key: str, v: dict) -> Measure:
    target, tol = float(v["target"]), float(v["tol"])
    return Measure(f"Fig 4 minimum, {v['variant']}", "k2 of the nearest local minimum", target,
                   _float(_get(v, "m", "k2")), (target - tol, target + tol))


def _fig3(key: str, v: dict) -> Measure:
    return Measure(f"Fig 3 ridge, {v['shape']}", "γ at the largest rms", 1.0,
                   _float(_get(v, "peak", "gamma")), None)


def _fit(key: str, v: dict) -> Measure:
    figure = {"fit_wx_bar": "Fig 5", "fit_wy_bar": "Fig 6", "fit_alpha_bar": "Fig 8"}[key]
    figure += f" ({_symbol(FIT_SYMBOLS[key])})"
    return Measure(figure, "max error / amplitude, printed KBM", 0.0, _float(v["err"]),
                   (0.0, float(v["limit"])))


def _fig7(key: str, v: dict) -> Measure:
    return Measure(f"Fig 7 ({_symbol('omega_z_bar')})",
                   "peak-to-peak excess of KBM over numerical", None, _float(v["excess"]),
                   (float(v["tol"]), None))


def _frequencies(key: str, v: dict) -> Measure:
    worst = max(v["rows"], key=lambda r: r["err"] / r["tol"] if r["tol"] else float("inf"))
    return Measure(f"Eqs 36-37 ({_symbol(worst['symbol'])})", "frequency error, Eq vs fitted",
                   0.0, float(worst["err"]), (0.0, float(worst["tol"])))


def _pointing(key: str, v: dict) -> Measure:
    return Measure("Pointing minimum", "closed-form error at the least nutation", None,
                   _float(_get(v, "near", "err")), (0.0, float(v["trust"])))


def _design(key: str, v: dict) -> Measure:
    n = len(v["rows"])
    return Measure("Design minima, k1 = 0", "minima confirmed by the full equations", None,
                   float(len(v["design_points"])), (1.0, float(max(n, 1))))


def _peer(key: str, v: dict) -> Measure:
    return Measure(f"Basilisk, {v['case']}", "max |Δω| (rad/s)", 0.0,
                   _float(v["max_rate_diff"]), (0.0, _float(v["target"])))


MANEUVER_NUMBERS = {  # claim key -> (label, quantity, verdict value compared to its tolerance)
    "spinup_flexible_vs_rigid": ("Spin-up, flexible vs rigid", "relative nutation difference",
                                 "max_relative_difference"),
    "averaged_vs_full": ("Spin-up, averaged vs full", "energy error, smallest torque",
                         "energy_error_at_smallest_torque"),
    "energy_sink": ("Energy sink", "time-constant error", "max_time_constant_error"),
    "resonance_passage": ("Passage through γ = 1", "share difference to Landau-Zener",
                          "max_share_difference"),
}


def _maneuver(key: str, v: dict) -> Measure:
    label, quantity, name = MANEUVER_NUMBERS[key]
    return Measure(label, quantity, 0.0, _float(v.get(name)), (0.0, _float(v.get("tolerance"))))


MEASURES = (  # (claim key prefix, measure): the first prefix that matches
    ("eqs_36_37", _frequencies), ("eqs_", _equations), ("eq63", _eq63), ("fig4_", _fig4),
    ("fig3_", _fig3), ("fit_", _fit), ("fig7", _fig7), ("pointing", _pointing),
    ("design", _design), ("peer_", _peer), *((k, _maneuver) for k in MANEUVER_NUMBERS),
)


def measure(key: str, outcome: Outcome) -> Measure:
    """The claim ``key``'s numbers from its outcome (KeyError for a claim without a measure:
    a new claim needs one here)."""
    for prefix, fn in MEASURES:
        if key.startswith(prefix):
            return fn(key, outcome.values)
    raise KeyError(f"claim {key!r} has no measure in dualspin.output.glance.MEASURES")
