"""The time series of a recording (states, errors, invariants, pointing), colours, properties."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import rerun as rr

import dualspin
from dualspin.analysis import pointing
from dualspin.model.integrate import (
    STATE_COLUMNS,
)
from dualspin.model.parameters import Case
from dualspin.model.scaling import barred, barred_initial
from dualspin.output.recording.scene import log_world, log_world_static
from dualspin.output.recording.tables import OVERLAY_PREFIX
from dualspin.output.solutions import SOLUTIONS

BARRED_ENTITIES = (  # (entity path, trajectory column, label)
    ("omega_bar/x", "wx_bar", "ω̄x"),
    ("omega_bar/y", "wy_bar", "ω̄y"),
    ("omega_bar/z", "wz_bar", "ω̄z"),
    ("alpha_bar", "alpha_bar", "ᾱ"),
)
EXTRA_COLOURS = ((255, 127, 14), (140, 86, 75), (227, 119, 194), (127, 127, 127))


def colour(name: str, i: int):
    """(RGB, legend name) of an overlay: the figures' colour and label when it is a solution."""
    solution = SOLUTIONS.get(name.removeprefix(OVERLAY_PREFIX))
    if solution is not None:
        return solution.rgb, solution.label
    return EXTRA_COLOURS[i % len(EXTRA_COLOURS)], name


def recording_id(case: Case, traj, overlays) -> str:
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


def log_series(rec, entity: str, index, values, colour, name: str, width: float = 1.5) -> None:
    """A styled scalar series in one go (style and values)."""
    _style(rec, entity, colour, name, width)
    _scalars(rec, entity, index, values)


def log_header(rec, case, overlays, errors, properties, with_3d, with_pointing_error) -> None:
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
        rgb, label = colour("numerical", 0)
        _style(rec, f"{path}/numerical", rgb, label, width=2.5)
        for i, name in enumerate(overlays):
            _style(rec, f"{path}/{name}", *colour(name, i))
        for i, name in enumerate(errors):
            _style(rec, f"error/{path}/{name}", *colour(name, i))
    for inv in ("H_norm", "energy"):
        _style(rec, f"invariants/relative_drift/{inv}",
               (31, 119, 180) if inv == "H_norm" else (214, 39, 40), inv)
    _style(rec, "pointing/nutation_deg", (0, 90, 230), "nutation")
    if with_pointing_error:
        _style(rec, "pointing/pointing_deg", (214, 39, 40), "boresight cone error")
    if with_3d:
        log_world_static(rec, case)


def log_segment(rec, case, traj, overlays, errors, state, with_3d) -> None:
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
        log_world(rec, case, traj, index, state)
