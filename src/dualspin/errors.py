"""Typed errors: every bad input names the parameter and the reason; the type checks they
rest on, and the bounded quoting of a bad value in a message."""

import contextlib
import reprlib
import signal
import sys

QUOTE_CHARS = 60  # the most of a value an error message quotes

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxdict, _REPR.maxlist, _REPR.maxtuple = 2, 3, 4, 4
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = QUOTE_CHARS


def quote(value) -> str:
    """``repr(value)`` cut to at most :data:`QUOTE_CHARS` characters (plus an ellipsis), in
    time and memory bounded whatever the value holds (a 2 MB string, aliased lists nested
    a thousand levels deep)."""
    text = _REPR.repr(value)
    return text if len(text) <= QUOTE_CHARS else text[: QUOTE_CHARS - 3] + "..."


class OutOfRange(str):
    """A YAML number literal outside the floating-point range (``1e999``, a 400-digit
    integer), kept as its text so that the check of the key it sits under can name that
    key; never a number."""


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


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's KeyboardInterrupt so that the same cleanup runs."""


EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM


RECEIVED: list[int] = []  # the signals :func:`install_interrupt_handlers` turned into errors


def interrupted_code(exc: BaseException) -> int:
    """The exit status of a run stopped by ``exc`` (or by the signal received, when the
    interrupt surfaced as another error, e.g. an ImportError of a C extension it cut):
    143 for SIGTERM, else 130."""
    terminated = isinstance(exc, Terminated) or signal.SIGTERM in RECEIVED
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


def _on_signal(signum, frame):
    for sig in (signal.SIGINT, signal.SIGTERM):  # the cleanup that follows runs undisturbed
        signal.signal(sig, signal.SIG_IGN)
    RECEIVED.append(signum)
    raise Terminated if signum == signal.SIGTERM else KeyboardInterrupt


def raise_if_interrupted() -> None:
    """Raise the interrupt again if :func:`install_interrupt_handlers` turned a signal into
    an error that did not stop the run (a library that catches every exception swallowed it):
    called before outputs are committed, so an interrupted run writes nothing.

    Raises
    ------
    KeyboardInterrupt
        :class:`Terminated` after SIGTERM, KeyboardInterrupt after SIGINT.
    """
    if RECEIVED:
        raise Terminated if signal.SIGTERM in RECEIVED else KeyboardInterrupt


def consume_interrupt() -> None:
    """Forget the signals received: the caller waited for one as the planned end of a step
    (serving a recording until Ctrl-C), so the run goes on and commits its outputs."""
    RECEIVED.clear()


def _unraisable(info) -> None:
    """The interpreter's hook for exceptions it cannot raise (in a weakref callback, e.g.
    during an import): the interrupt of :func:`_on_signal` dropped there is not printed with
    a traceback; :func:`raise_if_interrupted` raises it again before outputs are committed."""
    if not (RECEIVED and isinstance(info.exc_value, KeyboardInterrupt)):
        sys.__unraisablehook__(info)


def install_interrupt_handlers() -> dict:
    """SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated`, once: a second
    signal while the first one's cleanup runs is ignored. An interrupt the interpreter had
    to drop is raised again by :func:`raise_if_interrupted`. Returns the previous handlers
    (nothing is installed outside the main thread)."""
    previous = {}
    RECEIVED.clear()
    sys.unraisablehook = _unraisable
    with contextlib.suppress(ValueError):  # not the main thread
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:  # a shell's background job
                previous[sig] = signal.signal(sig, _on_signal)
    return previous


@contextlib.contextmanager
def interruptible():
    """:func:`install_interrupt_handlers` for the block; the previous handlers after it."""
    previous = install_interrupt_handlers()
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
