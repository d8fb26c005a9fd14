"""dualspin: dual-spin satellite with a torsional tip-mass appendage (Stabb & Schlack 1993)."""

from dualspin.errors import DualspinError, ParameterError, SingularParameterError

_LAZY = {  # imported on first use, so `dualspin --help` or a bad flag does not load scipy
    "simulate": "dualspin.model.integrate",
    "Case": "dualspin.model.parameters",
    "load_case": "dualspin.model.parameters",
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dualspin' has no attribute {name!r}")


__all__ = [
    "Case",
    "DualspinError",
    "ParameterError",
    "SingularParameterError",
    "load_case",
    "simulate",
]
__version__ = "0.1.0"
