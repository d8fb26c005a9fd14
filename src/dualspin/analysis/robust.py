"""Robust design: design variables, requirements and tolerances, searched with the closed form
and confirmed with the full equations.

A design spec (:func:`load_spec`, schema ``dualspin/schemas/design.schema.yaml``) names a base
craft, the design variables with their bounds (the candidates are the full grid over them),
the requirements, the tolerances (N samples per candidate from a seeded stream) and the
objective. For every candidate x tolerance sample the requirements are measured on the KBM
closed form (``improved`` variant by default, see :data:`DEFAULT_VARIANT`) and the damped
linearisation of :mod:`dualspin.analysis.slowflow`, all vectorised:

``pointing``
    peak cone-angle error of a boresight b, angle(b, H) - angle(b, z), over ALL time: the
    closed form is a function of its two phases (xi, psi) only, so its peak over all time is
    its maximum over the phase torus (reached when the phase rates are incommensurate,
    bounded by it otherwise). Screened by the amplitude bound of
    :func:`dualspin.kbm.screen.screen`; where that does not meet the limit, the torus peak
    plus its resolution (:func:`dualspin.analysis.envelope.torus_peak`). Either value is an
    upper bound of the peak.
``rms_wx``
    the paper's measure, RMS of the Omega_x coefficients of Eq 38.
``resonance_margin``
    min(``|gamma - 1|``, ``|3 gamma - 1|``), gamma of Eq 14.
``decay_time``
    the nutation angle's time constant -1 / Re(lambda) of the nutation mode of the damped
    linearised motion (:func:`decay_time`; the averaged flow's 2 / (c_y q) is its first
    order in c_y); inf for a growing or undamped nutation.
``tip_mass``
    the tip's mass.

A sample is *masked* when the tip or hub is not realisable (triangle inequalities, Iy < A,
``|k|`` < 1) or the closed form is singular or near-singular there; a masked sample fails every
requirement. A candidate is *feasible* when each requirement holds at the confidence level p:
the order statistic that bounds the p-quantile with confidence c (:func:`order_statistics`,
distribution-free) meets the limit. That needs N >= ln(1 - c) / ln(p) samples
(:func:`min_samples`); fewer are refused.

The chosen designs (best robust; the Pareto knee for two objectives) are then re-evaluated by
the full equations (:func:`confirm_samples`, the batched integrator with the damping of each
sample) over at least 1000 tolerance samples of an independent stream; :func:`verdict` judges
each requirement from the two-sided order-statistic interval of the p-quantile.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from dualspin import kbm
from dualspin.analysis import envelope
from dualspin.errors import DualspinError, ParameterError
from dualspin.kbm.screen import screen
from dualspin.model import eom
from dualspin.model.parameters import Case, load_case
from dualspin.model.shapes import tip_inertia
from dualspin.schema import load_schema, validate
from dualspin.verdict import Verdict

log = logging.getLogger(__name__)

#: the closed form of the search. ``improved`` has the exact linearised phase rates: over
#: tau <= 2000 on the validated cases it stays within 1.1 % of the full equations, where the
#: first-order rates of ``derived`` drift by 5 % by tau = 60 (results/validation/fit_metrics)
DEFAULT_VARIANT = "improved"
VARIABLES = ("spacecraft.K_y", "spacecraft.c_y", "spacecraft.zeta", "tip.shape.k1",
             "tip.shape.k2", "tip.shape.mass", "tip.shape.density")
#: requirement -> (sense, limit key, unit): "max" holds when the value is <= the limit
REQUIREMENTS = {
    "pointing": ("max", "max_deg", "deg"),
    "rms_wx": ("max", "max", ""),
    "resonance_margin": ("min", "min", ""),
    "decay_time": ("max", "max_s", "s"),
    "tip_mass": ("max", "max_kg", "kg"),
}
REALISABLE = "realisable"  # the implicit requirement: tip, hub and closed form valid
DEFAULT_CONFIDENCE_STATEMENT = 0.95
MIN_CONFIRM = 1000
MAX_CANDIDATES = 200_000
MAX_POINTS = 20_000_000  # candidates x samples of one search
SAMPLES_PER_PERIOD = 16  # full-equation samples per period of the fastest harmonic
DECAY_SAMPLES = 401  # full-equation samples of a decay-time fit
DECAY_WINDOW_S = 600.0  # decay window [s] without a decay requirement (decay an objective)
STATISTICS = ("quantile", "confident", "optimistic", "worst")  # see :func:`quantiles`
SEARCH, CONFIRM = 0, 1  # the two independent sample streams spawned from the seed


# -- the spec ------------------------------------------------------------------------------
@dataclass(frozen=True)
class DesignSpec:
    """A validated design spec (see the module docstring and the schema)."""

    name: str
    path: Path
    base: Case
    base_path: Path
    method: str
    variant: str
    axes: dict  # variable -> (n,) grid values
    requirements: dict  # name -> limit (only the limited ones)
    pointing: dict  # boresight (unit 3-vector), initial_nutation_deg | None, beats, min_tau
    hub: bool  # require the hub's triangle inequalities too
    tolerances: dict  # name -> (kind, value, distribution)
    confidence: float
    statement_confidence: float
    samples: int
    confirm_samples: int
    seed: int
    objective: tuple[str, ...]
    search: dict
    raw: dict = field(repr=False, default_factory=dict)

    @property
    def measured(self) -> tuple[str, ...]:
        """Every requirement measured: the limited ones and the objectives."""
        return tuple(r for r in REQUIREMENTS if r in self.requirements or r in self.objective)

    @property
    def n_candidates(self) -> int:
        return math.prod(len(a) for a in self.axes.values())


def min_samples(p: float, c: float) -> int:
    """Least N for which an order statistic bounds the p-quantile from above with confidence
    c: the sample maximum does with confidence 1 - p^N, so N >= ln(1 - c) / ln(p)."""
    return math.ceil(math.log1p(-c) / math.log(p) - 1e-12)


def _axis(name: str, v: dict) -> np.ndarray:
    key = f"variables.{name}"
    lo, hi = float(v["min"]), float(v["max"])
    if not lo < hi:
        raise ParameterError(f"{key}.max", f"must be > min = {lo:g}, got {hi:g}")
    if "n" in v and "step" in v:
        raise ParameterError(f"{key}.step", "give n or step, not both")
    scale = v.get("scale", "linear")
    if scale == "log":
        if lo <= 0:
            raise ParameterError(f"{key}.min", f"must be > 0 on a log scale, got {lo:g}")
        if "step" in v:
            raise ParameterError(f"{key}.step", "a step needs scale: linear (give n)")
        return np.geomspace(lo, hi, v.get("n", 9))
    if "step" in v:
        k = math.floor((hi - lo) / v["step"] + 1e-9)
        if k < 1:
            raise ParameterError(f"{key}.step", f"must be <= max - min = {hi - lo:g}")
        if k + 1 > 401:
            raise ParameterError(f"{key}.step", f"gives {k + 1} values; at most 401")
        return lo + v["step"] * np.arange(k + 1)
    ax = np.linspace(lo, hi, v.get("n", 9))
    ax = np.array([float(f"{x:.12g}") for x in ax])  # 0.3, not 0.29999999999999993
    return np.where(np.abs(ax) < 1e-12 * max(abs(lo), abs(hi)), 0.0, ax)


def _check_axis_range(name: str, ax: np.ndarray) -> None:
    key = f"variables.{name}"
    if name in ("tip.shape.k1", "tip.shape.k2"):
        if np.any(np.abs(ax) >= 1.0):
            raise ParameterError(f"{key}.min" if abs(ax[0]) >= 1 else f"{key}.max",
                                 "a tip shape k must satisfy |k| < 1 to be realisable")
    elif name in ("spacecraft.K_y", "tip.shape.mass", "tip.shape.density"):
        if ax[0] <= 0:
            raise ParameterError(f"{key}.min", f"must be > 0, got {ax[0]:g}")
    elif ax[0] < 0:
        raise ParameterError(f"{key}.min", f"must be >= 0, got {ax[0]:g}")


def spec_from_dict(data, path: str | Path = "spec.yaml") -> DesignSpec:
    """Validate a parsed spec mapping (schema, then the rules the schema cannot state)."""
    path = Path(path)
    validate(data, load_schema("design"))
    base_path = Path(data["base"])
    if not base_path.is_absolute():
        base_path = path.parent / base_path
    try:
        base = load_case(base_path)
    except ParameterError as exc:
        raise ParameterError("base", f"{exc}") from None
    method = data.get("method", "robust")
    axes = {}
    for name in VARIABLES:
        if name in data["variables"]:
            axes[name] = _axis(name, data["variables"][name])
            _check_axis_range(name, axes[name])
    if {"spacecraft.c_y", "spacecraft.zeta"} <= set(axes):
        raise ParameterError("variables.spacecraft.zeta", "give the damping as c_y or zeta, "
                             "not both")
    shape_vars = [n for n in axes if n.startswith("tip.shape.")]
    tol = data["tolerances"]
    shape_tols = [n for n in tol.get("parameters", {}) if n.startswith("tip.shape.")]
    if (shape_vars or shape_tols) and base.shape is None:
        key = (f"variables.{shape_vars[0]}" if shape_vars
               else f"tolerances.parameters.{shape_tols[0]}")
        raise ParameterError(key, f"base case {base.name!r} gives tip inertias, not "
                             "tip.shape: a tip-shape variable needs a shape")
    count = math.prod(len(a) for a in axes.values())
    if count > MAX_CANDIDATES:
        raise ParameterError("variables", f"{count} candidates exceed the limit of "
                             f"{MAX_CANDIDATES}; choose coarser grids")
    reqs = {name: float(v[REQUIREMENTS[name][1]]) for name, v in
            data["requirements"].items() if name in REQUIREMENTS}
    hub = bool(data["requirements"].get(REALISABLE, {}).get("hub", False))
    objective = tuple(data["objective"])
    if len(set(objective)) != len(objective):
        raise ParameterError("objective", f"names the same requirement twice: {list(objective)}")
    if ("tip_mass" in reqs or "tip_mass" in objective) and base.shape is None:
        raise ParameterError("requirements.tip_mass" if "tip_mass" in reqs else "objective",
                             f"base case {base.name!r} gives tip inertias: no tip mass")
    pt = data["requirements"].get("pointing", {})
    b = np.asarray(pt.get("boresight", [1.0, 0.0, 0.0]), dtype=float)
    if not np.linalg.norm(b) > 0:
        raise ParameterError("requirements.pointing.boresight", "must not be the zero vector")
    pointing = {"boresight": (b / np.linalg.norm(b)).tolist(),
                "initial_nutation_deg": pt.get("initial_nutation_deg"),
                "beats": pt.get("beats", 4), "min_tau": float(pt.get("min_tau", 400.0))}
    p = float(tol["confidence"])
    c = float(tol.get("statement_confidence", DEFAULT_CONFIDENCE_STATEMENT))
    need = min_samples(p, c)
    if method == "robust" and tol["samples"] < need:
        raise ParameterError("tolerances.samples", f"{tol['samples']} samples cannot state the "
                             f"{p:g}-quantile with confidence {c:g}: need at least {need} "
                             "(ln(1 - c) / ln(p))")
    confirm = tol.get("confirm_samples", MIN_CONFIRM)
    if min_samples(p, c) > confirm:
        raise ParameterError("tolerances.confirm_samples", f"need at least {need}")
    if count * tol["samples"] > MAX_POINTS:
        raise ParameterError("tolerances.samples", f"{count} candidates x {tol['samples']} "
                             f"samples exceed the limit of {MAX_POINTS}")
    tolerances = {n: (v["kind"], float(v["value"]), v.get("distribution", "uniform"))
                  for n, v in sorted(tol.get("parameters", {}).items())}
    if method == "local_minima":
        if set(axes) != {"tip.shape.k1", "tip.shape.k2"}:
            raise ParameterError("variables", "method local_minima searches exactly "
                                 "tip.shape.k1 and tip.shape.k2")
    elif not (reqs or objective):
        raise ParameterError("requirements", "a robust design needs requirements")
    return DesignSpec(
        name=data.get("name", path.stem), path=path, base=base, base_path=base_path, method=method,
        variant=data.get("variant", DEFAULT_VARIANT), axes=axes, requirements=reqs,
        pointing=pointing, hub=hub, tolerances=tolerances, confidence=p, statement_confidence=c,
        samples=int(tol["samples"]), confirm_samples=int(confirm), seed=int(tol["seed"]),
        objective=objective, search=dict(data.get("search", {})), raw=data)


def with_confirm_samples(spec: DesignSpec, n: int | None,
                         key: str = "confirm_samples") -> DesignSpec:
    """The spec with n confirmation samples instead of its own (None: unchanged).

    Raises :class:`~dualspin.errors.ParameterError` naming ``key`` when n samples cannot state
    the spec's quantile at its statement confidence (:func:`min_samples`).
    """
    if n is None:
        return spec
    need = min_samples(spec.confidence, spec.statement_confidence)
    if not (isinstance(n, int) and n >= need):
        raise ParameterError(key, f"{n} samples cannot state the {spec.confidence:g}-quantile "
                             f"with confidence {spec.statement_confidence:g}: need at least "
                             f"{need}")
    return replace(spec, confirm_samples=n)


def load_spec(path: str | Path) -> DesignSpec:
    """Read and validate a design spec YAML file (the package's bounded YAML 1.2 loader,
    :func:`dualspin.io.read_yaml`; then :func:`spec_from_dict`)."""
    from dualspin.io import read_yaml

    return spec_from_dict(read_yaml(path), Path(path))


# -- candidates and tolerance samples ------------------------------------------------------
def candidates(spec: DesignSpec) -> dict[str, np.ndarray]:
    """The full grid over the variables, flattened: name -> (m,) values (C order)."""
    names = list(spec.axes)
    mesh = np.meshgrid(*(spec.axes[n] for n in names), indexing="ij")
    return {n: g.ravel() for n, g in zip(names, mesh, strict=True)}


def draw(spec: DesignSpec, n: int, stream: int) -> dict[str, np.ndarray]:
    """n tolerance draws d per parameter from stream SEARCH or CONFIRM (deterministic: the
    streams are spawned from the seed, the parameters drawn in name order)."""
    seq = np.random.SeedSequence(spec.seed).spawn(2)[stream]
    rng = np.random.default_rng(seq)
    out = {}
    for name, (_, value, dist) in spec.tolerances.items():
        u = rng.uniform(-1.0, 1.0, n) if dist == "uniform" else rng.standard_normal(n)
        out[name] = value * u
    return out


def _perturb(spec: DesignSpec, name: str, v, draws):
    if draws is None or name not in draws:
        return v
    kind = spec.tolerances[name][0]
    d = draws[name][None, :]
    return v * (1.0 + d) if kind == "relative" else v + d


def points(spec: DesignSpec, design: dict[str, np.ndarray], draws=None) -> dict:
    """Dimensional parameters and initial state of every candidate x sample, shape (m, n).

    ``design``: variable -> (m,) values; ``draws``: parameter -> (n,) tolerance draws
    (:func:`draw`), None for the nominal craft (n = 1). Order: the design values replace the
    base's, shape tolerances apply before the inertias are formed, inertia tolerances after;
    c_y from zeta uses the design's nominal K_y and Iy (a damper is built to a ratio once).
    """
    b = spec.base
    m = len(next(iter(design.values()))) if design else 1
    n = len(next(iter(draws.values()))) if draws else 1

    def col(name, default):
        v = design.get(name)
        return np.full((m, 1), float(default)) if v is None else np.asarray(v, float)[:, None]

    def full(v):
        return np.broadcast_to(v, (m, n)).astype(float)

    P = {}
    for key in ("A", "C", "I_r"):
        P[key] = full(_perturb(spec, f"spacecraft.{key}", np.full((m, 1), getattr(b, key)),
                               draws))
    K_nom = col("spacecraft.K_y", b.K_y)
    P["K_y"] = full(_perturb(spec, "spacecraft.K_y", K_nom, draws))
    if b.shape is not None:
        sh = {k: col(f"tip.shape.{k}", getattr(b.shape, k)) for k in ("k1", "k2", "mass",
                                                                        "density")}
        nominal = tip_inertia(sh["k1"], sh["k2"], sh["mass"], sh["density"], b.shape.model)
        sh = {k: full(_perturb(spec, f"tip.shape.{k}", v, draws)) for k, v in sh.items()}
        with np.errstate(invalid="ignore"):
            ok = (np.abs(sh["k1"]) < 1) & (np.abs(sh["k2"]) < 1) & (sh["mass"] > 0) \
                & (sh["density"] > 0)
            inert = tip_inertia(np.where(ok, sh["k1"], 0.0), np.where(ok, sh["k2"], 0.0),
                                np.where(ok, sh["mass"], 1.0), np.where(ok, sh["density"], 1.0),
                                b.shape.model)
        inert = [np.where(ok, v, np.nan) for v in inert]
        P["mass"] = sh["mass"]
        P["k1"], P["k2"] = sh["k1"], sh["k2"]
        Iy_nom = np.broadcast_to(nominal[1], (m, 1))
    else:
        inert = [np.full((m, n), v) for v in (b.Ix, b.Iy, b.Iz)]
        P["mass"] = np.full((m, n), np.nan)
        Iy_nom = np.full((m, 1), b.Iy)
    for key, v in zip(("Ix", "Iy", "Iz"), inert, strict=True):
        P[key] = full(_perturb(spec, f"tip.{key}", v, draws))
    if "spacecraft.zeta" in design:
        c_nom = 2.0 * col("spacecraft.zeta", 0.0) * np.sqrt(K_nom * Iy_nom)
    else:
        c_nom = col("spacecraft.c_y", b.c_y)
    P["c_y"] = full(_perturb(spec, "spacecraft.c_y", c_nom, draws))
    wx, wy, wz = (np.full((m, 1), v) for v in b.omega0)
    ws = np.full((m, 1), b.omega_s0)
    P["alpha"], P["alpha_dot"] = np.full((m, n), b.alpha0), np.full((m, n), b.alpha_dot0)
    theta = spec.pointing["initial_nutation_deg"]
    wz, ws = (full(_perturb(spec, f"initial.omega_{k}", v, draws)) for k, v in (("z", wz),
                                                                                  ("s", ws)))
    if theta is not None:  # rigid nutation at theta: tan theta = A w_t / (C wz + I_r (ws + wz))
        wx = np.tan(np.radians(theta)) * (P["C"] * wz + P["I_r"] * (ws + wz)) / P["A"]
        wy = np.zeros((m, 1))
        P["alpha"], P["alpha_dot"] = np.zeros((m, n)), np.zeros((m, n))
    P["wx"] = full(_perturb(spec, "initial.omega_x", wx, draws))
    P["wy"] = full(_perturb(spec, "initial.omega_y", wy, draws))
    P["wz"], P["ws"] = wz, ws
    return P


def realisable(P: dict, hub: bool = False) -> np.ndarray:
    """True where the craft is physical: finite positive tip inertias meeting the triangle
    inequalities, Iy, Ix < A, Iz < C, K_y > 0, c_y >= 0, a spinning rotor and, with ``hub``,
    the triangle inequalities of the rest, diag(A - Ix, A - Iy, C + I_r - Iz)."""
    with np.errstate(invalid="ignore"):
        bodies = [(P["Ix"], P["Iy"], P["Iz"])]
        if hub:
            bodies.append((P["A"] - P["Ix"], P["A"] - P["Iy"], P["C"] + P["I_r"] - P["Iz"]))
        ok = np.ones(P["A"].shape, dtype=bool)
        for a, b_, c in bodies:
            ok &= (a > 0) & (b_ > 0) & (c > 0) & (a <= b_ + c) & (b_ <= a + c) & (c <= a + b_)
        ok &= (P["A"] > 0) & (P["C"] > 0) & (P["I_r"] > 0) & (P["K_y"] > 0) & (P["c_y"] >= 0)
        ok &= (P["Ix"] < P["A"]) & (P["Iy"] < P["A"]) & (P["Iz"] < P["C"])
        ok &= P["I_r"] * (P["ws"] + P["wz"]) != 0
    return ok


def barred_points(P: dict, epsilon: float) -> tuple[dict, dict, np.ndarray]:
    """Eq 14 for arrays: (barred parameters, barred initial state, omega_z')."""
    wzp = (P["ws"] + P["wz"]) * P["I_r"] / P["A"]
    ae = P["A"] * epsilon
    iy = P["Iy"] / ae
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma = np.sqrt(P["K_y"] / (wzp**2 * ae) / iy)
    bar = {"Ix": P["Ix"] / ae, "Iy": iy, "Iz": P["Iz"] / ae, "C": P["C"] / P["A"],
           "gamma": gamma, "epsilon": np.full(iy.shape, epsilon)}
    s = 1.0 / (wzp * epsilon)
    ini = {"wx": P["wx"] * s, "wy": P["wy"] * s, "wz": P["wz"] * s, "alpha": P["alpha"],
           "alpha_p": P["alpha_dot"] / wzp}
    return bar, ini, wzp


# -- the closed form's measures -----------------------------------------------------------
def pointing_error_deg(P: dict, y, boresight) -> np.ndarray:
    """``|angle(b, H) - angle(b, z)|`` [deg] of states y = (wx, wy, wz, ws, alpha, alpha_dot),
    each broadcasting with the parameters of P (H of Eqs 4, 7-9 in platform axes)."""
    wx, wy, wz, ws, a, ad = y
    ex = (...,) + (None,) * (np.ndim(wx) - P["A"].ndim)
    *_, hx, hy, hz = eom.inertia_momentum(
        wx, wy, wz, ws, ad, np.sin(a), np.cos(a), P["A"][ex], P["C"][ex], P["I_r"][ex],
        P["Iy"][ex], (P["Ix"] - P["Iz"])[ex])
    b = np.asarray(boresight, float)
    dot = b[0] * hx + b[1] * hy + b[2] * hz
    cx, cy, cz = b[1] * hz - b[2] * hy, b[2] * hx - b[0] * hz, b[0] * hy - b[1] * hx
    ang = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), dot)
    return np.degrees(np.abs(ang - math.acos(max(-1.0, min(1.0, b[2])))))


def decay_time(P: dict) -> np.ndarray:
    """Time constant [s] of the nutation angle under the beam damping: -1 / Re(lambda) of
    the nutation mode of the damped linearised motion about each point's steady spin
    (:func:`dualspin.analysis.slowflow.linear_matrix` with c_y; the mode is the eigenvalue
    nearest the undamped nutation frequency of
    :func:`dualspin.analysis.slowflow.nutation_mode`). The averaged flow's rate c_y q / 2 is
    its first order in c_y; this holds at any damping ratio (at zeta = 0.2 the first order is
    13 % short of the full equations, the eigenvalue agrees to 1e-6). inf where the
    nutation does not decay, NaN where the linearisation has no nutation mode."""
    from dualspin.analysis import slowflow as sf

    p = eom.Params(P["A"], P["C"], P["I_r"], P["K_y"], P["Ix"], P["Iy"], P["Iz"], 0.0,
                   P["c_y"])
    y = np.stack([np.broadcast_to(P[k], P["A"].shape) for k in ("wx", "wy", "wz", "ws",
                                                                  "alpha", "alpha_dot")])
    H = np.linalg.norm(eom.angular_momentum(y, p), axis=0)
    spin = sf.SteadySpin(H, eom.rotor_momentum(y, p))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        nutation = sf.nutation_mode(p, spin, strict=False).frequency
        G = sf.linear_matrix(p, spin)
        G = np.where(np.isfinite(G), G, 0.0)
        lam = np.linalg.eigvals(G)
        pick = np.argmin(np.abs(np.abs(lam.imag) - nutation[..., None]), axis=-1)
        sigma = np.take_along_axis(lam.real, pick[..., None], axis=-1)[..., 0]
        tau = np.where(sigma < 0, -1.0 / np.where(sigma < 0, sigma, -1.0), np.inf)
    return np.where(np.isfinite(nutation), tau, np.nan)


def pointing_peak(bar: dict, ini: dict, variant: str, boresight) -> tuple[np.ndarray, np.ndarray]:
    """The closed form's peak pointing error over all time [deg] and its resolution [deg]:
    the maximum over the phase torus (:func:`dualspin.analysis.envelope.torus_peak`), at
    points given by barred parameters and initial state (Eq 14) of one shape."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        sol = kbm.solve(bar, ini, variant)
    peak = envelope.torus_peak(sol, boresight)
    return np.degrees(peak.delta), np.degrees(peak.delta_resolution)


def evaluate(spec: DesignSpec, P: dict, measures=None) -> dict:
    """Every measured requirement at every point of P (closed form and damped linearisation).

    The closed form is screened in one fused pass (:func:`dualspin.kbm.screen.screen`): its
    mask, the paper's measure and a bound on the pointing error over all time from the
    amplitudes (about 2 % above the peak). Where that bound meets the pointing limit, or no
    limit is set (pointing only an objective), it is the value; where it does not, the value
    is the torus peak plus its resolution (:func:`pointing_peak`). So every value is an upper
    bound of the peak, and pass or fail is decided as by the peak.

    Returns arrays of P's shape: ``valid`` (realisable and the closed form unmasked), each
    measure (NaN where not valid), ``pointing_resolution`` (bound minus peak where the bound
    is the value) and ``gamma``.
    """
    measures = spec.measured if measures is None else measures
    ok = realisable(P, spec.hub)
    safe = {k: np.where(ok, v, 1.0) if k in ("Ix", "Iy", "Iz") else v for k, v in P.items()}
    bar, ini, _ = barred_points(safe, spec.base.epsilon)
    shape = np.broadcast_shapes(*(np.shape(v) for v in (*bar.values(), *ini.values())))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        screened, flags = screen(bar, ini, spec.variant)
    valid = ok & (flags == 0)
    out = {"valid": valid, "gamma": np.where(ok, bar["gamma"], np.nan)}
    nan = np.where(valid, 1.0, np.nan)
    if "pointing" in measures:
        bound = np.degrees(screened["theta_bound"])
        limit = spec.requirements.get("pointing")
        refine = valid & (bound > limit) if limit is not None else np.zeros(shape, bool)
        value, res = bound.copy(), np.full(shape, np.nan)
        idx = np.nonzero(refine)
        if idx[0].size:
            sub_bar = {k: np.broadcast_to(v, shape)[idx] for k, v in bar.items()}
            sub_ini = {k: np.broadcast_to(v, shape)[idx] for k, v in ini.items()}
            peak, peak_res = pointing_peak(sub_bar, sub_ini, spec.variant,
                                           spec.pointing["boresight"])
            value[idx], res[idx] = peak + peak_res, peak_res
        out["pointing"] = value * nan
        out["pointing_resolution"] = res * nan
    if "rms_wx" in measures:
        out["rms_wx"] = screened["rms_wx"] * nan
    if "resonance_margin" in measures:
        g = bar["gamma"]
        out["resonance_margin"] = np.minimum(np.abs(g - 1.0), np.abs(3.0 * g - 1.0)) * nan
    if "decay_time" in measures:
        out["decay_time"] = decay_time(safe) * nan
    if "tip_mass" in measures:
        out["tip_mass"] = P["mass"] * nan
    return out


# -- quantiles -----------------------------------------------------------------------------
def order_statistics(n: int, p: float, c: float) -> tuple[int | None, int, int | None]:
    """1-based ranks (lower, estimate, upper) of the p-quantile among n sorted samples.

    estimate = ceil(p n); upper u: the least rank with P(Bin(n, p) <= u - 1) >= c, so that
    X_(u) >= q_p with confidence c; lower l: the largest rank with P(Bin(n, p) >= l) >= c,
    so that X_(l) <= q_p with confidence c. None where no rank reaches c (too few samples).
    """
    from scipy.stats import binom

    k = np.arange(1, n + 1)
    cdf = binom.cdf(k - 1, n, p)
    up = np.flatnonzero(cdf >= c)
    low = np.flatnonzero(binom.sf(k - 1, n, p) >= c)
    return (int(k[low[-1]]) if low.size else None, max(1, math.ceil(p * n - 1e-12)),
            int(k[up[0]]) if up.size else None)


def bad_values(name: str, values: np.ndarray) -> np.ndarray:
    """Values oriented so that larger is worse (a minimum-sense requirement negated), NaN
    (masked) as +inf."""
    v = -values if REQUIREMENTS[name][0] == "min" else values
    return np.where(np.isnan(v), np.inf, v)


def quantiles(name: str, values: np.ndarray, p: float, c: float) -> dict[str, np.ndarray]:
    """Per row of ``values`` (m, n), in the requirement's own units and orientation: the
    ``quantile`` on the bad side (the p-quantile of a maximum-sense requirement, the
    (1 - p)-quantile of a minimum-sense one), its ``confident`` bound (beyond the quantile on
    the bad side with confidence c: what the requirement must meet), its ``optimistic``
    bound (on the good side with confidence c) and the ``worst`` sample. Masked samples (NaN)
    count as the worst possible."""
    lo, mid, hi = order_statistics(values.shape[-1], p, c)
    s = np.sort(bad_values(name, values), axis=-1)
    sign = -1.0 if REQUIREMENTS[name][0] == "min" else 1.0

    def at(r):
        return sign * s[..., r - 1] if r is not None else np.full(s.shape[:-1], np.nan)

    return {"quantile": at(mid), "confident": at(hi), "optimistic": at(lo),
            "worst": sign * s[..., -1]}


def meets(name: str, value, limit: float):
    """True where a value (oriented as the requirement) meets its limit (False for NaN)."""
    v = np.asarray(value, float)
    with np.errstate(invalid="ignore"):
        return (v >= limit) if REQUIREMENTS[name][0] == "min" else (v <= limit)


def verdict(name: str, confident: float, optimistic: float, limit: float) -> dict:
    """Confirmation of one requirement from the two bounds of its quantile (each holding
    with confidence c, :func:`quantiles`).

    ``confirmed`` when the confident bound meets the limit (so the quantile does), ``refuted``
    when even the optimistic bound misses it (``by``: by how much, in the requirement's unit),
    ``inconclusive`` when the limit lies between them or a bound is missing (too few
    samples to state it).
    """
    if bool(meets(name, confident, limit)):
        return {"verdict": Verdict.CONFIRMED, "by": None}
    if not np.isnan(optimistic) and not bool(meets(name, optimistic, limit)):
        return {"verdict": Verdict.REFUTED, "by": float(abs(optimistic - limit))}
    return {"verdict": Verdict.INCONCLUSIVE, "by": None}


def overall(verdicts: dict[str, dict]) -> dict:
    """One design's verdict: refuted if any requirement is (naming the first), else
    inconclusive if any is, else confirmed."""
    refuted = [n for n, v in verdicts.items() if v["verdict"] == Verdict.REFUTED]
    if refuted:
        return {"verdict": Verdict.REFUTED, "requirement": refuted[0],
                "by": verdicts[refuted[0]]["by"]}
    open_ = [n for n, v in verdicts.items() if v["verdict"] == Verdict.INCONCLUSIVE]
    if open_:
        return {"verdict": Verdict.INCONCLUSIVE, "requirement": open_[0], "by": None}
    return {"verdict": Verdict.CONFIRMED, "requirement": None, "by": None}


# -- the search ----------------------------------------------------------------------------
def _score(name: str, values) -> np.ndarray:
    """An objective's values oriented for minimisation (a margin negated), NaN as inf."""
    v = np.asarray(values, float)
    v = -v if REQUIREMENTS[name][0] == "min" else v
    return np.where(np.isnan(v), np.inf, v)


def pareto_front(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the points not dominated in (a, b), both minimised, sorted by a."""
    order = np.lexsort((b, a))
    front, best_b = [], np.inf
    for i in order:
        if b[i] < best_b:
            front.append(int(i))
            best_b = b[i]
    return np.array(front, dtype=int)


def knee(a: np.ndarray, b: np.ndarray) -> int:
    """Index (into a, b: a front sorted by a) of the knee: the point farthest from the chord
    between the two ends, in coordinates scaled to [0, 1]; the middle one for <= 2 points."""
    if len(a) <= 2:
        return 0
    x = (a - a[0]) / (a[-1] - a[0]) if a[-1] != a[0] else np.zeros_like(a)
    y = (b - b[-1]) / (b[0] - b[-1]) if b[0] != b[-1] else np.zeros_like(b)
    return int(np.argmax(np.abs(x + y - 1.0)))


def _chunks(m: int, n: int, budget: int = 200_000):
    step = max(1, budget // max(n, 1))
    for s in range(0, m, step):
        yield slice(s, min(m, s + step))


def search(spec: DesignSpec, progress=None) -> tuple[dict, dict[str, np.ndarray]]:
    """The robust search of the module docstring: (result, per-candidate table).

    The table has the variables and per measured requirement ``<req>_nominal`` (no
    tolerances) and ``<req>_<statistic>`` for each of :data:`STATISTICS`, then
    ``valid_fraction``, ``nominal_valid``, ``gamma`` (nominal), ``feasible``,
    ``feasible_nominal`` and ``fails_<req>`` (``fails_realisable`` included).
    """
    cand = candidates(spec)
    m = spec.n_candidates
    draws = draw(spec, spec.samples, SEARCH)
    p, c = spec.confidence, spec.statement_confidence
    table = {n: v.copy() for n, v in cand.items()}
    reqs = spec.measured
    cols = {f"{r}_{s}": np.full(m, np.nan) for r in reqs for s in STATISTICS}
    cols.update({f"{r}_nominal": np.full(m, np.nan) for r in reqs})
    cols["valid_fraction"] = np.zeros(m)
    cols["nominal_valid"] = np.zeros(m, dtype=bool)
    cols["pointing_resolution"] = np.full(m, np.nan)
    cols["gamma"] = np.full(m, np.nan)
    for sl in _chunks(m, spec.samples):
        sub = {k: v[sl] for k, v in cand.items()}
        nom = evaluate(spec, points(spec, sub, None))
        cols["nominal_valid"][sl] = nom["valid"][:, 0]
        cols["gamma"][sl] = nom["gamma"][:, 0]
        for r in reqs:
            cols[f"{r}_nominal"][sl] = nom[r][:, 0]
        ev = evaluate(spec, points(spec, sub, draws))
        cols["valid_fraction"][sl] = ev["valid"].mean(axis=1)
        if "pointing" in reqs:
            cols["pointing_resolution"][sl] = np.nanmax(
                np.where(ev["valid"], ev["pointing_resolution"], np.nan), axis=1,
                initial=0.0)
        for r in reqs:
            for s, v in quantiles(r, ev[r], p, c).items():
                cols[f"{r}_{s}"][sl] = v
        if progress is not None:
            progress(sl.stop - sl.start)
    table.update(cols)
    # feasibility: every limited requirement's confident bound, and realisability
    valid_q = quantiles_valid(table["valid_fraction"], spec.samples, p, c)
    fails = {REALISABLE: ~(valid_q & table["nominal_valid"])}
    for r, limit in spec.requirements.items():
        fails[r] = ~meets(r, table[f"{r}_confident"], limit)
    feasible = ~np.any(np.stack(list(fails.values())), axis=0)
    nominal_ok = table["nominal_valid"].copy()
    for r, limit in spec.requirements.items():
        nominal_ok &= meets(r, table[f"{r}_nominal"], limit)
    table["feasible"], table["feasible_nominal"] = feasible, nominal_ok
    for r, f in fails.items():
        table[f"fails_{r}"] = f
    result = _summarise(spec, table, fails)
    return result, table


def quantiles_valid(valid_fraction: np.ndarray, n: int, p: float, c: float) -> np.ndarray:
    """True where the valid samples suffice: the p-quantile's upper bound of the masked
    indicator (0 valid, 1 masked) is 0, i.e. at most n - u samples are masked."""
    _, _, hi = order_statistics(n, p, c)
    if hi is None:
        return np.zeros(valid_fraction.shape, dtype=bool)
    masked = np.rint((1.0 - valid_fraction) * n)
    return masked <= n - hi


def _design_row(spec: DesignSpec, table: dict, i: int) -> dict:
    row = {"index": int(i), "variables": {n: float(table[n][i]) for n in spec.axes},
           "gamma": float(table["gamma"][i]),
           "valid_fraction": float(table["valid_fraction"][i])}
    row["closed_form"] = {r: {s: float(table[f"{r}_{s}"][i]) for s in STATISTICS}
                          for r in spec.measured}
    row["nominal"] = {r: float(table[f"{r}_nominal"][i]) for r in spec.measured}
    if "pointing" in spec.measured:
        row["pointing_resolution_deg"] = float(table["pointing_resolution"][i])
    return row


def _best(spec: DesignSpec, table: dict, mask: np.ndarray, column: str) -> int | None:
    """Index of the candidate with the least first objective (``<objective>_<column>``)
    among ``mask``; None when no candidate there has a finite value."""
    name = spec.objective[0]
    v = np.where(mask, _score(name, table[f"{name}_{column}"]), np.inf)
    if not np.isfinite(v).any():
        return None
    return int(np.argmin(v))


def binding(fails: dict[str, np.ndarray]) -> dict:
    """The requirement that binds an infeasible spec.

    For each requirement: ``failed_by`` (candidates that fail it) and ``alone`` (candidates
    that fail only it: relaxing it alone would admit them). The binding one is the largest
    ``alone``; when none is alone (every candidate fails two or more), the largest
    ``failed_by``.
    """
    F = np.stack(list(fails.values()))
    names = list(fails)
    only = F & (F.sum(axis=0) == 1)
    counts = {n: {"failed_by": int(F[i].sum()), "alone": int(only[i].sum())}
              for i, n in enumerate(names)}
    alone = max(names, key=lambda n: (counts[n]["alone"], counts[n]["failed_by"]))
    if counts[alone]["alone"] == 0:
        alone = max(names, key=lambda n: counts[n]["failed_by"])
        rule = "failed by the most candidates (no candidate fails it alone)"
    else:
        rule = "relaxing it alone admits the most candidates"
    return {"requirement": alone, "rule": rule, "counts": counts}


def _summarise(spec: DesignSpec, table: dict, fails: dict) -> dict:
    feasible = table["feasible"]
    out = {
        "spec": spec.name,
        "method": spec.method,
        "variant": spec.variant,
        "variant_reason": (
            "improved: the exact linearised phase rates keep the closed form within 1.1 % of "
            "the full equations over tau <= 2000 on the validated cases (results/validation/"
            "fit_metrics); the first-order rates drift by 5 % by tau = 60"),
        "candidates": int(feasible.size),
        "feasible": int(feasible.sum()),
        "feasible_nominal": int(table["feasible_nominal"].sum()),
        "requirements": {r: {"sense": REQUIREMENTS[r][0], "limit": v, "unit": REQUIREMENTS[r][2]}
                         for r, v in spec.requirements.items()},
        "objective": list(spec.objective),
        "statistics": {
            "confidence": spec.confidence, "statement_confidence": spec.statement_confidence,
            "samples": spec.samples, "min_samples": min_samples(spec.confidence,
                                                                spec.statement_confidence),
            "ranks": dict(zip(("lower", "quantile", "upper"), order_statistics(
                spec.samples, spec.confidence, spec.statement_confidence), strict=True)),
            "rule": "feasible when the order statistic bounding the p-quantile with "
                    "confidence c meets every limit (distribution-free)"},
        "resolution": {"pointing": "amplitude bound where it meets the limit, else torus "
                       "peak plus its resolution", "pointing_resolution_deg_max": float(
            np.nanmax(table["pointing_resolution"], initial=0.0))
            if "pointing" in spec.measured else None},
        "failures": {r: int(f.sum()) for r, f in fails.items()},
    }
    best = _best(spec, table, feasible, "confident")
    nominal = _best(spec, table, table["feasible_nominal"], "nominal")
    out["best"] = _design_row(spec, table, best) if best is not None else None
    out["nominal_best"] = _design_row(spec, table, nominal) if nominal is not None else None
    if nominal is not None:
        out["nominal_best"]["robust_feasible"] = bool(feasible[nominal])
    out["robust_differs_from_nominal"] = (best is not None and nominal is not None
                                         and best != nominal)
    out["no_feasible_design"] = None if best is not None else binding(fails)
    out["pareto"] = []
    out["knee"] = None
    if len(spec.objective) == 2 and feasible.any():
        idx = np.flatnonzero(feasible)
        a, b = (_score(o, table[f"{o}_confident"])[idx] for o in spec.objective)
        ok = np.isfinite(a) & np.isfinite(b)
        idx, a, b = idx[ok], a[ok], b[ok]
        if idx.size:
            front = pareto_front(a, b)
            out["pareto"] = [_design_row(spec, table, int(idx[f])) for f in front]
            out["knee"] = out["pareto"][knee(a[front], b[front])]
    return out


def chosen(result: dict) -> dict[str, dict]:
    """The designs to confirm: the best robust one, the Pareto knee (when different) and the
    nominal optimum when it differs from the best robust one (so that the full equations
    show what the tolerances do to it)."""
    out = {}
    best = result.get("best")
    if best:
        out["best"] = best
    k = result.get("knee")
    if k and (not best or k["index"] != best["index"]):
        out["knee"] = k
    nominal = result.get("nominal_best")
    if best and nominal and nominal["index"] != best["index"]:
        out["nominal"] = nominal
    return out


# -- the full equations --------------------------------------------------------------------
def windows(spec: DesignSpec, P: dict) -> dict[str, np.ndarray]:
    """The full-equation pointing window of every point: whole beat periods.

    The beat of the two modes has period T_b = 2 pi / ``|nu_a - nu_x|`` (the exact linearised
    rates, :func:`dualspin.kbm.linear_frequencies`); the window is the least whole number of
    beats >= max(``beats`` T_b, ``min_tau``), sampled with SAMPLES_PER_PERIOD samples per
    period of the fastest harmonic of Eqs 38-41, nu_x + 2 nu_a. Returns tau_end, dtau,
    omega_z' (rad/s) and the rates per point.
    """
    bar, ini, wzp = barred_points(P, spec.base.epsilon)
    nu_x, nu_a, _ = kbm.linear_frequencies(bar["Ix"], bar["Iy"], bar["Iz"], bar["C"],
                                           bar["gamma"], bar["epsilon"], ini["wz"])
    beat = 2.0 * np.pi / np.abs(nu_a - nu_x)
    k = np.ceil(np.maximum(spec.pointing["beats"] * beat, spec.pointing["min_tau"]) / beat)
    tau_end = k * beat
    dtau = 2.0 * np.pi / (nu_x + 2.0 * nu_a) / SAMPLES_PER_PERIOD
    return {"tau_end": tau_end, "dtau": dtau, "omega_z_prime": wzp, "nu_x": nu_x,
            "nu_a": nu_a, "beats": k}


def confirm_samples(spec: DesignSpec, design: dict[str, float], first: int, last: int,
                    rtol: float = 1e-10, atol: float = 1e-12, threads: int | None = None,
                    batch_size: int = 64) -> dict[str, np.ndarray]:
    """Full-equation measures of samples [first, last) of the confirmation stream for one
    design: per sample ``pointing`` (peak over its window) and ``pointing_resolution``,
    ``decay_time`` (fit of ln ``|E_n|`` over max_s of the requirement), ``rms_wx`` (harmonic fit,
    :func:`dualspin.analysis.design.numerical_rms_wx`), and the parameter-only measures.
    """
    from dualspin.analysis import slowflow as sf
    from dualspin.model import batch

    draws = {k: v[first:last] for k, v in draw(spec, spec.confirm_samples, CONFIRM).items()}
    n = last - first
    if draws == {}:
        draws = None
    P = points(spec, {k: np.array([v]) for k, v in design.items()}, draws)
    P = {k: np.broadcast_to(v, (1, n))[0] for k, v in P.items()}
    measures = spec.measured
    ok = realisable(P, spec.hub)
    out = {"sample": np.arange(first, last), "valid": ok.copy()}
    for r in measures:
        out[r] = np.full(n, np.nan)
    out["pointing_resolution"] = np.full(n, np.nan)
    out["tau_end"] = np.full(n, np.nan)
    out["dtau"] = np.full(n, np.nan)
    bar, _, _ = barred_points(P, spec.base.epsilon)
    out["gamma"] = bar["gamma"]
    if "resonance_margin" in measures:
        g = bar["gamma"]
        out["resonance_margin"] = np.minimum(np.abs(g - 1.0), np.abs(3.0 * g - 1.0))
    if "tip_mass" in measures:
        out["tip_mass"] = P["mass"].copy()
    params = np.stack([P["A"], P["C"], P["I_r"], P["K_y"], P["Ix"], P["Iy"], P["Iz"],
                       np.zeros(n), P["c_y"]], axis=1)
    y0 = np.stack([P["wx"], P["wy"], P["wz"], P["ws"], P["alpha"], P["alpha_dot"]], axis=1)
    win = windows(spec, {k: np.where(ok, v, 1.0) if k in ("Ix", "Iy", "Iz") else v
                         for k, v in P.items()})
    good = ok & np.isfinite(win["tau_end"]) & np.isfinite(win["dtau"])
    out["valid"] = good
    idx = np.flatnonzero(good)
    b = spec.pointing["boresight"]
    for s in range(0, idx.size, batch_size):
        rows = idx[s:s + batch_size]
        sub = {k: v[rows] for k, v in P.items()}
        if "pointing" in measures or "rms_wx" in measures:
            m = int(np.max(np.ceil(win["tau_end"][rows] / win["dtau"][rows]))) + 1
            tau = np.linspace(0.0, 1.0, m)[None, :] * win["tau_end"][rows][:, None]
            t = tau / win["omega_z_prime"][rows][:, None]
            y, st = batch.integrate_batch(params[rows], y0[rows], t, rtol, atol,
                                          return_status=True, threads=threads)
            okr = st == batch.SUCCESS
            if "pointing" in measures:
                err = pointing_error_deg(sub, tuple(y[:, i, :] for i in range(6)), b)
                peak = np.max(err, axis=1)
                res = np.maximum(peak - np.max(err[:, ::2], axis=1), 0.0) / 3.0
                out["pointing"][rows] = np.where(okr, peak + res, np.nan)
                out["pointing_resolution"][rows] = np.where(okr, res, np.nan)
            if "rms_wx" in measures:
                out["rms_wx"][rows] = _rms_from_series(spec, sub, tau, y, okr)
            out["tau_end"][rows] = win["tau_end"][rows]
            out["dtau"][rows] = tau[:, 1] - tau[:, 0]
            out["valid"][rows] &= okr
        if "decay_time" in measures:  # 3 closed-form time constants, within the limit x 3
            limit = spec.requirements.get("decay_time", DECAY_WINDOW_S)
            est = decay_time({k: v[:, None] for k, v in sub.items()})[:, 0]
            t_end = np.where(np.isfinite(est), np.minimum(3.0 * est, 3.0 * limit), limit)
            t = np.linspace(0.0, 1.0, DECAY_SAMPLES)[None, :] * t_end[:, None]
            y, st = batch.integrate_batch(params[rows], y0[rows], t, rtol, atol,
                                          return_status=True, threads=threads)
            p = eom.Params(*(sub[k][:, None] for k in ("A", "C", "I_r", "K_y", "Ix", "Iy",
                                                       "Iz")), 0.0, sub["c_y"][:, None])
            en = sf.nutation_energy(np.moveaxis(y, 1, 0), p)
            tc = np.array([_decay_fit(ti, e) for ti, e in zip(t, en, strict=True)])
            out["decay_time"][rows] = np.where(st == batch.SUCCESS, tc, np.nan)
            out["valid"][rows] &= st == batch.SUCCESS
    for r in measures:
        out[r] = np.where(out["valid"], out[r], np.nan)
    return out


def _decay_fit(t: np.ndarray, en: np.ndarray) -> float:
    """Time constant [s] of the nutation angle from a full-equation E_n(t): -2 / slope of the
    least-squares line through ln ``|E_n|`` while ``|E_n|`` > 1e-4 ``|E_n(0)|`` (the angle
    down to 1 %; far below, E_n's second-order terms about the initial steady spin bias the
    slope); inf when it does not fall; NaN with fewer than 20 such samples."""
    use = np.isfinite(en) & (np.abs(en) > 1e-4 * abs(en[0]))
    if use.sum() < 20:
        return math.nan
    slope = np.polyfit(t[use], np.log(np.abs(en[use])), 1)[0]
    return -2.0 / slope if slope < 0 else math.inf


def _rms_from_series(spec, sub, tau, y, ok) -> np.ndarray:
    """The paper's measure read off each integrated omega_x_bar (harmonic fit)."""
    from dualspin.analysis.design import numerical_rms_wx

    out = np.full(len(ok), np.nan)
    for i in np.flatnonzero(ok):
        Pi = {k: v[i:i + 1] for k, v in sub.items()}
        bar, ini, wzp = barred_points(Pi, spec.base.epsilon)
        sol = kbm.solve({k: v[0] for k, v in bar.items()}, {k: v[0] for k, v in ini.items()},
                        spec.variant)
        if bool(sol.mask):
            continue
        wx_bar = y[i, 0] / (wzp[0] * spec.base.epsilon)
        out[i] = numerical_rms_wx(tau[i], wx_bar, sol)
    return out


def judge(spec: DesignSpec, design: dict, full: dict[str, np.ndarray]) -> dict:
    """Requirement quantiles of the full equations beside the closed form's, and verdicts."""
    n = len(full["sample"])
    p, c = spec.confidence, spec.statement_confidence
    lo, mid, hi = order_statistics(n, p, c)
    verdicts, quant = {}, {}
    _, _, hi_valid = order_statistics(n, p, c)
    masked = int(n - np.sum(full["valid"]))
    for r in spec.measured:
        q = {k: float(v[0]) for k, v in quantiles(r, full[r][None, :], p, c).items()}
        quant[r] = q
        if r in spec.requirements:
            verdicts[r] = verdict(r, q["confident"], q["optimistic"], spec.requirements[r])
    verdicts[REALISABLE] = {"verdict": Verdict.CONFIRMED if hi_valid is not None and
                            masked <= n - hi_valid else Verdict.REFUTED if masked > n * (1 - p) else
                            Verdict.INCONCLUSIVE, "by": None}
    win = {"tau_end_min": float(np.nanmin(full["tau_end"], initial=np.inf)),
           "tau_end_max": float(np.nanmax(full["tau_end"], initial=0.0)),
           "dtau_max": float(np.nanmax(full["dtau"], initial=0.0)),
           "samples_per_fastest_period": SAMPLES_PER_PERIOD,
           "pointing_resolution_deg_max": float(np.nanmax(full["pointing_resolution"],
                                                          initial=0.0))}
    worst = None
    if "pointing" in spec.measured and np.isfinite(full["pointing"]).any():
        worst = int(full["sample"][np.nanargmax(full["pointing"])])
    return {"samples": n, "masked": masked, "ranks": {"lower": lo, "quantile": mid,
                                                       "upper": hi},
            "full_equations": quant, "closed_form_search": design.get("closed_form"),
            "requirements": verdicts, **overall(verdicts), "window": win,
            "worst_sample": worst}


def deciding_requirement(spec: DesignSpec, result: dict) -> str | None:
    """The limited requirement that decides the confirmation: the one whose full-equation
    confident bound has the least relative slack to its limit over the confirmed designs
    (a refuted one first). None without a limited requirement or a confirmation."""
    conf = result.get("confirmation") or {}
    refuted = [c["requirement"] for c in conf.values()
               if c.get("verdict") == Verdict.REFUTED and c.get("requirement") in
               spec.requirements]
    if refuted:
        return refuted[0]
    best, name = math.inf, None
    for r, limit in spec.requirements.items():
        for c in conf.values():
            q = c["full_equations"].get(r, {}).get("confident")
            if q is None or not math.isfinite(q) or limit == 0:
                continue
            slack = (limit - q if REQUIREMENTS[r][0] == "max" else q - limit) / abs(limit)
            if slack < best:
                best, name = slack, r
    return name


def sample_case(spec: DesignSpec, design: dict[str, float], sample: int) -> Case:
    """The craft of one confirmation sample of a design, as a case (for its recording)."""
    draws = {k: v[sample:sample + 1] for k, v in draw(spec, spec.confirm_samples,
                                                      CONFIRM).items()} or None
    P = points(spec, {k: np.array([v]) for k, v in design.items()}, draws)
    g = {k: float(np.asarray(v)[0, 0]) for k, v in P.items()}
    b = spec.base
    return Case(A=g["A"], C=g["C"], I_r=g["I_r"], K_y=g["K_y"], L=b.L, Ix=g["Ix"], Iy=g["Iy"],
                Iz=g["Iz"], omega0=(g["wx"], g["wy"], g["wz"]), omega_s0=g["ws"],
                alpha0=g["alpha"], alpha_dot0=g["alpha_dot"], epsilon=b.epsilon,
                c_y=g["c_y"], name=f"{spec.name}_sample_{sample}")


def require_robust(spec: DesignSpec) -> None:
    """Refuse a spec of another method where a robust search is asked for."""
    if spec.method != "robust":
        raise DualspinError(f"spec {spec.name!r} has method {spec.method!r}, not robust")

def closed_form_samples(spec: DesignSpec, design: dict[str, float]) -> dict[str, np.ndarray]:
    """The closed form's measures on the confirmation's samples of one design (beside the
    full equations' in the report's histograms)."""
    draws = draw(spec, spec.confirm_samples, CONFIRM) or None
    P = points(spec, {k: np.array([v]) for k, v in design.items()}, draws)
    ev = evaluate(spec, P)
    return {k: np.asarray(v)[0] for k, v in ev.items()}


def confirm_chunk(spec: DesignSpec, result: dict, i: int, n: int, rtol: float = 1e-10,
                  atol: float = 1e-12, threads: int | None = None) -> dict[str, np.ndarray]:
    """Chunk i of n (1-based) of the confirmation: its share of the samples of every chosen
    design (round-robin by contiguous slices), as columns with ``design`` naming it."""
    if not (isinstance(i, int) and isinstance(n, int) and 1 <= i <= n):
        raise ParameterError("chunk", f"must satisfy 1 <= i <= n, got {i} of {n}")
    bounds = np.linspace(0, spec.confirm_samples, n + 1).round().astype(int)
    first, last = int(bounds[i - 1]), int(bounds[i])
    cols: dict[str, list] = {}
    for label, row in chosen(result).items():
        if last <= first:
            break
        out = confirm_samples(spec, row["variables"], first, last, rtol, atol, threads)
        out["design"] = np.full(last - first, label, dtype=object)
        for k, v in out.items():
            cols.setdefault(k, []).append(v)
    return {k: np.concatenate(v) for k, v in cols.items()}


def confirmation(spec: DesignSpec, result: dict, samples: dict[str, np.ndarray]) -> dict:
    """Add ``confirmation`` (per chosen design: :func:`judge` of its samples) to result."""
    conf = {}
    labels = np.asarray(samples.get("design", np.array([], dtype=object)))
    for label, row in chosen(result).items():
        sel = labels == label
        sub = {k: np.asarray(v)[sel] for k, v in samples.items()}
        if sel.sum() != spec.confirm_samples:
            raise DualspinError(f"confirmation of {label!r} has {int(sel.sum())} samples, "
                                f"expected {spec.confirm_samples}")
        order = np.argsort(sub["sample"])
        sub = {k: v[order] for k, v in sub.items()}
        conf[label] = {"variables": row["variables"], **judge(spec, row, sub)}
    result["confirmation"] = conf
    return result
