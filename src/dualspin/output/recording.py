"""Rerun recordings: one ``.rrd`` per case, solutions overlaid as in Figs 5-8.

Timelines. Rerun timelines are integer sequences, durations or timestamps; there is no
plain float timeline. Every series is logged on two duration timelines:

* ``tau``: the nondimensional time of Eq 14, stored as a duration with 1 s <-> 1 unit of
  tau (the viewer labels it in seconds: read "12.5s" as tau = 12.5);
* ``t``: the physical time in seconds (t = tau / omega_z').

Durations are stored in integer nanoseconds, so times read back to 1e-9 (tau units or s).

Entities (the numerical solution is the reference; overlays are barred solutions on the
same tau grid, named e.g. kbm_derived, kbm_printed, kbm_improved, unperturbed):

* ``/omega_bar/{x,y,z}/<solution>``, ``/alpha_bar/<solution>``: barred states (Eqs 27-30),
  ``<solution>`` = ``numerical`` or an overlay name;
* ``/error/omega_bar/{x,y,z}/<overlay>``, ``/error/alpha_bar/<overlay>``: overlay minus
  numerical (or the caller's own error tables);
* ``/state/{omega_x,omega_y,omega_z,omega_s,alpha,alpha_dot}``: SI states;
* ``/invariants/{H_norm,energy}`` and ``/invariants/relative_drift/{H_norm,energy}``
  (:math:`(v - v_0) / |v_0|`);
* ``/pointing/nutation_deg`` (always; from the rates, :mod:`dualspin.analysis.pointing`),
  ``/pointing/pointing_deg`` (if the table has it), ``/pointing/footprint``: the platform
  z axis around H in an azimuthal-equidistant map, degrees (3-D recordings only);
* ``/world/...``: the 3-D spacecraft (platform, spinning rotor, beam along +y, tip
  twisting by alpha, body axes), the constant inertial H arrow and the trace of the platform
  z axis tip (the nutation cone; at the paper's 0.3 degrees it is small: zoom in, or use
  the footprint view).
* properties: ``case`` (SI inputs, gamma, omega_z'), ``barred`` (Eq 14 values and initial
  state), ``software`` (dualspin and rerun-sdk versions), plus the caller's.

Opening a recording (README text, see :data:`OPEN_INSTRUCTIONS`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
from scipy.integrate import cumulative_trapezoid

import dualspin
from dualspin.analysis import pointing
from dualspin.errors import DualspinError, ParameterError, missing_extra
from dualspin.io import atomic_path
from dualspin.model import eom
from dualspin.model.integrate import BARRED_COLUMNS, COLUMNS, QUAT_COLUMNS, STATE_COLUMNS
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial
from dualspin.output.solutions import SOLUTIONS

try:
    import rerun as rr
    import rerun.blueprint as rrb
    from rerun.chunk import RrdReader
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "rerun") from None

OPEN_INSTRUCTIONS = """\
The `.rrd` recordings are written with rerun-sdk 0.41.0 and open in the Rerun Viewer 0.41
(a viewer reads its own and the previous minor version; `rerun rrd migrate` upgrades a
file one step). The viewer ships with the Python package, so in the project environment:

    .venv/bin/rerun FILE.rrd                  # native viewer; needs a display

On a machine without a display, serve the web viewer instead and open the URL it prints:

    .venv/bin/rerun --web-viewer --bind 127.0.0.1 FILE.rrd

It serves the page on port 9090 (`--web-viewer-port`) and the data over gRPC on port 9876
(`--port`); from another machine forward both, `ssh -L 9090:127.0.0.1:9090 -L
9876:127.0.0.1:9876 host`, then browse to the printed http://127.0.0.1:9090 URL. Or copy
the file to a machine with `pip install rerun-sdk==0.41.0` and run `rerun FILE.rrd`.
From Python, `dualspin.output.recording.view("FILE.rrd")` starts the native viewer, or explains
the above when there is no display. `rerun rrd verify FILE.rrd` and `rerun rrd stats
FILE.rrd` check a file without any viewer. In the viewer the `tau` timeline is labelled
in seconds: 1 s on it is one unit of the nondimensional time tau; `t` is physical time.
"""

BARRED_ENTITIES = (  # (entity path, trajectory column, label)
    ("omega_bar/x", "wx_bar", "ω̄x"),
    ("omega_bar/y", "wy_bar", "ω̄y"),
    ("omega_bar/z", "wz_bar", "ω̄z"),
    ("alpha_bar", "alpha_bar", "ᾱ"),
)
OVERLAY_COLUMNS = ("tau", *BARRED_COLUMNS)
OVERLAY_PREFIX = "kbm_"  # overlay names: kbm_<variant> or a solution name of SOLUTIONS
EXTRA_COLOURS = ((255, 127, 14), (140, 86, 75), (227, 119, 194), (127, 127, 127))
_NAME = re.compile(r"[a-z][a-z0-9_]*\Z")
SPAWN_PORT = 9876  # gRPC port of a viewer started with Live(spawn=True)
_TAU_TOL = 1e-9  # overlay grids must match the trajectory's tau to this (absolute)

# 3-D scene (visual sizes in metres; only the beam length L comes from the case)
PLATFORM_HALF = (0.6, 0.6, 0.5)
ROTOR_RADIUS, ROTOR_LENGTH = 0.45, 0.25
TIP_HALF_MAX = 0.35
AXIS_LENGTH, SPIN_AXIS_LENGTH, H_LENGTH = 1.2, 2.0, 2.6


def _series_view(**kwargs) -> rrb.TimeSeriesView:
    """A time-series view whose x axis shows the whole run (Rerun's default is a window
    around the time cursor)."""
    whole = rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                          end=rrb.TimeRangeBoundary.infinite())
    return rrb.TimeSeriesView(axis_x=rrb.TimeAxis(view_range=whole), **kwargs)


def default_blueprint(with_errors: bool = True, with_3d: bool = True,
                      with_pointing_error: bool = False):
    """The default layout of a recording (a Rerun blueprint).

    Time series (solutions over errors) beside the 3-D view, then an invariants/pointing tab
    and a dimensional-state tab; time panel on ``tau``.

    Parameters
    ----------
    with_errors : bool, optional
        An error panel under each solution panel.
    with_3d : bool, optional
        The 3-D spacecraft view.
    with_pointing_error : bool, optional
        A panel for ``/pointing/pointing_deg``.

    Returns
    -------
    rerun.blueprint.Blueprint
    """
    columns = []
    for path, _, label in BARRED_ENTITIES:
        views = [_series_view(origin=f"/{path}", name=label)]
        if with_errors:
            views.append(_series_view(origin=f"/error/{path}", name=f"{label} − numerical"))
        columns.append(rrb.Vertical(*views))
    series = rrb.Grid(*columns, grid_columns=2)
    if with_3d:
        solutions = rrb.Horizontal(series, rrb.Spatial3DView(origin="/world", name="spacecraft"),
                                   column_shares=[3, 2], name="solutions")
    else:
        solutions = rrb.Horizontal(series, name="solutions")
    pointing_views = ["+ /pointing/nutation_deg"]
    if with_pointing_error:
        pointing_views.append("+ /pointing/pointing_deg")
    checks = [
        _series_view(origin="/invariants/relative_drift", name="invariant drift"),
        _series_view(origin="/invariants", contents=["+ /invariants/H_norm"], name="|H|"),
        _series_view(origin="/invariants", contents=["+ /invariants/energy"],
                           name="T + V"),
        _series_view(origin="/pointing", contents=pointing_views, name="pointing [deg]"),
    ]
    if with_3d:
        checks.append(rrb.Spatial2DView(origin="/pointing/footprint",
                                        name="spin axis around H [deg]"))
    state = [_series_view(origin=f"/state/{s}", name=s) for s in STATE_COLUMNS]
    return rrb.Blueprint(
        rrb.Tabs(solutions, rrb.Grid(*checks, grid_columns=2, name="invariants & pointing"),
                 rrb.Grid(*state, grid_columns=3, name="state (SI)"),
                 rrb.TextDocumentView(origin="/about", name="about")),
        rrb.TimePanel(timeline="tau"),
        collapse_panels=False,
    )


# -- validation -------------------------------------------------------------------------
def _check_table(df, columns, key: str) -> None:
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(key, f"must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ParameterError(key, f"lacks columns {missing}")
    for c in columns:
        if not np.all(np.isfinite(df[c].to_numpy(dtype=float))):
            raise ParameterError(f"{key}.{c}", "contains NaN or inf")


def _check_solutions(tables, traj, key: str) -> dict[str, pd.DataFrame]:
    if tables is None:
        return {}
    if not isinstance(tables, Mapping):
        raise ParameterError(key, f"must map solution names to DataFrames, got "
                             f"{type(tables).__name__}")
    tau = traj["tau"].to_numpy(dtype=float)
    out = {}
    for name, df in tables.items():
        k = f"{key}.{name}"
        if not isinstance(name, str) or not _NAME.match(name) or name == "numerical":
            raise ParameterError(k, "solution names are lower-case identifiers other than "
                                 "'numerical' (e.g. kbm_derived)")
        _check_table(df, OVERLAY_COLUMNS, k)
        other = df["tau"].to_numpy(dtype=float)
        if other.shape != tau.shape or np.max(np.abs(other - tau)) > _TAU_TOL:
            raise ParameterError(f"{k}.tau", f"must be the trajectory's tau grid ({len(tau)} "
                                 f"points, {tau[0]}..{tau[-1]})")
        out[name] = df
    return out


def _check_properties(properties) -> dict[str, dict]:
    if properties is None:
        return {}
    if not isinstance(properties, Mapping):
        raise ParameterError("properties", "must map property names to mappings of values")
    out = {}
    for name, values in properties.items():
        if not isinstance(name, str) or not _NAME.match(name) or name in ("case", "barred"):
            raise ParameterError(f"properties.{name}", "property names are lower-case "
                                 "identifiers other than 'case' and 'barred'")
        if not isinstance(values, Mapping) or not values:
            raise ParameterError(f"properties.{name}", "must be a non-empty mapping")
        for k, v in values.items():
            ok = isinstance(v, str | bool | int | float) or (
                isinstance(v, list | tuple) and all(isinstance(x, int | float) for x in v))
            if not ok or not isinstance(k, str):
                raise ParameterError(f"properties.{name}.{k}", "values must be strings, "
                                     f"numbers or lists of numbers, got {v!r}")
        out[name] = dict(values)
    return out


# -- content ----------------------------------------------------------------------------
def _colour(name: str, i: int):
    """(RGB, legend name) of an overlay: the figures' colour and label when it is a solution."""
    solution = SOLUTIONS.get(name.removeprefix(OVERLAY_PREFIX))
    if solution is not None:
        return solution.rgb, solution.label
    return EXTRA_COLOURS[i % len(EXTRA_COLOURS)], name


def _recording_id(case: Case, traj, overlays) -> str:
    h = hashlib.sha256(json.dumps(case.to_dict(), sort_keys=True).encode())
    for name, df in (("numerical", traj), *sorted(overlays.items())):
        h.update(name.encode())
        h.update(np.ascontiguousarray(df.select_dtypes("number").to_numpy(dtype=float))
                 .tobytes())
    return f"{case.name}-{h.hexdigest()[:16]}"


def _case_properties(case: Case) -> dict[str, dict]:
    b = barred(case)
    b0 = barred_initial(case)
    return {
        "case": {
            "name": case.name, "A": case.A, "C": case.C, "I_r": case.I_r, "K_y": case.K_y,
            "L": case.L, "Ix": case.Ix, "Iy": case.Iy, "Iz": case.Iz,
            "epsilon": case.epsilon, "rotor_torque": case.rotor_torque,
            "omega0": list(case.omega0), "omega_s0": case.omega_s0, "alpha0": case.alpha0,
            "alpha_dot0": case.alpha_dot0, "gamma": b.gamma, "omega_z_prime": b.omega_z_prime,
        },
        "barred": {**b.as_dict(),
                   "wx0": b0.wx, "wy0": b0.wy, "wz0": b0.wz, "alpha0": b0.alpha,
                   "alpha_p0": b0.alpha_p},
    }


def _scalars(rec, entity: str, index, values) -> None:
    rr.send_columns(entity, indexes=index, columns=rr.Scalars.columns(
        scalars=np.asarray(values, dtype=float)), recording=rec)


def _tip_half_sizes(case: Case) -> np.ndarray:
    """Visual half-sizes of the tip: a uniform box with the tip's inertia ratios."""
    ix, iy, iz = case.Ix, case.Iy, case.Iz
    p = np.array([iy + iz - ix, ix + iz - iy, ix + iy - iz]) / 2.0  # second moments
    p = np.sqrt(np.maximum(p, 0.05 * p.max()))
    return TIP_HALF_MAX * p / p.max()


def _quat_about(axis: int, angle) -> np.ndarray:
    q = np.zeros((len(angle), 4))
    q[:, axis] = np.sin(0.5 * np.asarray(angle))
    q[:, 3] = np.cos(0.5 * np.asarray(angle))
    return q


def _footprint(z_in: np.ndarray, h: np.ndarray) -> np.ndarray:
    """(N, 2) azimuthal-equidistant map [deg] of directions z_in (3, N) around unit h."""
    ref = np.eye(3)[int(np.argmin(np.abs(h)))]
    e1 = ref - ref.dot(h) * h
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(h, e1)
    x, y, zh = e1 @ z_in, e2 @ z_in, h @ z_in
    theta = np.degrees(np.arctan2(np.hypot(x, y), zh))
    phi = np.arctan2(y, x)
    return np.column_stack([theta * np.cos(phi), theta * np.sin(phi)])


def _log_world_static(rec, case: Case) -> None:
    """The parts of the 3-D scene that do not move with time (everything but the traces)."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log("world/spin_axis_tip", rr.Points3D.from_fields(colors=[(0, 90, 230)], radii=[0.03]),
            static=True)
    sc = "world/spacecraft"
    rec.log(f"{sc}/platform", rr.Boxes3D(half_sizes=[PLATFORM_HALF], colors=[(170, 175, 190)],
                                         fill_mode="solid"), static=True)
    rec.log(f"{sc}/axes", rr.Arrows3D(
        vectors=[(AXIS_LENGTH, 0, 0), (0, AXIS_LENGTH, 0), (0, 0, SPIN_AXIS_LENGTH)],
        colors=[(220, 40, 40), (40, 170, 40), (0, 90, 230)], labels=["x", "y", "z"],
        radii=[0.015]), static=True)
    z_rotor = PLATFORM_HALF[2] + 0.5 * ROTOR_LENGTH + 0.02
    rec.log(f"{sc}/rotor/wheel", rr.Cylinders3D(
        lengths=[ROTOR_LENGTH], radii=[ROTOR_RADIUS], centers=[(0, 0, z_rotor)],
        colors=[(230, 130, 40)], fill_mode="solid"), static=True)
    rec.log(f"{sc}/rotor/marker", rr.Boxes3D(
        half_sizes=[(0.1, 0.04, 0.5 * ROTOR_LENGTH + 0.01)],
        centers=[(0.7 * ROTOR_RADIUS, 0, z_rotor)], colors=[(60, 30, 10)],
        fill_mode="solid"), static=True)
    # beam along +y, tip twisting about y by alpha
    y0 = PLATFORM_HALF[1]
    half = _tip_half_sizes(case)
    rec.log(f"{sc}/beam", rr.LineStrips3D([[(0, y0, 0), (0, y0 + case.L, 0)]],
                                          colors=[(90, 90, 90)], radii=[0.02]), static=True)
    rec.log(f"{sc}/tip", rr.Transform3D(translation=(0, y0 + case.L + half[1], 0)), static=True)
    rec.log(f"{sc}/tip/twist/body", rr.Boxes3D(half_sizes=[half], colors=[(60, 160, 160)],
                                               fill_mode="solid"), static=True)
    rec.log(f"{sc}/tip/twist/axes", rr.Arrows3D(
        vectors=[(1.6 * half[0], 0, 0), (0, 0, 1.6 * half[2])],
        colors=[(220, 40, 40), (0, 90, 230)], radii=[0.01]), static=True)
    rec.log("pointing/footprint/H", rr.Points2D([(0.0, 0.0)], colors=[(230, 190, 0)],
                                                radii=[0.006], labels=["H"]), static=True)
    rec.log("pointing/footprint/now", rr.Points2D.from_fields(colors=[(220, 40, 40)],
                                                              radii=[0.008]), static=True)


def _log_world(rec, case: Case, traj: pd.DataFrame, index, state: dict) -> None:
    """One segment of the 3-D scene; ``state`` carries H, the rotor angle and the traces."""
    n = len(traj)
    one_each = np.ones(n, dtype=np.int64)
    q = np.column_stack([traj[c].to_numpy(dtype=float) for c in QUAT_COLUMNS])
    if "h" not in state:  # H is constant: its direction from the first sample
        H_in = pointing.angular_momentum_inertial(traj, case)[:, 0]
        state["h"] = H_in / np.linalg.norm(H_in)
        rec.log("world/H", rr.Arrows3D(vectors=[H_LENGTH * state["h"]], colors=[(230, 190, 0)],
                                        labels=["H"], radii=[0.02]), static=True)
    h = state["h"]
    z_in = eom.quat_rotate(q.T, np.tile([[0.0], [0.0], [1.0]], (1, n)))
    rr.send_columns("world/spin_axis_tip", indexes=index, columns=rr.Points3D.columns(
        positions=SPIN_AXIS_LENGTH * z_in.T).partition(one_each), recording=rec)
    sc = "world/spacecraft"
    rr.send_columns(sc, indexes=index, columns=rr.Transform3D.columns(quaternion=q),
                    recording=rec)
    # rotor: spins about z relative to the platform by the angle integral of omega_s dt,
    # continued across segments from the previous segment's last sample
    t = traj["t"].to_numpy(dtype=float)
    ws = traj["omega_s"].to_numpy(dtype=float)
    if "rotor" in state:
        t0, w0, a0 = state["rotor"]
        angle = a0 + cumulative_trapezoid(np.r_[w0, ws], np.r_[t0, t], initial=0.0)[1:]
    else:
        angle = cumulative_trapezoid(ws, t, initial=0.0)
    state["rotor"] = (t[-1], ws[-1], angle[-1])
    rr.send_columns(f"{sc}/rotor", indexes=index, columns=rr.Transform3D.columns(
        quaternion=_quat_about(2, angle)), recording=rec)
    rr.send_columns(f"{sc}/tip/twist", indexes=index, columns=rr.Transform3D.columns(
        quaternion=_quat_about(1, traj["alpha"].to_numpy(dtype=float))), recording=rec)
    fp = _footprint(z_in, h)
    rr.send_columns("pointing/footprint/now", indexes=index, columns=rr.Points2D.columns(
        positions=fp).partition(one_each), recording=rec)
    state.setdefault("z_in", []).append(z_in)
    state.setdefault("footprint", []).append(fp)


def _log_traces(rec, state: dict) -> None:
    """The whole run's traces (static): the platform z axis tip and its footprint."""
    if "z_in" not in state:
        return
    z_in = np.concatenate(state["z_in"], axis=1)
    rec.log("world/spin_axis_trace", rr.LineStrips3D([SPIN_AXIS_LENGTH * z_in.T],
                                                     colors=[(0, 90, 230)], radii=[0.004]),
            static=True)
    rec.log("pointing/footprint/trace", rr.LineStrips2D(
        [np.concatenate(state["footprint"])], colors=[(0, 90, 230)], radii=[0.002]), static=True)


def _about(case: Case, overlays) -> str:
    names = ", ".join(["numerical", *overlays]) or "numerical"
    return (
        f"# dualspin recording: {case.name}\n\n"
        f"Solutions: {names}. Errors under `/error` are overlay − numerical.\n\n"
        "Timelines: `tau` (nondimensional time of Eq 14, shown as seconds: 1 s = 1 unit of "
        "tau) and `t` (physical seconds).\n\n"
        "Pointing: nutation = angle between the platform z axis and H; pointing error of a "
        "boresight b = angle(b, H) − angle(b, z). The footprint view maps the platform z "
        "axis around H (degrees).\n\n"
        f"Written by dualspin {dualspin.__version__} with rerun-sdk {rr.__version__}.\n"
    )


def _style(rec, entity: str, colour, name: str, width: float = 1.5) -> None:
    rec.log(entity, rr.SeriesLines(colors=[colour], names=[name], widths=[width]), static=True)


def _series(rec, entity: str, index, values, colour, name: str, width: float = 1.5) -> None:
    """A styled scalar series in one go (style and values)."""
    _style(rec, entity, colour, name, width)
    _scalars(rec, entity, index, values)


def _header(rec, case, overlays, errors, properties, with_3d, with_pointing_error) -> None:
    """Everything static: name, properties, the about page, series styles, the 3-D scene."""
    rr.send_recording_name(case.name, recording=rec)
    props = {**_case_properties(case),
             "software": {"dualspin": dualspin.__version__, "rerun_sdk": rr.__version__},
             **properties}
    for name, values in props.items():
        rr.send_property(name, rr.AnyValues(**values), recording=rec)
    rec.log("about", rr.TextDocument(_about(case, overlays), media_type="text/markdown"),
            static=True)
    for path, _, _ in BARRED_ENTITIES:
        colour, label = _colour("numerical", 0)
        _style(rec, f"{path}/numerical", colour, label, width=2.5)
        for i, name in enumerate(overlays):
            _style(rec, f"{path}/{name}", *_colour(name, i))
        for i, name in enumerate(errors):
            _style(rec, f"error/{path}/{name}", *_colour(name, i))
    for inv in ("H_norm", "energy"):
        _style(rec, f"invariants/relative_drift/{inv}",
               (31, 119, 180) if inv == "H_norm" else (214, 39, 40), inv)
    _style(rec, "pointing/nutation_deg", (0, 90, 230), "nutation")
    if with_pointing_error:
        _style(rec, "pointing/pointing_deg", (214, 39, 40), "boresight cone error")
    if with_3d:
        _log_world_static(rec, case)


def _write(rec, case, traj, overlays, errors, state, with_3d) -> None:
    """One segment of the time series (every row of ``traj`` and the tables beside it)."""
    index = [rr.TimeColumn("tau", duration=traj["tau"].to_numpy(dtype=float)),
             rr.TimeColumn("t", duration=traj["t"].to_numpy(dtype=float))]
    for path, col, _ in BARRED_ENTITIES:
        _scalars(rec, f"{path}/numerical", index, traj[col])
        for name, df in overlays.items():
            _scalars(rec, f"{path}/{name}", index, df[col])
        for name, df in errors.items():
            _scalars(rec, f"error/{path}/{name}", index, df[col])
    for s in STATE_COLUMNS:
        _scalars(rec, f"state/{s}", index, traj[s])
    for inv in ("H_norm", "energy"):
        v = traj[inv].to_numpy(dtype=float)
        v0 = state.setdefault(inv, v[0])
        _scalars(rec, f"invariants/{inv}", index, v)
        _scalars(rec, f"invariants/relative_drift/{inv}", index, (v - v0) / abs(v0))
    if "nutation_deg" in traj.columns:
        nutation = traj["nutation_deg"].to_numpy(dtype=float)
    else:
        nutation = np.degrees(pointing.nutation_angle(pointing.angular_momentum_body(traj, case)))
    _scalars(rec, "pointing/nutation_deg", index, nutation)
    if "pointing_deg" in traj.columns:
        _scalars(rec, "pointing/pointing_deg", index, traj["pointing_deg"])
    if with_3d:
        _log_world(rec, case, traj, index, state)


@dataclass(frozen=True)
class Live:
    """Where a recording also goes while it is written, besides its ``.rrd`` file.

    Attributes
    ----------
    spawn : bool
        Start a local Rerun Viewer (needs a display) and stream to it.
    connect : str or None
        Stream to a running viewer or server at a gRPC URL (``rerun+http://HOST:PORT/proxy``).
    serve : int or None
        Run a headless gRPC server on 127.0.0.1:PORT that viewers connect to
        (``rerun --connect rerun+http://127.0.0.1:PORT/proxy``); it keeps serving after the
        run until interrupted (Ctrl-C or SIGTERM), then the file is closed.

    Raises
    ------
    ParameterError
        For a malformed URL, a port outside [1, 65535] or ``spawn`` without a display.
    """

    spawn: bool = False
    connect: str | None = None
    serve: int | None = None

    def __post_init__(self):
        if self.connect is not None and not re.match(r"rerun\+https?://[^/\s]+/proxy\Z",
                                                     self.connect):
            raise ParameterError("--connect", f"{self.connect!r}: expected a gRPC URL "
                                 "rerun+http://HOST:PORT/proxy")
        if self.serve is not None and (isinstance(self.serve, bool)
                                       or not isinstance(self.serve, int)
                                       or not 1 <= self.serve <= 65535):
            raise ParameterError("--serve", f"must be a port number in [1, 65535], got "
                                 f"{self.serve!r}")
        if self.spawn and _headless():
            raise ParameterError("--spawn", "no display (DISPLAY and WAYLAND_DISPLAY are "
                                 "unset): use --serve PORT or --connect URL")

    @property
    def active(self) -> bool:
        """Whether any live destination is set."""
        return self.spawn or self.connect is not None or self.serve is not None

    def sinks(self) -> list:
        """The Rerun sinks (a spawned viewer is started here)."""
        out = []
        if self.spawn:
            rr.spawn(port=SPAWN_PORT, connect=False)
            out.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"))
        if self.connect is not None:
            out.append(rr.GrpcSink(self.connect))
        if self.serve is not None:
            out.append(rr.GrpcServerSink(bind_ip="127.0.0.1", port=self.serve))
        return out

    def wait(self) -> None:
        """With ``serve``: block until interrupted, so viewers can still connect."""
        if self.serve is None:
            return
        print(f"dualspin: serving the recording at rerun+http://127.0.0.1:{self.serve}/proxy "
              "(Ctrl-C to stop)", file=sys.stderr, flush=True)
        previous = signal.signal(signal.SIGTERM, _interrupt)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame):
    raise KeyboardInterrupt


class RecordingWriter:
    """A recording written (and streamed, see :class:`Live`) segment by segment.

    ``send(traj, overlays, errors)`` logs one segment (tables as for
    :func:`write_recording`, rows after the previous segment's); ``close()`` adds the
    whole-run traces, closes every sink and renames the file into place. Used as a context
    manager it closes on success and removes the partial file on error.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The ``.rrd`` file; None: live destinations only, no file.
    case : Case
        The recorded case (its inputs become the ``case`` and ``barred`` properties).
    overlays : sequence of str, optional
        Names of the barred solutions overlaid on the numerical one.
    errors : sequence of str, optional
        Names of the error series (default: the overlays).
    with_3d : bool, optional
        Log the 3-D spacecraft (needs the quaternion columns).
    with_pointing_error : bool, optional
        Lay out a panel for the pointing error.
    properties : dict, optional
        Further recording properties: name -> mapping of strings/numbers.
    live : Live, optional
        Also stream to a viewer or server.
    application_id : str, optional
        Rerun's application id.
    recording_id : str, optional
        Rerun's recording id (default: a digest of the inputs, for deterministic content).
    """

    def __init__(self, path, case: Case, overlays=(), errors=None, *, with_3d: bool = True,
                 with_pointing_error: bool = False, properties=None, live: Live | None = None,
                 application_id: str = "dualspin", recording_id: str | None = None):
        if not isinstance(application_id, str) or not application_id:
            raise ParameterError("application_id", "must be a non-empty string")
        self.path = None if path is None else Path(path)
        self.case, self.with_3d = case, with_3d
        self.overlays = list(overlays)
        self.errors = list(self.overlays if errors is None else errors)
        for name in (*self.overlays, *self.errors):
            if not isinstance(name, str) or not _NAME.match(name) or name == "numerical":
                raise ParameterError(f"overlays.{name}", "solution names are lower-case "
                                     "identifiers other than 'numerical' (e.g. kbm_derived)")
        properties = _check_properties(properties)
        self.live = live or Live()
        self.state: dict = {}
        self._file = contextlib.ExitStack()
        self.tmp = None if path is None else self._file.enter_context(atomic_path(self.path))
        blueprint = default_blueprint(bool(self.errors), with_3d, with_pointing_error)
        self.rec = rr.RecordingStream(application_id,
                                      recording_id=recording_id or f"{case.name}-live",
                                      send_properties=False)
        try:
            if self.live.active:
                files = [] if self.tmp is None else [rr.FileSink(self.tmp)]
                self.rec.set_sinks(*files, *self.live.sinks(),
                                   default_blueprint=blueprint)
            elif self.tmp is not None:
                self.rec.save(self.tmp, default_blueprint=blueprint)
            else:
                raise ParameterError("path", "give a file, a live destination or both")
            _header(self.rec, case, self.overlays, self.errors, properties, with_3d,
                    with_pointing_error)
        except BaseException:
            self.abort()
            raise

    def send(self, traj: pd.DataFrame, overlays=None, errors=None) -> None:
        overlays = overlays or {}
        if errors is None:
            errors = {name: pd.DataFrame({"tau": traj["tau"], **{
                c: df[c].to_numpy(dtype=float) - traj[c].to_numpy(dtype=float)
                for _, c, _ in BARRED_ENTITIES}}) for name, df in overlays.items()}
        for key, got, want in (("overlays", overlays, self.overlays),
                               ("errors", errors, self.errors)):
            if sorted(got) != sorted(want):
                raise ParameterError(key, f"this recording has {want}, got {sorted(got)}")
        _write(self.rec, self.case, traj, overlays, errors, self.state, self.with_3d)
        if self.live.active:
            self.rec.flush()  # send the segment now

    def close(self) -> Path:
        try:
            _log_traces(self.rec, self.state)
            self.rec.flush()
            self.live.wait()
        except BaseException:
            self.abort()
            raise
        self.rec.disconnect()  # closes the file sink and writes the footer
        self._file.close()  # renames the file into place
        return self.path

    def abort(self) -> None:
        """Close the sinks and remove the partial file."""
        try:
            self.rec.disconnect()
        finally:
            error = DualspinError("recording aborted")
            self._file.__exit__(DualspinError, error, None)

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def write_recording(path, case: Case, traj: pd.DataFrame, overlays=None, errors=None,
                    properties=None, with_3d: bool = True,
                    application_id: str = "dualspin", live: Live | None = None,
                    segment: int | None = None) -> Path:
    """Write one ``.rrd`` for a case (entities and timelines: see the module docstring).

    Content is deterministic (same inputs -> same ``ChunkStore.summary()``, recording id a
    digest of the inputs). The file is written through :func:`dualspin.io.atomic_path`, so
    an interrupted run never leaves a partial ``.rrd``.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.rrd`` file to write.
    case : Case
        The recorded case.
    traj : pandas.DataFrame
        Table of :func:`dualspin.simulate` with ``attitude=True`` (the quaternion columns are
        needed only for ``with_3d``; ``nutation_deg``/``pointing_deg`` are logged if
        present, the nutation is computed otherwise).
    overlays : dict, optional
        Solution name -> DataFrame with columns tau, wx_bar, wy_bar, wz_bar, alpha_bar
        (barred, Eq 14) on the trajectory's τ grid.
    errors : dict, optional
        The same form, logged under ``/error``; default overlay - numerical.
    properties : dict, optional
        Name -> mapping of strings/numbers/number lists (integrator settings, code version,
        ...), stored as recording properties beside ``case`` and ``barred``.
    with_3d : bool, optional
        Log the 3-D spacecraft.
    application_id : str, optional
        Rerun's application id.
    live : Live, optional
        Also stream to a viewer.
    segment : int, optional
        Rows sent at a time (default: all at once).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    _check_table(traj, COLUMNS + (QUAT_COLUMNS if with_3d else ()), "traj")
    tau = traj["tau"].to_numpy(dtype=float)
    if len(tau) < 2 or not np.all(np.diff(tau) > 0):
        raise ParameterError("traj.tau", "must be increasing with at least 2 samples")
    overlays = _check_solutions(overlays, traj, "overlays")
    if errors is None:
        errors = {name: pd.DataFrame({"tau": tau, **{
            c: df[c].to_numpy(dtype=float) - traj[c].to_numpy(dtype=float)
            for _, c, _ in BARRED_ENTITIES}}) for name, df in overlays.items()}
    errors = _check_solutions(errors, traj, "errors")
    step = len(traj) if segment is None else segment
    if isinstance(step, bool) or not isinstance(step, int) or step < 1:
        raise ParameterError("segment", f"must be an integer >= 1, got {segment!r}")
    with RecordingWriter(path, case, list(overlays), list(errors), with_3d=with_3d,
                         with_pointing_error="pointing_deg" in traj.columns,
                         properties=properties, live=live, application_id=application_id,
                         recording_id=_recording_id(case, traj, overlays)) as w:
        for i in range(0, len(traj), step):
            rows = slice(i, i + step)
            w.send(traj.iloc[rows], {k: v.iloc[rows] for k, v in overlays.items()},
                   {k: v.iloc[rows] for k, v in errors.items()})
    return Path(path)


def record_run(path, case: Case, t, integrator, *, variants=(), segment: int = 200,
               live: Live | None = None, properties=None, boresight=(1.0, 0.0, 0.0),
               recording_id: str | None = None) -> pd.DataFrame:
    """Integrate a case and record it segment by segment, as each segment is done.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The ``.rrd`` file (None: live destinations only).
    case : Case
        The case to integrate.
    t : array_like
        Sample times [s].
    integrator : Integrator
        ``solve_ivp`` settings (:class:`dualspin.model.integrate.Integrator`).
    variants : sequence of str, optional
        KBM variants overlaid (``kbm_<variant>``), with the unperturbed solution (Eqs 22-25).
    segment : int, optional
        Samples per segment; the adaptive step restarts at segment boundaries.
    live : Live, optional
        Stream each segment to a viewer or server as it is done.
    properties : dict, optional
        Further recording properties.
    boresight : sequence of float, optional
        Body-frame boresight of the ``pointing_deg`` column.
    recording_id : str, optional
        Rerun's recording id.

    Returns
    -------
    pandas.DataFrame
        The whole trajectory table (:func:`dualspin.simulate`'s columns with the attitude
        quaternion, ``nutation_deg`` and ``pointing_deg`` [deg]).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from dualspin import load_case
    >>> from dualspin.model.integrate import Integrator
    >>> from dualspin.output.recording import record_run, read_scalar_series, read_properties
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "paper.rrd"
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> traj = record_run(path, case, np.linspace(0.0, 2.0, 21), Integrator(),
    ...                   variants=("derived",))
    >>> tau, wx = read_scalar_series(path, "/omega_bar/x/kbm_derived")
    >>> len(tau), np.round(wx[:3], 4)
    (21, array([ 0.5982, -0.118 , -0.6218]))
    >>> round(read_properties(path)["case"]["gamma"], 4)
    0.2971
    """
    from dualspin import kbm
    from dualspin.model.integrate import simulate_segments

    sols = {f"kbm_{v}": kbm.solve_case(case, v) for v in variants}
    names = [*sols, "unperturbed"] if sols else []
    props = {"integrator": vars(integrator), **(properties or {})}
    parts = []
    with RecordingWriter(path, case, names, properties=props, live=live,
                         with_pointing_error=True,
                         recording_id=recording_id or _recording_id(
                             case, pd.DataFrame({"t": np.asarray(t, float)}), {})) as w:
        for seg in simulate_segments(case, t, integrator, segment):
            seg = pointing.add_pointing_columns(seg, case, boresight=boresight)
            tau = seg["tau"].to_numpy()
            over = {}
            for name, sol in sols.items():
                over[name] = pd.DataFrame({"tau": tau, **{
                    c: np.asarray(v) for c, v in sol.evaluate(tau).items()}})
            if sols:
                un = next(iter(sols.values())).unperturbed(tau)
                over["unperturbed"] = pd.DataFrame({"tau": tau, **{
                    c: np.asarray(v) for c, v in un.items()}})
            w.send(seg, over)
            parts.append(seg)
    return pd.concat(parts, ignore_index=True)


# -- reading ----------------------------------------------------------------------------
def read_scalar_series(path, entity: str, timeline: str = "tau") -> tuple[np.ndarray, np.ndarray]:
    """Read one scalar series back from a recording.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.
    entity : str
        The entity path, e.g. ``/omega_bar/x/numerical``.
    timeline : {"tau", "t"}, optional
        The timeline the times are read on.

    Returns
    -------
    times : ndarray
        Sorted, in the timeline's units (τ, or t [s]), to 1e-9.
    values : ndarray
        The series' values.

    Raises
    ------
    DualspinError
        If the recording has no such scalar series or timeline.
    """
    entity = "/" + entity.strip("/")
    ts, vs = [], []
    for ch in RrdReader(path).stream().filter(content=entity, is_static=False).to_chunks():
        rb = ch.to_record_batch()
        if "Scalars:scalars" not in rb.schema.names:
            continue
        if timeline not in rb.schema.names:
            raise DualspinError(f"{entity} in {path} has no timeline {timeline!r}")
        ts.append(rb.column(timeline).cast(pa.int64()).to_numpy())
        vs.append(pc.list_flatten(rb.column("Scalars:scalars")).to_numpy())
    if not ts:
        raise DualspinError(f"no scalar series {entity} in {path}")
    t, v = np.concatenate(ts), np.concatenate(vs)
    order = np.argsort(t, kind="stable")
    return t[order] / 1e9, v[order]


def read_properties(path) -> dict[str, dict]:
    """The recording properties of a ``.rrd`` file.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.

    Returns
    -------
    dict
        Name (``case``, ``barred``, ``software``, ...) -> {key: value}, 1-element lists
        unwrapped.
    """
    out: dict[str, dict] = {}
    prefix = "/__properties/"
    for ch in RrdReader(path).stream().filter(content=prefix + "**").to_chunks():
        name = str(ch.entity_path)
        if not name.startswith(prefix):
            continue
        row = ch.to_record_batch().to_pylist()[-1]
        values = {k: (v[0] if isinstance(v, list) and len(v) == 1 else v)
                  for k, v in row.items() if not k.startswith("rerun.")}
        out.setdefault(name[len(prefix):], {}).update(values)
    return out


# -- viewing ----------------------------------------------------------------------------
def _headless() -> bool:
    return sys.platform not in ("darwin", "win32") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


RRD_MAGIC = b"RRF2"  # the first bytes of a recording file written by rerun-sdk 0.41


def view(path, key: str = "path") -> subprocess.Popen:
    """Open a recording in the Rerun Viewer shipped with rerun-sdk (a detached process).

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.
    key : str, optional
        The name errors give the path (a CLI argument, a config key).

    Returns
    -------
    subprocess.Popen
        The viewer's process.

    Raises
    ------
    ParameterError
        Naming ``key``, unless ``path`` is a recording file.
    DualspinError
        With instructions (web viewer, port forward) when there is no display.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(key, f"no such recording: {path}")
    try:
        with path.open("rb") as f:
            head = f.read(len(RRD_MAGIC))
    except OSError as exc:
        raise ParameterError(key, f"cannot read {path}: {exc.strerror}") from None
    if head != RRD_MAGIC:
        raise ParameterError(key, f"{path} is not a Rerun recording (.rrd)")
    if _headless():
        raise DualspinError(
            f"no display (DISPLAY and WAYLAND_DISPLAY are unset), so the native viewer "
            f"cannot open. Open {path} with rerun-sdk {rr.__version__}'s viewer on a machine "
            f"with a display (`rerun {path}`), or serve the web viewer from here "
            f"(`rerun --web-viewer --bind 127.0.0.1 {path}`) and open the printed URL "
            f"through an SSH port forward."
        )
    return subprocess.Popen([sys.executable, "-m", "rerun", str(path)])
