"""Where the KBM closed form describes a case, and the refusal where it does not.

The first-order solution of Eqs 22-60 is the free-rotor (T~ = 0 in Eq 10), undamped
(c_y = 0 in Eq 11) motion, expanded about the rigid spin in the small parameter eps; it is
singular at gamma = 0, 1, 1/3 (Eqs 36-60's denominators) and no perturbation solution where
its first-order terms are not small against the zeroth order
(:func:`dualspin.kbm.first_order_ratio` above :data:`dualspin.kbm.MAX_FIRST_ORDER`: the
near-resonant band around gamma = 1 and 3 gamma = 1). :func:`solve_case` refuses each of
these with a :class:`~dualspin.errors.KBMRefusal` naming the case key (``rotor_torque``,
``spacecraft.c_y``, ``spacecraft.K_y``: K_y sets gamma), unless the caller opts in
explicitly; :func:`resonance_band` computes the band of gamma it refuses.

The array-level :func:`dualspin.kbm.solve` checks none of this (it sees only barred
parameters): it masks singular and near-singular points and returns the free, undamped
solution whatever the dimensional craft.
"""

from __future__ import annotations

import numpy as np

from dualspin.errors import KBMRefusal, ParameterError, ResonanceRefusal, is_number
from dualspin.kbm.closed_form import (
    MAX_FIRST_ORDER,
    PARAMETER_KEYS,
    REASONS,
    KBMSolution,
    first_order_ratio,
    solve,
)
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial

#: the case key a singularity flag (bit of :data:`dualspin.kbm.REASONS`) is reported under
REASON_KEYS = {1: "spacecraft.K_y", 2: "spacecraft.K_y", 4: "spacecraft.K_y",
               8: "spacecraft.C", 16: "spacecraft.K_y", 32: "spacecraft.K_y", 64: "tip",
               128: "spacecraft.K_y"}
NEAR_SINGULAR = 128  # the flag of first_order_ratio > max_first_order
BAND_SPAN = 1.0  # the band is searched over around * exp(+-BAND_SPAN) (gamma / 2.7 .. 2.7 gamma)
BAND_SAMPLES = 2001  # scan points over that span (step 1e-3 in log gamma), then bisection
BAND_BISECTIONS = 40  # halvings of one scan step: the limits to 1e-3 * 2^-40 ~ 1e-15 in log gamma


def unmodelled(case: Case) -> list[tuple[str, str]]:
    """(case key, reason) of every part of ``case`` the closed form does not model.

    A rotor torque (Eq 10 with T~ != 0) and beam damping (Eq 11 with c_y != 0): the
    closed form solves the free, undamped equations.

    Parameters
    ----------
    case : Case
        The case.

    Returns
    -------
    list of tuple of str
        (case key, reason) pairs, empty when the closed form models the whole case.
    """
    out = []
    if case.rotor_torque != 0.0:
        out.append(("rotor_torque", f"is {case.rotor_torque:g} N m, but the KBM solution "
                    "assumes a free rotor (T~ = 0 in Eq 10)"))
    if case.c_y != 0.0:
        out.append(("spacecraft.c_y", f"is {case.c_y:g} N m s/rad, but the KBM solution "
                    "assumes an undamped beam (c_y = 0 in Eq 11)"))
    return out


def _ratio(case: Case, variant: str, gamma: np.ndarray) -> np.ndarray:
    """first_order_ratio of the case's barred parameters and state at the values ``gamma``
    (K_y varied), NaN where exactly singular."""
    bar = barred(case)
    params = {**{k: getattr(bar, k) for k in PARAMETER_KEYS}, "gamma": gamma}
    return first_order_ratio(solve(params, barred_initial(case), variant, None))


def resonance_band(case: Case, variant: str = "derived", around: float = 1.0,
                   max_first_order: float = MAX_FIRST_ORDER) -> tuple[float, float] | None:
    """The interval of gamma about ``around`` where the closed form of ``case`` is refused.

    gamma = sqrt(K_y_bar / Iy_bar) (Eq 14) is varied with every other barred parameter and
    the barred initial state of ``case`` fixed (i.e. K_y varied). The band is the connected
    interval containing ``around`` where :func:`dualspin.kbm.first_order_ratio` exceeds
    ``max_first_order`` or the solution is exactly singular; ``around`` = 1 (default) is the
    torsion-precession resonance, 1/3 the 3 gamma = 1 one, the case's own gamma the band it
    lies in. Found on a scan of :data:`BAND_SAMPLES` points over around * exp(+-BAND_SPAN),
    each limit then bisected to relative 1e-15 (first_order_ratio there equals
    ``max_first_order`` to that resolution in gamma; a limit at the scan's end is that end).

    Parameters
    ----------
    case : Case
        The craft and its initial state.
    variant : {"printed", "derived", "improved"}, optional
        The KBM variant.
    around : float, optional
        The γ the band is sought about (1: the torsion-precession resonance).
    max_first_order : float, optional
        The refusal threshold of :func:`~dualspin.kbm.first_order_ratio`.

    Returns
    -------
    tuple of float or None
        (gamma_lo, gamma_hi), or None when the closed form is not refused at ``around``.

    Examples
    --------
    >>> from dualspin import load_case, kbm
    >>> band = kbm.resonance_band(load_case("config/cases/paper_eq63.yaml"))
    >>> [round(g, 3) for g in band]
    [0.874, 1.134]
    """
    if not (is_number(around) and np.isfinite(around) and around > 0):
        raise ParameterError("around", f"must be a number > 0, got {around!r}")
    if not (is_number(max_first_order) and max_first_order > 0):
        raise ParameterError("max_first_order", f"must be a number > 0, got {max_first_order!r}")
    grid = around * np.exp(np.linspace(-BAND_SPAN, BAND_SPAN, BAND_SAMPLES))
    inside = ~(_ratio(case, variant, grid) <= max_first_order)  # NaN (singular) is inside
    mid = BAND_SAMPLES // 2
    if not inside[mid]:
        return None
    lo = hi = mid
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    while hi < BAND_SAMPLES - 1 and inside[hi + 1]:
        hi += 1
    # bisect [outside, inside] brackets in log gamma, both limits at once
    ends = [(lo, lo - 1), (hi, hi + 1)]
    keep = [j >= 0 and j < BAND_SAMPLES for _, j in ends]
    a = np.log([grid[i] for i, _ in ends])  # inside
    b = np.log([grid[j] if k else grid[i] for (i, j), k in zip(ends, keep, strict=True)])
    for _ in range(BAND_BISECTIONS):
        m = 0.5 * (a + b)
        inn = ~(_ratio(case, variant, np.exp(m)) <= max_first_order)
        a, b = np.where(inn, m, a), np.where(inn, b, m)
    return float(np.exp(a[0])), float(np.exp(a[1]))


def _band_text(band, max_first_order) -> str:
    if band is None or not band[1] > band[0]:
        return ""
    return (f"; the first-order terms are not small (first_order_ratio > {max_first_order:g}) "
            f"for {band[0]:.4g} < gamma < {band[1]:.4g}")


def solve_case(case: Case, variant: str = "derived",
               max_first_order: float | None = MAX_FIRST_ORDER, *,
               allow_near_resonance: bool = False, allow_unmodelled: bool = False
               ) -> KBMSolution:
    """The KBM solution of one dimensional case (scalar shape), or a refusal.

    Refuses (raises :class:`~dualspin.errors.KBMRefusal`, a ParameterError naming the case
    key) a case the closed form does not describe:

    * a rotor torque (``rotor_torque``) or beam damping (``spacecraft.c_y``): the closed
      form is the free, undamped solution. ``allow_unmodelled=True`` returns that solution
      anyway (of the case with T~ = 0, c_y = 0; the caller knows it is not the case's).
    * a singular point (``spacecraft.K_y`` for gamma = 0, 1, 1/3 and the improved variant's
      unstable linearisation, ``spacecraft.C`` for C = 0, ``tip`` for 1 - eps Iy <= 0):
      a :class:`~dualspin.errors.ResonanceRefusal` (also a SingularParameterError), with no
      opt-in;
    * a near-singular point (``spacecraft.K_y``): :func:`dualspin.kbm.first_order_ratio`
      above ``max_first_order`` (default :data:`dualspin.kbm.MAX_FIRST_ORDER`), with the
      band of gamma where that holds (:func:`resonance_band` about the case's gamma) in the
      message and in ``band``. ``allow_near_resonance=True`` (or ``max_first_order=None``)
      evaluates it anyway.

    ``opt_in`` of the error names the keyword that would evaluate it (None: nothing does).

    Parameters
    ----------
    case : Case
        The case (:func:`~dualspin.load_case`).
    variant : {"printed", "derived", "improved"}, optional
        As in :func:`dualspin.kbm.solve`.
    max_first_order : float or None, optional
        The largest :func:`~dualspin.kbm.first_order_ratio` accepted.
    allow_near_resonance : bool, optional
        Evaluate a near-singular case anyway.
    allow_unmodelled : bool, optional
        Return the free, undamped solution of a case with rotor torque or beam damping.

    Returns
    -------
    KBMSolution
        Of parameter shape ``()``; its constants and coefficients are barred (Eq 14).

    Raises
    ------
    KBMRefusal
        Naming the case key, for what the closed form does not model.
    ResonanceRefusal
        Naming the case key, for a singular or near-singular case (with the band of γ).

    Examples
    --------
    >>> import numpy as np
    >>> from dualspin import load_case, kbm
    >>> sol = kbm.solve_case(load_case("config/cases/paper_eq63.yaml"), "derived")
    >>> rates = sol.constants["nu_precession"], sol.constants["nu_torsion"]  # Eqs 32-33
    >>> [round(float(r), 4) for r in rates]
    [1.0254, 0.2966]
    >>> series = sol.evaluate(np.linspace(0.0, 200.0, 401))  # Eqs 27-30 on tau <= 200
    >>> series["wx_bar"].shape
    (401,)
    >>> kbm.solve_case(load_case("config/cases/spinup_paper.yaml"))
    Traceback (most recent call last):
    ...
    dualspin.errors.KBMRefusal: rotor_torque: is 5 N m, but the KBM solution assumes ...
    """
    if not allow_unmodelled:
        for key, reason in unmodelled(case):
            raise KBMRefusal(key, reason, opt_in="allow_unmodelled")
    limit = None if allow_near_resonance else max_first_order
    sol = solve(barred(case), barred_initial(case), variant, limit)
    if not bool(sol.mask):
        return sol
    flags = int(sol.flags[()])
    gamma = float(barred(case).gamma)
    bits = [b for b in REASONS if flags & b]
    near = bits == [NEAR_SINGULAR]
    band = resonance_band(case, variant, gamma, limit if limit is not None else
                          MAX_FIRST_ORDER)
    text = (f"KBM solution ({variant}) of case {case.name!r} is singular: {sol.reason[()]} "
            f"(gamma = {gamma:.12g})")
    if REASON_KEYS[bits[0]] == "spacecraft.K_y":
        text += "; K_y sets gamma"
    text += _band_text(band, limit if limit is not None else MAX_FIRST_ORDER)
    raise ResonanceRefusal(REASON_KEYS[bits[0]], text,
                           opt_in="allow_near_resonance" if near else None, band=band)
