"""Pointing accuracy: nutation of the platform spin axis about the angular momentum.

The system is torque free, so the angular momentum H is fixed in inertial space; pointing
is measured against it. In platform axes (:func:`dualspin.model.eom.angular_momentum`)

    H = J(alpha) omega + I_r (omega_s + omega_z) k + Iy alpha_dot j.

Definitions used throughout (all angles in radians unless a name ends in ``_deg``):

* nutation angle theta: the angle between the platform z axis and H,
  cos theta = H_z / |H|. Computed from H in platform axes, it needs only the rates and
  alpha; computed from the attitude quaternion, it is the angle between R(q) z_hat and the
  inertial H(0) (:func:`nutation_from_quaternion`). The two agree to integration accuracy.
* pointing error of a payload boresight b (a unit vector fixed in platform axes): the
  cone-angle error delta = angle(b, H) - angle(b, z_hat). The nominal (nutation-free)
  motion of a dual-spin satellite is a steady spin about z_hat = H/|H|, in which b keeps
  the constant angle angle(b, z_hat) to H and sweeps a cone about it; delta is how far the
  boresight leaves that nominal cone. It is signed (> 0: b farther from H than nominal),
  equals theta for b = z_hat, and |delta| <= theta for every b (triangle inequality on the
  sphere), so theta is the worst case over all boresights.

Rigid limit (tip frozen, alpha = 0; inertia diag(A, A, C) without the rotor's axial part):
H = (A omega_x, A omega_y, C omega_z + I_r (omega_s + omega_z)); omega_z, omega_s and
omega_t = |(omega_x, omega_y)| are constant, and so is

    tan theta = A omega_t / (C omega_z + I_r (omega_s + omega_z))    (:func:`rigid_nutation_angle`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from dualspin.errors import ParameterError
from dualspin.model import eom
from dualspin.model.integrate import QUAT_COLUMNS, STATE_COLUMNS
from dualspin.model.parameters import Case
from dualspin.model.scaling import from_barred

if TYPE_CHECKING:  # pandas is imported where used, so the command line starts fast
    import pandas as pd

DEFAULT_BORESIGHT = (1.0, 0.0, 0.0)  # a payload looking along platform x, normal to the spin axis


def _rows(data, columns: Sequence[str], what: str) -> np.ndarray:
    """Rows of a DataFrame (by column name) or of an array (first axis) as floats."""
    import pandas as pd

    if isinstance(data, pd.DataFrame):
        missing = [c for c in columns if c not in data.columns]
        if missing:
            raise ParameterError(what, f"trajectory table lacks columns {missing}")
        return np.stack([data[c].to_numpy(dtype=float) for c in columns])
    arr = np.asarray(data, dtype=float)
    if arr.ndim < 1 or arr.shape[0] < len(columns):
        raise ParameterError(what, f"needs {len(columns)} rows {tuple(columns)}, got shape "
                             f"{arr.shape}")
    return arr[: len(columns)]


def _angle(a, b) -> np.ndarray:
    """Angle between vectors a, b (3, ...), robust near 0 and pi (atan2 of |a x b|, a . b)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if b.ndim < a.ndim:
        b = b.reshape(b.shape + (1,) * (a.ndim - b.ndim))
    cross = np.cross(a, b, axis=0)
    return np.arctan2(np.sqrt(np.sum(cross**2, axis=0)), np.sum(a * b, axis=0))


def _unit_vector(v, key: str) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ParameterError(key, f"must be 3 finite numbers, got {v.tolist()}")
    scale = float(np.max(np.abs(v)))  # first, so that the norm of 1e308s does not overflow
    if scale == 0.0:
        raise ParameterError(key, "must not be the zero vector")
    v = v / scale
    return v / float(np.linalg.norm(v))


def angular_momentum_body(data, case: Case) -> np.ndarray:
    """H in platform axes [kg m^2/s], shape (3, N).

    ``data`` is a trajectory table (columns omega_x, omega_y, omega_z, omega_s, alpha,
    alpha_dot) or an array whose first six rows are those states.
    """
    return eom.angular_momentum(_rows(data, STATE_COLUMNS, "data"), eom.Params.of(case))


def angular_momentum_inertial(data, case: Case) -> np.ndarray:
    """H in inertial axes, R(q) H_body, shape (3, N); constant for the exact motion.

    ``data`` is a table from ``simulate(..., attitude=True)`` or a (10, N) state array
    (six states, then the quaternion x, y, z, w, platform -> inertial).
    """
    import pandas as pd

    if isinstance(data, pd.DataFrame):
        q = _rows(data, QUAT_COLUMNS, "data")
    else:
        arr = np.asarray(data, dtype=float)
        if arr.shape[0] < 10:
            raise ParameterError("data", f"needs the quaternion in rows 6:10, got shape "
                                 f"{arr.shape}")
        q = arr[6:10]
    return eom.quat_rotate(q, angular_momentum_body(data, case))


def nutation_angle(H_body) -> np.ndarray:
    """theta: angle between the platform z axis and H, cos theta = H_z / |H| [rad]."""
    return _angle(np.asarray(H_body, dtype=float), np.array([0.0, 0.0, 1.0]))


def pointing_error(H_body, boresight=DEFAULT_BORESIGHT) -> np.ndarray:
    """Cone-angle error of a platform-fixed boresight b: angle(b, H) - angle(b, z_hat) [rad].

    See the module docstring: the nominal motion is a steady spin about z_hat = H/|H|, in
    which b stays at angle(b, z_hat) from H; the error is signed and bounded by the
    nutation angle, which it equals for b = z_hat. ``boresight`` need not be normalised.
    """
    b = _unit_vector(boresight, "boresight")
    nominal = float(np.arccos(np.clip(b[2], -1.0, 1.0)))
    return _angle(np.asarray(H_body, dtype=float), b) - nominal


def nutation_from_quaternion(q, H_inertial0) -> np.ndarray:
    """Angle between the inertial platform z axis R(q) z_hat and H_inertial(0) [rad].

    ``q`` is (4, N) xyzw (platform -> inertial) or a table with columns q_x..q_w.
    """
    q = _rows(q, QUAT_COLUMNS, "q")
    z = eom.quat_rotate(q, np.broadcast_to([[0.0], [0.0], [1.0]], (3, q.shape[1])))
    return _angle(z, _unit_vector(H_inertial0, "H_inertial0"))


def rigid_nutation_angle(case: Case) -> float:
    """Nutation angle of the rigid satellite (tip frozen, inertia diag(A, A, C)) [rad].

    tan theta = A omega_t / (C omega_z + I_r (omega_s + omega_z)) from the case's initial
    state, omega_t = |(omega_x, omega_y)|; constant in time for the rigid body.
    """
    wx, wy, wz = case.omega0
    return float(np.arctan2(case.A * np.hypot(wx, wy),
                            case.C * wz + case.I_r * (case.omega_s0 + wz)))


def nutation_from_barred(case: Case, wx_bar, wy_bar, wz_bar, alpha_bar,
                         alpha_bar_prime) -> np.ndarray:
    """Nutation angle [rad] of a barred (e.g. KBM, Eqs 27-30) solution.

    The barred rates are made dimensional with Eq 14 (:func:`dualspin.model.scaling.from_barred`);
    the rotor enters through its constant inertial momentum I_r (omega_s + omega_z) =
    A omega_z' (Eq 20, free rotor). H also contains Iy alpha_dot j, which in barred form is
    of the same order as omega_bar_y, so ``alpha_bar_prime`` = d alpha_bar / d tau is
    required; for the KBM solution the caller gets it analytically by differentiating
    Eq 30 (with the phase rates of Eqs 32-33).
    """
    if case.rotor_torque != 0.0:
        raise ParameterError("rotor_torque", "the barred solution assumes a free rotor "
                             f"(T~ = 0, Eq 20), got {case.rotor_torque}")
    wx, wy, wz, a, ap = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (
        wx_bar, wy_bar, wz_bar, alpha_bar, alpha_bar_prime)))
    ws_bar = case.A / case.I_r - case.epsilon * wz  # Eq 20: omega_s_bar + eps omega_z_bar
    _, state = from_barred(case, np.zeros_like(wx), np.stack([wx, wy, wz, ws_bar, a, ap]))
    return nutation_angle(eom.angular_momentum(state, eom.Params.of(case)))


def add_pointing_columns(df: pd.DataFrame, case: Case,
                         boresight=DEFAULT_BORESIGHT) -> pd.DataFrame:
    """Copy of a ``simulate`` table with ``nutation_deg`` and ``pointing_deg`` added.

    ``pointing_deg`` is :func:`pointing_error` of ``boresight`` (default: platform x).
    """
    H = angular_momentum_body(df, case)
    out = df.copy()
    out["nutation_deg"] = np.degrees(nutation_angle(H))
    out["pointing_deg"] = np.degrees(pointing_error(H, boresight))
    return out



def least_nutation_on_cut(nut_df: pd.DataFrame, case: Case, shape_model: str,
                          variant: str) -> dict:
    """The design point of the peak-nutation map: its least value along the line k1 = 0.

    Parameters
    ----------
    nut_df : pandas.DataFrame
        The closed form's peak-nutation map (:func:`dualspin.analysis.sweep.nutation_map`):
        columns k1, k2, shape_model, variant, peak_nutation_deg [deg], flags ('' = valid).
    case : Case
        The craft of the map; gives the rigid-tip nutation angle for comparison.
    shape_model, variant : str
        The map's tip shape model and KBM variant to read.

    Returns
    -------
    dict
        ``minimum`` (k1, k2 and peak_nutation_deg [deg] of the least valid value on the grid
        column nearest k1 = 0), ``local_minima_k2`` (interior local minima along that
        column, :func:`dualspin.analysis.curves.local_minima`), ``k2_range`` (the grid's k2
        span: a least value on its edge is not a minimum), ``theta_rigid_deg`` (the rigid
        tip's constant nutation angle [deg], :func:`rigid_nutation_angle`), shape_model and
        variant.
    """
    from dualspin.analysis import curves

    for col in ("k1", "k2", "shape_model", "variant", "peak_nutation_deg", "flags"):
        if col not in nut_df.columns:
            raise ParameterError(f"nut_df.{col}", "missing column of the peak-nutation map")
    sel = nut_df[(nut_df["shape_model"] == shape_model) & (nut_df["variant"] == variant)]
    if sel.empty:
        raise ParameterError("nut_df", f"no rows for shape_model {shape_model!r}, "
                             f"variant {variant!r}")
    k1 = np.unique(sel["k1"].to_numpy(dtype=float))
    k1_cut = float(k1[int(np.argmin(np.abs(k1)))])
    line = sel[sel["k1"] == k1_cut].sort_values("k2")
    z = np.where(line["flags"].astype(str).to_numpy() == "",
                 line["peak_nutation_deg"].to_numpy(dtype=float), np.nan)
    if not np.isfinite(z).any():
        raise ParameterError("nut_df", f"no valid peak nutation along k1 = {k1_cut:g}")
    k2 = line["k2"].to_numpy(dtype=float)
    j = int(np.nanargmin(z))
    return {
        "shape_model": shape_model,
        "variant": variant,
        "minimum": {"k1": k1_cut, "k2": float(k2[j]), "peak_nutation_deg": float(z[j])},
        "local_minima_k2": [float(k2[i]) for i in curves.local_minima(z)],
        "k2_range": [float(sel["k2"].min()), float(sel["k2"].max())],
        "theta_rigid_deg": float(np.degrees(rigid_nutation_angle(case))),
    }
