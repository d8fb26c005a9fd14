"""The paper's printed equations as sympy, their re-derivation from the Lagrangian and the KBM
ansatz, and the equation-by-equation verdicts (errata). Needs the ``audit`` extra (sympy)."""

from dualspin.errors import missing_extra

try:
    import sympy  # noqa: F401  (every module of the package builds on it)
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "audit") from None
