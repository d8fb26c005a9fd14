"""The KBM closed-form solution of the nondimensional equations (Eqs 22-60)."""

from dualspin.kbm.closed_form import (
    COEFFICIENT_NAMES,
    INITIAL_KEYS,
    MAX_FIRST_ORDER,
    PARAMETER_KEYS,
    REASONS,
    VARIANTS,
    KBMSolution,
    first_order_ratio,
    linear_frequencies,
    reason_text,
    solve,
)
from dualspin.kbm.validity import resonance_band, solve_case, unmodelled

__all__ = [
    "COEFFICIENT_NAMES",
    "INITIAL_KEYS",
    "PARAMETER_KEYS",
    "REASONS",
    "VARIANTS",
    "MAX_FIRST_ORDER",
    "KBMSolution",
    "first_order_ratio",
    "linear_frequencies",
    "map_rms",
    "reason_text",
    "resonance_band",
    "solve",
    "solve_case",
    "unmodelled",
]


def __getattr__(name: str):
    """``map_rms`` is imported on first use: its kernel compiles with numba, which the
    command line need not load to check its flags."""
    if name == "map_rms":
        from dualspin.kbm.kernel import map_rms

        return map_rms
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
