"""A case: the spacecraft, its tip mass, the initial state and the scaling parameter.

A case is a YAML file of this shape (SI units):

.. code-block:: yaml

    spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}  # kg m^2, N m/rad, m
    # optional in spacecraft: c_y: 0.0, the beam's torsional damping [N m s/rad]
    tip:
      inertia: [26.5, 21.2, 21.2]     # Ix, Iy, Iz about the tip's centre of mass, kg m^2
      # or instead: shape: {k1: 0.0, k2: -0.25, mass: 20.0, density: 100.0, model: box}
    initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}  # rad/s, rad
    epsilon: 0.01
    rotor_torque: 0.0                 # N m, the T~ of Eq 10, or {value: 5.0, until: 300.0}
                                      # (constant while t < until [s], then 0)

``A`` and ``C`` are the satellite's principal inertias [Is] = diag(A, A, C) including the
tip (undeformed) but not the rotor about its spin axis (Eq 4); ``I_r`` is the rotor's
axial inertia; ``K_y = JG/L`` the torsional stiffness (Eq 6); ``L`` the beam length (it
does not enter the equations of motion: the beam is massless and Eq 6 is exact).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

from dualspin.errors import OutOfRange, ParameterError, is_number, quote
from dualspin.io import parse_yaml, read_yaml
from dualspin.model.shapes import MODEL_NAMES, shape_k, tip_inertia, triangle_violations

_TOP = {"name", "spacecraft", "tip", "initial", "epsilon", "rotor_torque"}
_SPACECRAFT = ("A", "C", "I_r", "K_y", "L")
_DAMPING = "c_y"  # optional spacecraft key
_TORQUE = {"value", "until"}
_SHAPE = {"k1", "k2", "mass", "density", "model"}
_INITIAL = {"omega", "omega_s", "alpha", "alpha_dot"}
EPSILON_RANGE = (1e-6, 1.0)  # accepted epsilon; any value in it gives the same physics


def _number(value, key: str, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, OutOfRange) or (is_number(value) and isinstance(value, int)
                                         and abs(value) > sys.float_info.max):
        raise ParameterError(key, f"{quote(str(value))} is out of the floating-point range "
                             f"({sys.float_info.min:.3g} to {sys.float_info.max:.3g})")
    if not is_number(value):
        raise ParameterError(key, f"must be a number, got {type(value).__name__} {quote(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(key, f"must be finite, got {v}")
    if positive and not v > 0:
        raise ParameterError(key, f"must be > 0, got {v}")
    if nonneg and v < 0:
        raise ParameterError(key, f"must be >= 0, got {v}")
    return v


def _mapping(value, key: str, allowed: set[str], required: set[str]) -> dict:
    """A mapping with only ``allowed`` and all ``required`` keys; ``key`` "" is the top level."""
    if not isinstance(value, dict):
        what = "an empty document" if value is None else type(value).__name__
        raise ParameterError(key or "case", f"must be a mapping of keys, got {what}")
    prefix = f"{key}." if key else ""
    unknown = sorted(map(str, set(value) - allowed))
    if unknown:
        name = unknown[0]
        if len(name) > 40 or not (name.isprintable() and name.strip()):
            name = quote(name)
        raise ParameterError(prefix + name, f"unknown key (allowed: {sorted(allowed)})")
    missing = sorted(required - set(value))
    if missing:
        raise ParameterError(prefix + missing[0], "missing required key")
    return value


def _name(value) -> str:
    """The case's name: a printable one-line string of at most 100 characters."""
    if is_number(value):
        value = str(value)
    if not (isinstance(value, str) and 0 < len(value) <= 100 and value.isprintable()):
        raise ParameterError("name", f"must be a printable string of 1 to 100 characters, got "
                             f"{quote(value)}")
    return value


def _epsilon(value) -> float:
    """epsilon of Eq 14, within :data:`EPSILON_RANGE`."""
    eps = _number(value, "epsilon", positive=True)
    lo, hi = EPSILON_RANGE
    if not lo <= eps <= hi:
        raise ParameterError(
            "epsilon",
            f"must be in [{lo:g}, {hi:g}], got {eps:g} (epsilon is a bookkeeping parameter of "
            "Eq 14: physical results do not depend on it; the small parameter is the tip's "
            "inertia over A, so choose epsilon near Iy/A)",
        )
    return eps


def _rotor_torque(value) -> tuple[float, float]:
    """(T~, until) from ``rotor_torque: T`` or ``rotor_torque: {value: T, until: t}``."""
    if not isinstance(value, dict):
        return _number(value, "rotor_torque"), math.inf
    m = _mapping(value, "rotor_torque", _TORQUE, {"value"})
    until = _number(m["until"], "rotor_torque.until", positive=True) if "until" in m else math.inf
    return _number(m["value"], "rotor_torque.value"), until


def _vector3(value, key: str, positive: bool = False) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise ParameterError(key, f"must be a list of 3 numbers, got {quote(value)}")
    return tuple(_number(v, f"{key}[{i}]", positive=positive) for i, v in enumerate(value))


@dataclass(frozen=True)
class TipShape:
    """Shape description of the tip mass (Eq 61 plus mass, density and a shape model).

    Attributes
    ----------
    k1, k2 : float
        The shape parameters of Eq 61, :math:`|k_1|, |k_2| < 1`.
    mass : float
        The tip's mass [kg].
    density : float
        Its density [kg/m³].
    model : str
        The solid the inertias are computed for (``box``, ... see
        :data:`dualspin.model.shapes.MODEL_NAMES`).
    """

    k1: float
    k2: float
    mass: float
    density: float
    model: str = "box"


@dataclass(frozen=True)
class Case:
    """All dimensional inputs of one simulation (SI units).

    Read one from a YAML file with :func:`load_case` or build it from a parsed mapping with
    :meth:`Case.from_dict`; both validate every key (see the module docstring for the file's
    shape). A case is immutable.

    Attributes
    ----------
    A, C : float
        Principal inertias [kg m²] of the satellite, [Is] = diag(A, A, C) (Eq 4), including
        the undeformed tip but not the rotor's axial inertia.
    I_r : float
        The rotor's axial inertia [kg m²].
    K_y : float
        Torsional stiffness of the beam, K_y = JG/L [N m/rad] (Eq 6).
    L : float
        Beam length [m] (does not enter the equations of motion).
    Ix, Iy, Iz : float
        The tip's principal inertias about its centre of mass [kg m²].
    omega0 : tuple of float
        Initial platform rates (ωx, ωy, ωz) [rad/s].
    omega_s0 : float
        Initial rotor rate relative to the platform, ωs [rad/s].
    alpha0, alpha_dot0 : float
        Initial beam twist α [rad] and twist rate α̇ [rad/s].
    epsilon : float
        The bookkeeping parameter ε of Eq 14, in :data:`EPSILON_RANGE`.
    rotor_torque : float
        Motor torque T̃ on the rotor [N m] (Eq 10), applied while t < `torque_until`.
    torque_until : float
        Time [s] at which the rotor torque stops (``inf``: never).
    c_y : float
        Torsional damping of the beam [N m s/rad] (0: undamped, as in the paper).
    name : str
        The case's name (the file's stem unless the file sets ``name``).
    shape : TipShape or None
        The tip's shape (Eq 61) when the case gave one instead of inertias.

    Examples
    --------
    >>> from dualspin import load_case
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> case.A, case.Iy, case.K_y
    (600.0, 21.2, 523.0)
    >>> [round(k, 3) for k in case.k]  # (k1, k2) of Eq 61
    [0.0, -0.25]
    """

    A: float
    C: float
    I_r: float
    K_y: float
    L: float
    Ix: float
    Iy: float
    Iz: float
    omega0: tuple[float, float, float]
    omega_s0: float
    alpha0: float
    alpha_dot0: float
    epsilon: float = 0.01
    rotor_torque: float = 0.0
    torque_until: float = math.inf  # [s]; the torque is 0 from then on
    c_y: float = 0.0  # the beam's torsional damping [N m s/rad]
    name: str = "case"
    shape: TipShape | None = field(default=None, compare=False)

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict, name: str = "case") -> Case:
        """Validate a parsed case mapping and build the case.

        Parameters
        ----------
        data : dict
            The case as parsed from YAML (keys ``spacecraft``, ``tip``, ``initial``,
            ``epsilon``, optional ``rotor_torque`` and ``name``; SI units).
        name : str, optional
            The case's name when ``data`` has no ``name``.

        Returns
        -------
        Case

        Raises
        ------
        ParameterError
            Naming the offending key (``tip.shape.k1``, ``initial.omega[2]``, ...) and why.
        """
        data = _mapping(data, "", _TOP, {"spacecraft", "tip", "initial", "epsilon"})
        sc = _mapping(data["spacecraft"], "spacecraft", {*_SPACECRAFT, _DAMPING},
                      set(_SPACECRAFT))
        vals = {k: _number(sc[k], f"spacecraft.{k}", positive=True) for k in _SPACECRAFT}
        vals[_DAMPING] = _number(sc.get(_DAMPING, 0.0), f"spacecraft.{_DAMPING}", nonneg=True)
        torque, until = _rotor_torque(data.get("rotor_torque", 0.0))
        tip = _mapping(data["tip"], "tip", {"inertia", "shape"}, set())
        if ("inertia" in tip) == ("shape" in tip):
            raise ParameterError("tip", "give exactly one of 'inertia' or 'shape'")
        shape = None
        if "inertia" in tip:
            ix, iy, iz = _vector3(tip["inertia"], "tip.inertia", positive=True)
        else:
            s = _mapping(tip["shape"], "tip.shape", _SHAPE, {"k1", "k2", "mass", "density"})
            model = s.get("model", "box")
            if model not in MODEL_NAMES:
                raise ParameterError(
                    "tip.shape.model",
                    f"unknown shape model {quote(model)}; choose one of {MODEL_NAMES}"
                )
            k1 = _number(s["k1"], "tip.shape.k1")
            k2 = _number(s["k2"], "tip.shape.k2")
            for key, k in (("k1", k1), ("k2", k2)):
                if abs(k) >= 1.0:
                    raise ParameterError(
                        f"tip.shape.{key}", f"must satisfy |{key}| < 1 to be realisable, got {k}"
                    )
            shape = TipShape(
                k1,
                k2,
                _number(s["mass"], "tip.shape.mass", positive=True),
                _number(s["density"], "tip.shape.density", positive=True),
                model,
            )
            ix, iy, iz = (float(v) for v in tip_inertia(k1, k2, shape.mass, shape.density, model))
        ini = _mapping(data["initial"], "initial", _INITIAL, {"omega", "omega_s", "alpha"})
        eps = _epsilon(data["epsilon"])
        case = cls(
            **vals,
            Ix=ix,
            Iy=iy,
            Iz=iz,
            omega0=_vector3(ini["omega"], "initial.omega"),
            omega_s0=_number(ini["omega_s"], "initial.omega_s"),
            alpha0=_number(ini["alpha"], "initial.alpha"),
            alpha_dot0=_number(ini.get("alpha_dot", 0.0), "initial.alpha_dot"),
            epsilon=eps,
            rotor_torque=torque,
            torque_until=until,
            name=_name(data.get("name", name)),
            shape=shape,
        )
        case._check_consistency()
        return case

    def _check_consistency(self) -> None:
        if self.Iy >= self.A:
            raise ParameterError("tip.inertia[1]", f"Iy = {self.Iy} must be < A = {self.A}")
        if self.Ix >= self.A:
            raise ParameterError("tip.inertia[0]", f"Ix = {self.Ix} must be < A = {self.A}")
        if self.Iz >= self.C:
            raise ParameterError("tip.inertia[2]", f"Iz = {self.Iz} must be < C = {self.C}")
        if self.I_r * (self.omega_s0 + self.omega0[2]) == 0.0:
            raise ParameterError(
                "initial.omega_s",
                "the rotor's inertial rate omega_s + omega_z must not be 0 "
                "(omega_z' of Eq 14 would vanish)",
            )

    def to_dict(self) -> dict:
        """The case as a YAML-ready mapping (tip inertias explicit, SI units).

        Returns
        -------
        dict
            A mapping that :meth:`from_dict` reads back into an equal case.
        """
        return {
            "name": self.name,
            "spacecraft": {k: getattr(self, k) for k in (*_SPACECRAFT, _DAMPING)},
            "tip": {"inertia": [self.Ix, self.Iy, self.Iz]},
            "initial": {
                "omega": list(self.omega0),
                "omega_s": self.omega_s0,
                "alpha": self.alpha0,
                "alpha_dot": self.alpha_dot0,
            },
            "epsilon": self.epsilon,
            "rotor_torque": self.rotor_torque if math.isinf(self.torque_until)
            else {"value": self.rotor_torque, "until": self.torque_until},
        }

    def with_tip(self, Ix: float, Iy: float, Iz: float) -> Case:
        """The same case with other tip inertias.

        Parameters
        ----------
        Ix, Iy, Iz : float
            The tip's principal inertias about its centre of mass [kg m²].

        Returns
        -------
        Case
            A new case (its ``shape`` is dropped).
        """
        return replace(self, Ix=Ix, Iy=Iy, Iz=Iz, shape=None)

    # -- derived ------------------------------------------------------------------------
    @property
    def k(self) -> tuple[float, float]:
        """The tip's shape parameters (k1, k2) of Eq 61, from its inertias."""
        return shape_k((self.Ix, self.Iy, self.Iz))

    def warnings(self) -> list[str]:
        """Physical-realisability warnings (rigid-body triangle inequalities).

        Checked for the tip about its centre of mass, and for the rest of the satellite
        (hub, rotor, tip point mass) about the system centre of mass, whose inertia is
        diag(A - Ix, A - Iy, C + I_r - Iz): the rotor's axial inertia I_r is not in C.

        Returns
        -------
        list of str
            One sentence per violated or borderline inequality (empty when realisable).
        """
        out = triangle_violations((self.Ix, self.Iy, self.Iz), "tip")
        out += triangle_violations(
            (self.A - self.Ix, self.A - self.Iy, self.C + self.I_r - self.Iz),
            "hub + rotor (satellite without the tip's own inertia)",
        )
        out += triangle_violations(
            (self.A, self.A, self.C + self.I_r), "whole satellite diag(A, A, C + I_r)"
        )
        return out


def parse_case_text(data: bytes, source: str):
    """Parse case or design-spec YAML 1.2 text: :func:`dualspin.io.parse_yaml` (duplicate
    keys refused, aliases bounded, errors one line naming ``source:line:column``).

    Reading a file, prefer :func:`dualspin.io.read_yaml`, which also bounds the read and
    refuses FIFOs and devices.
    """
    return parse_yaml(data, source)


def load_case(path: str | Path) -> Case:
    """Read and validate a case YAML file.

    Parameters
    ----------
    path : str or pathlib.Path
        A YAML 1.2 case file (see the module docstring for its keys; SI units), read by the
        bounded loader :func:`dualspin.io.read_yaml`.

    Returns
    -------
    Case
        The validated case, named after the file's stem unless it sets ``name``.

    Raises
    ------
    ParameterError
        When the file cannot be read or parsed, or a key is missing, unknown or out of range;
        the message names the key (``tip.shape.k1: must satisfy |k1| < 1 ...``).

    Examples
    --------
    >>> from dualspin import load_case
    >>> case = load_case("config/cases/paper_eq63.yaml")  # Eq 62 with Eq 63's tip
    >>> case.name, case.omega0, case.omega_s0
    ('paper_eq63', (0.1, 0.0, 0.15), 50.0)
    """
    return Case.from_dict(read_yaml(path), name=Path(path).stem)
