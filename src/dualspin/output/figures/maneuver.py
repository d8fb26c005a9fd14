"""Figures of the maneuvers beyond the paper (spin-up, energy sink, resonance passage).

Same conventions as :mod:`dualspin.output.figures.style` (package style, one look per solution,
PDF + PNG with reproducible bytes): the full equations are the "numerical" look, the
averaged flow uses the "derived" look (it is built on the derived solution's linear mode),
the locked-tip craft the "unperturbed" one (labelled rigid).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dualspin.output.figures.style import DOUBLE_COLUMN, line_style, require_columns, save, styled

LOOKS = {  # maneuver solution -> (look of dualspin.output.solutions, label)
    "full": ("numerical", "full equations"),
    "slow": ("derived", "averaged flow"),
    "rigid": ("unperturbed", "rigid (tip locked)"),
}


def _kw(name: str, **over) -> dict:
    look, label = LOOKS[name]
    return {k: v for k, v in line_style(look, label=label).items() if k != "zorder"} | over


@styled
def fig_energy_momentum(paths: pd.DataFrame, curves: pd.DataFrame, out_pdf, out_png) -> dict:
    """(a) E against h_a at the craft's |H| with the rigid gyrostat's steady spins (H along
    +z, along -z, and the oblique family where it exists), the spin-up paths on it; (b) the
    nutation energy E - E_0(|H|, h_a) along the paths: full, averaged, rigid."""
    require_columns(paths, ("torque", "h_a", "energy", "nutation_energy", "nutation_energy_slow",
                     "nutation_energy_rigid"), "paths")
    require_columns(curves, ("h_a", "E_plus", "E_minus", "E_oblique"), "curves")
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.8))
    a, b = fig.subplots(1, 2)
    for col, label, ls in (("E_plus", r"steady spin, $H_z = +|H|$", "-"),
                           ("E_minus", r"steady spin, $H_z = -|H|$", "--"),
                           ("E_oblique", "oblique steady spin", ":")):
        a.plot(curves["h_a"], curves[col] / 1e3, color="0.4", ls=ls, lw=0.9, label=label)
    smallest = paths[paths.torque == paths.torque.min()]
    a.plot(smallest["h_a"], smallest["energy"] / 1e3, **_kw("full", lw=2.5))
    a.set_xlabel(r"rotor momentum $h_a$ (N m s)")
    a.set_ylabel("energy $E$ (kJ)")
    a.legend(fontsize=6)
    a.set_title("(a) energy-momentum diagram", loc="left")
    torques = sorted(paths.torque.unique())
    for T in (torques[0], torques[-1]):
        d = paths[paths.torque == T]
        a_kw = {"alpha": 1.0 if T == torques[0] else 0.5}
        b.plot(d["h_a"], d["nutation_energy"], **_kw("full", label=f"full, T = {T:g} N m"),
               **a_kw)
        b.plot(d["h_a"], d["nutation_energy_slow"], **_kw("slow", label=f"averaged, T = {T:g}"),
               **a_kw)
    b.plot(smallest["h_a"], smallest["nutation_energy_rigid"], **_kw("rigid"))
    b.set_xlabel(r"rotor momentum $h_a$ (N m s)")
    b.set_ylabel(r"nutation energy $E - E_0$ (J)")
    b.legend(fontsize=6)
    b.set_title("(b) nutation energy along the spin-up", loc="left")
    save(fig, out_pdf, out_png)
    return {"torques": torques}


@styled
def fig_nutation_envelope(series: pd.DataFrame, rows: list[dict], out_pdf, out_png) -> dict:
    """Nutation angle against time for each craft at its largest damping ratio: the full
    equations and the averaged (energy-sink) prediction, decaying and growing."""
    require_columns(series, ("craft", "zeta", "t", "theta", "theta_slow"), "series")
    crafts = list(dict.fromkeys(series.craft))
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.6))
    axes = np.atleast_1d(fig.subplots(1, len(crafts)))
    out = {}
    for ax, craft in zip(axes, crafts, strict=True):
        zeta = series[series.craft == craft].zeta.max()
        d = series[(series.craft == craft) & (series.zeta == zeta)]
        t = d["t"].to_numpy() / 60.0
        ax.plot(t, np.degrees(d["theta"]), **_kw("full", lw=0.6))
        ax.plot(t, np.degrees(d["theta_slow"]), **_kw("slow", lw=1.4))
        row = next(r for r in rows if r["craft"] == craft and r["zeta"] == zeta)
        trend = "grows" if row["grows_full"] else "decays"
        ax.set_title(f"{craft}: $\\zeta$ = {zeta:g}, {trend}, "
                     f"$\\tau_E$ = {row['time_constant_full']:.0f} s", loc="left", fontsize=7)
        ax.set_xlabel("t (min)")
        ax.set_ylabel(r"nutation $\theta$ (deg)")
        ax.legend(fontsize=6)
        out[craft] = {"zeta": float(zeta), "trend": trend}
    save(fig, out_pdf, out_png)
    return out


@styled
def fig_spinup_torque(rows: list[dict], out_pdf, out_png) -> dict:
    """(a) rms nutation after the spin-up against the torque: full, averaged, rigid;
    (b) relative error of the averaged flow's final nutation energy and angle."""
    d = pd.DataFrame(rows).sort_values("torque")
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.6))
    a, b = fig.subplots(1, 2)
    T = d["torque"].to_numpy()
    a.semilogx(T, np.degrees(d["theta_full"]), marker="o", **_kw("full"))
    a.semilogx(T, np.degrees(d["theta_slow"]), marker="s", **_kw("slow"))
    a.semilogx(T, np.degrees(d["theta_rigid"]), **_kw("rigid"))
    a.set_xlabel(r"rotor torque $\tilde T$ (N m)")
    a.set_ylabel(r"rms nutation after spin-up (deg)")
    a.legend(fontsize=6)
    a.set_title("(a) final nutation", loc="left")
    b.loglog(T, d["energy_error"], marker="o", color="black", label="nutation energy")
    b.loglog(T, d["theta_error"], marker="s", color="0.5", ls="--", label="nutation angle")
    b.set_xlabel(r"rotor torque $\tilde T$ (N m)")
    b.set_ylabel("relative error, averaged vs full")
    b.legend(fontsize=6)
    b.set_title("(b) error of the averaged flow", loc="left")
    save(fig, out_pdf, out_png)
    return {"torques": [float(v) for v in T]}


@styled
def fig_resonance(series: pd.DataFrame, rows: list[dict], out_pdf, out_png) -> dict:
    """(a) tip angle alpha(t) through the gamma = 1 passage, slowest and fastest spin-up;
    (b) share of the modal action left nutation-like against the sweep rate d(omega_z')/dt,
    measured and Landau-Zener."""
    require_columns(series, ("torque", "t", "alpha", "theta"), "series")
    d = pd.DataFrame(rows).sort_values("sweep_rate")
    fig = Figure(figsize=(DOUBLE_COLUMN, 2.6))
    a, b = fig.subplots(1, 2)
    torques = sorted(series.torque.unique())
    for T, ls in ((torques[0], "-"), (torques[-1], "--")):
        s = series[series.torque == T]
        dur = float(d[d.torque == T]["duration"].iloc[0])
        a.plot(s["t"] / dur, np.degrees(s["alpha"]), ls=ls, lw=0.6,
               color="black" if ls == "-" else "#D55E00", label=f"T = {T:g} N m")
    a.axvline(1.0, color="0.5", lw=0.6)
    a.set_xlabel("t / spin-up duration")
    a.set_ylabel(r"tip angle $\alpha$ (deg)")
    a.legend(fontsize=6)
    a.set_title(r"(a) through $\gamma = 1$", loc="left")
    rate = d["sweep_rate"].to_numpy()
    b.semilogx(rate, d["nutation_share"], marker="o", color="black", label="full equations")
    fine = np.geomspace(rate.min(), rate.max(), 100)
    gap = float(d["gap"].iloc[0])
    b.semilogx(fine, np.exp(-np.pi * gap**2 / (2 * fine)), color="#0072B2",
               label="Landau-Zener")
    b.set_xlabel(r"sweep rate $d\omega_z'/dt$ (rad/s$^2$)")
    b.set_ylabel("nutation-like share of action")
    b.set_ylim(-0.05, 1.05)
    b.legend(fontsize=6)
    b.set_title("(b) what the passage leaves", loc="left")
    save(fig, out_pdf, out_png)
    return {"gap": gap}
