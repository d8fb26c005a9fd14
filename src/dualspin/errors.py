"""Typed errors: every bad input names the parameter and the reason; the type checks they
rest on."""


def is_number(value) -> bool:
    """An int or float but not a bool (bool is an int subclass; `true` in a case is not 1)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def is_integer(value) -> bool:
    """An int, not a bool."""
    return isinstance(value, int) and not isinstance(value, bool)


class DualspinError(Exception):
    """Base class of all errors raised on purpose by dualspin."""


class ParameterError(DualspinError, ValueError):
    """A case or option value is missing, mistyped or out of range.

    ``key`` is the dotted path of the offending parameter (``tip.inertia[1]``).
    """

    def __init__(self, key: str, reason: str):
        self.key = key
        self.reason = reason
        super().__init__(f"{key}: {reason}")


class SingularParameterError(DualspinError, ValueError):
    """The KBM solution is singular (a resonance or a zero denominator) at this case."""


class MissingExtraError(DualspinError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it."""


def missing_extra(exc: ModuleNotFoundError, extra: str) -> MissingExtraError:
    """The one-line error for ``raise missing_extra(exc, "plots") from None``."""
    return MissingExtraError(f"{exc.name} is not installed; it comes with the {extra!r} extra: "
                             f"pip install 'dualspin[{extra}]'")


class ValidationFailed(DualspinError):
    """A numerical check (convergence, invariant drift, agreement) failed its bound."""


class KBMRefusal(ParameterError):
    """The KBM closed form does not describe this case; ``key`` names the case key.

    ``opt_in`` is the keyword of :func:`dualspin.kbm.solve_case` that evaluates it anyway
    (knowing what it then means), or None when nothing does (an exact singularity).
    """

    def __init__(self, key: str, reason: str, opt_in: str | None = None):
        self.opt_in = opt_in
        super().__init__(key, reason)


class ResonanceRefusal(KBMRefusal, SingularParameterError):
    """The closed form is singular or near-singular at this case (a resonance, a zero
    denominator, first-order terms not small). ``band``: the interval (gamma_lo, gamma_hi)
    of gamma around the case's gamma where it is refused, or None."""

    def __init__(self, key: str, reason: str, opt_in: str | None = None,
                 band: tuple[float, float] | None = None):
        self.band = band
        super().__init__(key, reason, opt_in)
