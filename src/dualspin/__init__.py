"""dualspin: dual-spin satellite with a torsional tip-mass appendage (Stabb & Schlack 1993)."""

from dualspin.errors import DualspinError, ParameterError, SingularParameterError
from dualspin.model.integrate import simulate
from dualspin.model.parameters import Case, load_case

__all__ = [
    "Case",
    "DualspinError",
    "ParameterError",
    "SingularParameterError",
    "load_case",
    "simulate",
]
__version__ = "0.1.0"
