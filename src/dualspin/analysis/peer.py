"""The same craft built in Basilisk (AVS Lab), integrated and compared with dualspin's equations.

Mapping (checked numerically, not assumed: at t = 0 the two codes' :math:`|H|` and T + V agree to
round-off, and a flipped hinge axis makes the comparison fail, see the tests):

* platform = Basilisk hub: inertia diag(A - Ix, A - Iy, C - Iz) about its mass centre, which
  is the frame origin B. dualspin's A and C include the undeformed tip but not the rotor's
  axial inertia (Eq 4), so the hub carries everything except the tip's own rotational inertia
  and the rotor's axial inertia; ``omega_BN_B`` is the platform rate (omega_x, omega_y, omega_z).
* rotor = ``spinningBodyOneDOF`` about z, massless, inertia diag(0, 0, I_r); its ``theta_dot``
  is the rate relative to the hub, i.e. omega_s.
* tip = ``spinningBodyOneDOF`` about y at B with its mass centre on the hinge axis, inertia
  diag(Ix, Iy, Iz), spring ``k`` = K_y and damper ``c`` = c_y; ``theta`` = alpha (a right-handed
  rotation of the tip frame about +y, which gives J's off-diagonal -D sin(alpha) cos(alpha)).
  With the mass centre on the axis through the system's mass centre the tip's mass and the
  beam length do not enter the rotation, as in Eq 4.
* the rotor torque T~ of Eq 10 is the motor torque on the rotor hinge.

Basilisk is an optional dependency (``pip install dualspin[peer]``); importing this module
without it works, running a case raises :class:`PeerUnavailable`.
"""

from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from dualspin.errors import DualspinError, ParameterError
from dualspin.model import eom
from dualspin.model.integrate import STATE_COLUMNS as STATE
from dualspin.model.integrate import Integrator, integrate_state
from dualspin.model.parameters import Case
from dualspin.verdict import Verdict

RATES = ("omega_x", "omega_y", "omega_z", "omega_s", "alpha_dot")
RATE_INDEX = [STATE.index(c) for c in RATES]  # columns of RATES in a state array
METHODS = ("RK4", "RKF78")
HUB_MASS = 500.0  # kg; any positive value: with every mass centre at B it does not enter
TIP_MASS = 20.0  # kg; likewise


class PeerUnavailable(DualspinError):
    """Basilisk is not installed."""


def available() -> bool:
    """Whether Basilisk can be imported.

    Returns
    -------
    bool
        True when the ``Basilisk`` package is installed (``pip install 'dualspin[peer]'``).
    """
    return importlib.util.find_spec("Basilisk") is not None


@dataclass(frozen=True)
class PeerRun:
    """One Basilisk run: states on the sample grid, its invariants and its wall time.

    Attributes
    ----------
    t : ndarray
        Sample times [s], shape (n,).
    states : ndarray
        States (n, 6), columns :data:`dualspin.model.integrate.STATE_COLUMNS` (SI units).
    H_norm : ndarray
        Basilisk's :math:`|H|` about the system's mass centre [kg m²/s].
    energy : ndarray
        Basilisk's rotational energy T + V [J].
    wall : float
        Wall time of ``ExecuteSimulation`` [s].
    setting : float
        RK4 step [s] or RKF78 relative tolerance.
    """

    t: np.ndarray
    states: np.ndarray  # (n, 6), columns STATE
    H_norm: np.ndarray  # |totRotAngMomPntC_N|
    energy: np.ndarray  # totRotEnergy
    wall: float  # s, ExecuteSimulation only
    setting: float  # RK4 step [s] or RKF78 relative tolerance


def _torque_schedule(case: Case) -> list[tuple[float, float]]:
    """(start time, rotor torque) segments: T~ while t < ``torque_until``, then 0."""
    if not np.isfinite(case.torque_until):
        return [(0.0, case.rotor_torque)]
    return [(0.0, case.rotor_torque), (float(case.torque_until), 0.0)]


def run(
    case: Case,
    t_end: float,
    sample: float,
    method: str = "RK4",
    setting: float = 1e-3,
    flip_tip_axis: bool = False,
) -> PeerRun:
    """Integrate the case in Basilisk over [0, t_end], sampled every ``sample`` seconds.

    Parameters
    ----------
    case : Case
        The craft (built as in the module docstring).
    t_end : float
        End time [s].
    sample : float
        Sampling step [s].
    method : {"RK4", "RKF78"}, optional
        RK4 (fixed step ``setting`` seconds) or RKF78 (adaptive, relative tolerance
        ``setting``, absolute ``setting``/100, task step ``sample``).
    setting : float, optional
        The RK4 step [s] or the RKF78 relative tolerance.
    flip_tip_axis : bool, optional
        Build the tip hinge about -y: a deliberately wrong convention the comparison must
        reject.

    Returns
    -------
    PeerRun

    Raises
    ------
    PeerUnavailable
        Without Basilisk.
    ParameterError
        For an unknown method, an RK4 step that does not divide ``sample`` or a torque switch
        off the step grid.
    """
    if not available():
        raise PeerUnavailable("Basilisk is not installed (pip install 'dualspin[peer]')")
    if method not in METHODS:
        raise ParameterError("peer.method", f"must be one of {METHODS}, got {method!r}")
    from Basilisk.architecture import messaging
    from Basilisk.simulation import spacecraft, spinningBodyOneDOFStateEffector, svIntegrators
    from Basilisk.utilities import SimulationBaseClass, macros

    step = setting if method == "RK4" else sample
    n_sample = round(sample / step)
    if method == "RK4" and abs(n_sample * step - sample) > 1e-12 * sample:
        raise ParameterError("peer.ladder", f"RK4 step {step} must divide peer.sample {sample}")
    for start, _ in _torque_schedule(case)[1:]:
        if abs(start / step - round(start / step)) > 1e-9:
            raise ParameterError("rotor_torque.until", f"{start} must be a multiple of {step} s")
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("dynamics")
    proc.addTask(sim.CreateNewTask("task", macros.sec2nano(step)))

    sc = spacecraft.Spacecraft()
    sc.ModelTag = "platform"
    sc.hub.mHub = HUB_MASS
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = np.diag([case.A - case.Ix, case.A - case.Iy, case.C - case.Iz]).tolist()
    sc.hub.omega_BN_BInit = [[float(v)] for v in case.omega0]

    def hinge(tag, mass, inertia, axis, theta, theta_dot, k, c):
        body = spinningBodyOneDOFStateEffector.SpinningBodyOneDOFStateEffector()
        body.ModelTag = tag
        body.mass = mass
        body.IPntSc_S = np.diag(inertia).tolist()
        body.dcm_S0B = np.eye(3).tolist()
        body.r_ScS_S = [[0.0], [0.0], [0.0]]
        body.r_SB_B = [[0.0], [0.0], [0.0]]
        body.sHat_S = [[float(v)] for v in axis]
        body.thetaInit, body.thetaDotInit, body.k, body.c = theta, theta_dot, k, c
        sc.addStateEffector(body)
        sim.AddModelToTask("task", body)
        return body

    rotor = hinge("rotor", 0.0, [0.0, 0.0, case.I_r], (0, 0, 1), 0.0, case.omega_s0, 0.0, 0.0)
    tip = hinge(
        "tip",
        TIP_MASS,
        [case.Ix, case.Iy, case.Iz],
        (0, -1.0 if flip_tip_axis else 1.0, 0),
        case.alpha0,
        case.alpha_dot0,
        case.K_y,
        case.c_y,
    )
    torque_payload = messaging.ArrayMotorTorqueMsgPayload()
    torque_payload.motorTorque = [case.rotor_torque]
    torque_msg = messaging.ArrayMotorTorqueMsg().write(torque_payload)
    rotor.motorTorqueInMsg.subscribeTo(torque_msg)
    if method == "RKF78":
        integ = svIntegrators.svIntegratorRKF78(sc)
        integ.relTol, integ.absTol = setting, setting * 1e-2
        sc.setIntegrator(integ)
    sim.AddModelToTask("task", sc)
    rate = macros.sec2nano(sample)
    logs = (
        sc.scStateOutMsg.recorder(rate),
        rotor.spinningBodyOutMsg.recorder(rate),
        tip.spinningBodyOutMsg.recorder(rate),
        sc.logger(["totRotAngMomPntC_N", "totRotEnergy"], rate),
    )
    for log in logs:
        sim.AddModelToTask("task", log)
    sim.InitializeSimulation()
    wall = 0.0
    schedule = _torque_schedule(case) + [(t_end, 0.0)]
    for (start, torque), (stop, _) in zip(schedule[:-1], schedule[1:], strict=True):
        if stop <= start:
            continue
        torque_payload.motorTorque = [torque]
        torque_msg.write(torque_payload, macros.sec2nano(start))
        sim.ConfigureStopTime(macros.sec2nano(min(stop, t_end)))
        t0 = time.perf_counter()
        sim.ExecuteSimulation()
        wall += time.perf_counter() - t0
    sc_log, rotor_log, tip_log, inv = logs
    states = np.column_stack(
        [
            np.asarray(sc_log.omega_BN_B),
            rotor_log.thetaDot,
            tip_log.theta,
            tip_log.thetaDot,
        ]
    )
    t = np.asarray(sc_log.times(), dtype=float) * 1e-9
    return PeerRun(
        t=t,
        states=states,
        H_norm=np.linalg.norm(np.asarray(inv.totRotAngMomPntC_N), axis=1),
        energy=np.asarray(inv.totRotEnergy, dtype=float),
        wall=wall,
        setting=setting,
    )


def convergence(
    case: Case, t_end: float, sample: float, method: str, ladder, target: float
) -> tuple[list[dict], PeerRun]:
    """Refine Basilisk's step (RK4) or tolerance (RKF78) along a ladder until it converges.

    Parameters
    ----------
    case : Case
        The craft.
    t_end, sample : float
        End time and sampling step [s].
    method : {"RK4", "RKF78"}
        Basilisk's integrator.
    ladder : sequence of float
        RK4 steps [s] or RKF78 tolerances, coarse to fine.
    target : float
        Stop when two successive runs differ by less than this in every rate [rad/s].

    Returns
    -------
    rows : list of dict
        Per run: ``setting``, ``wall_s`` and ``max_rate_change`` against the run before
        [rad/s] (None for the first).
    last : PeerRun
        The last (finest) run.
    """
    rows, prev, last = [], None, None
    for setting in ladder:
        last = run(case, t_end, sample, method, float(setting))
        row = {"setting": float(setting), "wall_s": last.wall, "max_rate_change": None}
        if prev is not None:
            row["max_rate_change"] = float(np.abs(_rates(last.states) - _rates(prev.states)).max())
        rows.append(row)
        if row["max_rate_change"] is not None and row["max_rate_change"] < target:
            break
        prev = last
    return rows, last


def _rates(states: np.ndarray) -> np.ndarray:
    return states[:, RATE_INDEX]


def compare(case: Case, peer: PeerRun, integrator: Integrator) -> tuple[pd.DataFrame, dict]:
    """dualspin (``solve_ivp`` at ``integrator``) against a Basilisk run on the same samples.

    Parameters
    ----------
    case : Case
        The craft both codes integrate.
    peer : PeerRun
        A Basilisk run of it (:func:`run`).
    integrator : Integrator
        dualspin's integrator settings.

    Returns
    -------
    table : pandas.DataFrame
        ``t`` [s] and per state ``d_<state>`` = Basilisk - dualspin (SI units).
    summary : dict
        ``max_abs`` per state, ``max_rate_diff`` (the max over the rates [rad/s]), both codes'
        relative ``drift`` of :math:`|H|` and T + V, and the ``initial_mismatch`` of
        :math:`|H|` and T + V at t = 0 (the mapping check).
    """
    y = integrate_state(case, peer.t, integrator)
    ref = y[:6].T
    diff = peer.states - ref
    table = pd.DataFrame({"t": peer.t, **{f"d_{c}": diff[:, i] for i, c in enumerate(STATE)}})
    p = eom.Params.of(case)
    H = np.linalg.norm(eom.angular_momentum(y, p), axis=0)
    E = eom.energy(y, p)
    summary = {
        "max_abs": {c: float(np.abs(diff[:, i]).max()) for i, c in enumerate(STATE)},
        "max_rate_diff": float(np.abs(_rates(diff)).max()),
        "drift": {
            "basilisk": {"H_norm": _drift(peer.H_norm), "energy": _drift(peer.energy)},
            "dualspin": {"H_norm": _drift(H), "energy": _drift(E)},
        },
        "initial_mismatch": {
            "H_norm": float(abs(peer.H_norm[0] - H[0]) / H[0]),
            "energy": float(abs(peer.energy[0] - E[0]) / E[0]),
        },
    }
    return table, summary


def _drift(x: np.ndarray) -> float:
    return float(np.abs(x - x[0]).max() / abs(x[0]))


def verdict(max_rate_diff: float, peer_error: float, own_error: float, target: float) -> str:
    """Agreement verdict of the two codes in the rates.

    Parameters
    ----------
    max_rate_diff : float
        The largest difference of the two codes in any rate [rad/s].
    peer_error : float
        Basilisk's last refinement change (an upper bound of its error for a converging
        method) [rad/s].
    own_error : float
        dualspin's change when its tolerances are tightened 100x [rad/s].
    target : float
        The agreement sought [rad/s].

    Returns
    -------
    str
        "reproduced" when the difference is within ``target`` and both codes are converged
        below it; "differs" when the difference exceeds ``target`` and is resolved, i.e.
        larger than three times both codes' errors together; otherwise the runs cannot
        decide: "inconclusive".

    Examples
    --------
    >>> from dualspin.analysis.peer import verdict
    >>> print(verdict(1.1e-9, peer_error=6.9e-9, own_error=2e-10, target=1e-8))
    reproduced
    >>> print(verdict(5e-6, peer_error=6.9e-9, own_error=2e-10, target=1e-8))
    differs
    >>> print(verdict(5e-8, peer_error=4e-8, own_error=2e-10, target=1e-8))  # not resolved
    inconclusive
    """
    values = (max_rate_diff, peer_error, own_error, target)
    if not all(isinstance(v, int | float) and np.isfinite(v) for v in values):
        return Verdict.INCONCLUSIVE
    if max_rate_diff <= target and peer_error < target and own_error < target:
        return Verdict.REPRODUCED
    if max_rate_diff > target and max_rate_diff > 3.0 * (peer_error + own_error):
        return Verdict.DIFFERS
    return Verdict.INCONCLUSIVE


def own_error(case: Case, t: np.ndarray, integrator: Integrator) -> float:
    """Max rate change of dualspin's solution when rtol and atol are tightened 100x.

    Parameters
    ----------
    case : Case
        The craft.
    t : ndarray
        Sample times [s].
    integrator : Integrator
        The settings whose error is estimated.

    Returns
    -------
    float
        The largest change in any rate [rad/s].
    """
    fine = Integrator(integrator.method, integrator.rtol / 100, integrator.atol / 100)
    y1 = integrate_state(case, t, integrator)[:6].T
    y2 = integrate_state(case, t, fine)[:6].T
    return float(np.abs(_rates(y1) - _rates(y2)).max())


def study(case: Case, settings: dict, integrator: Integrator) -> tuple[pd.DataFrame, dict]:
    """The whole peer comparison of one case.

    Basilisk's convergence ladder, the difference to dualspin on the finest converged run,
    both codes' invariants and the verdict.

    Parameters
    ----------
    case : Case
        The craft.
    settings : dict
        ``t_end`` and ``sample`` [s], ``method`` (RK4 or RKF78), ``ladder`` (RK4 steps in s
        or RKF78 tolerances, coarse to fine) and ``target`` [rad/s] (config ``peer``).
    integrator : Integrator
        dualspin's integrator settings.

    Returns
    -------
    table : pandas.DataFrame
        The difference table of :func:`compare`.
    summary : dict
        :func:`compare`'s summary with the ``convergence`` rows, ``peer_error``,
        ``own_error``, ``basilisk_wall_s`` [s] and the ``verdict``.
    """
    rows, last = convergence(
        case, settings["t_end"], settings["sample"], settings["method"], settings["ladder"],
        settings["target"],
    )
    table, summary = compare(case, last, integrator)
    peer_err = rows[-1]["max_rate_change"] if len(rows) > 1 else None
    own = own_error(case, last.t, integrator)
    summary.update(
        case=case.name,
        method=settings["method"],
        setting=last.setting,
        target=settings["target"],
        convergence=rows,
        peer_error=peer_err,
        own_error=own,
        basilisk_wall_s=last.wall,
        verdict=verdict(
            summary["max_rate_diff"], np.inf if peer_err is None else peer_err, own,
            settings["target"],
        ),
    )
    return table, summary
