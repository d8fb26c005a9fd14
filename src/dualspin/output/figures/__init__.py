"""Figures 3-8 of Stabb & Schlack (1993) and the reproduction's extra figures, from tidy tables.

One module per figure (or family of figures); each reads tables produced by the analysis
layer, draws one figure in the package look of :mod:`~dualspin.output.figures.style` and
writes it as vector PDF and PNG. A figure function returns a small dict of what it drew
(for the log and the report); it computes nothing the report's claims read: design
points, trust levels and minima come from :mod:`dualspin.analysis` through result files.

* :mod:`~dualspin.output.figures.fig3`: rms of the Omega_x coefficients over (k1, k2), Eq 61.
* :mod:`~dualspin.output.figures.fig4`: the cut k1 = 0 with its local minima (k2 = -0.25, Eq 63).
* :mod:`~dualspin.output.figures.fig5_8`: Figs 5-8, a barred variable vs tau and its errors.
* :mod:`~dualspin.output.figures.validity`: where the closed form agrees with the full equations.
* :mod:`~dualspin.output.figures.epsilon`: max error vs epsilon (order of accuracy).
* :mod:`~dualspin.output.figures.pointing`: nutation angle vs tau and the peak-nutation map.
* :mod:`~dualspin.output.figures.design`: the design search over the tip shape.
* :mod:`~dualspin.output.figures.design_spec`: a robust design of a design spec.
* :mod:`~dualspin.output.figures.maneuver`: spin-up, energy sink and resonance passage.
* :mod:`~dualspin.output.figures.peer`: the Basilisk cross-check.
* :mod:`~dualspin.output.figures.claims`: the report's claims at a glance (paper against
  reproduced value, the agreement band, the verdict).

Solutions have one look in every figure and recording (:mod:`dualspin.output.solutions`):
numerical black solid, KBM derived / printed / improved in Okabe-Ito blue / vermillion /
bluish green, unperturbed grey dashed.
"""

from dualspin.errors import missing_extra

try:
    import matplotlib  # noqa: F401  (every figure module needs the plots extra)
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "plots") from None
