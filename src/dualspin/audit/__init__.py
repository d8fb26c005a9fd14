"""The paper's printed equations as sympy, their re-derivation from the Lagrangian and the KBM
ansatz, and the equation-by-equation verdicts (errata). Needs the ``audit`` extra (sympy)."""
