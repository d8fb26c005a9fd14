"""The animated 3-D spacecraft of a recording: platform, rotor, beam, tip, H, nutation cone."""

from __future__ import annotations

import numpy as np
import pandas as pd
import rerun as rr
from scipy.integrate import cumulative_trapezoid

from dualspin.analysis import pointing
from dualspin.model import eom
from dualspin.model.integrate import (
    QUAT_COLUMNS,
)
from dualspin.model.parameters import Case

# 3-D scene (visual sizes in metres; only the beam length L comes from the case)
PLATFORM_HALF = (0.6, 0.6, 0.5)
ROTOR_RADIUS, ROTOR_LENGTH = 0.45, 0.25
TIP_HALF_MAX = 0.35
AXIS_LENGTH, SPIN_AXIS_LENGTH, H_LENGTH = 1.2, 2.0, 2.6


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


def log_world_static(rec, case: Case) -> None:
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


def log_world(rec, case: Case, traj: pd.DataFrame, index, state: dict) -> None:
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


def log_traces(rec, state: dict) -> None:
    """The whole run's traces (static): the platform z axis tip and its footprint."""
    if "z_in" not in state:
        return
    z_in = np.concatenate(state["z_in"], axis=1)
    rec.log("world/spin_axis_trace", rr.LineStrips3D([SPIN_AXIS_LENGTH * z_in.T],
                                                     colors=[(0, 90, 230)], radii=[0.004]),
            static=True)
    rec.log("pointing/footprint/trace", rr.LineStrips2D(
        [np.concatenate(state["footprint"])], colors=[(0, 90, 230)], radii=[0.002]), static=True)
