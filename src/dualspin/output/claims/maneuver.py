"""Beyond the paper: rotor torque and beam damping, the four maneuver claims.

Each verdict is computed by :mod:`dualspin.analysis.maneuver` (``verdict_*``) from the
studies' rows; these claims are the one path to it, for the report and for the
``maneuver_claims`` rule alike (:mod:`dualspin.output.report_maneuver`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

from dualspin.analysis import maneuver as mv
from dualspin.output.claims.base import Claim, template
from dualspin.verdict import Outcome, Verdict


def _maneuver_check(result: str, verdict: Callable[[list], dict]) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        rows = results[result]
        v = verdict(rows)
        return Outcome(Verdict(v["verdict"]), {**v, "rows": rows, "deg": math.degrees(1)})

    return check


MANEUVER_CLAIMS = (
    Claim(
        key="spinup_flexible_vs_rigid",
        statement="Beyond the paper: " + mv.STATEMENTS["spinup_flexible_vs_rigid"],
        paper="(not in the paper: its rotor is free)",
        reads=("maneuver_spin_up: torque, theta_full, theta_rigid",),
        tolerance="2 %, the paper's own criterion for closed form against integration",
        template=template("spinup_flexible_vs_rigid"),
        check=_maneuver_check("maneuver_spin_up", mv.verdict_flexible_vs_rigid),
    ),
    Claim(
        key="averaged_vs_full",
        statement="Beyond the paper: " + mv.STATEMENTS["averaged_vs_full"],
        paper="(not in the paper)",
        reads=("maneuver_spin_up: torque, energy_error, theta_error",),
        tolerance="2 % at the smallest torque; the error must not grow as the torque falls",
        template=template("averaged_vs_full"),
        check=_maneuver_check("maneuver_spin_up", mv.verdict_averaged_vs_full),
    ),
    Claim(
        key="energy_sink",
        statement="Beyond the paper: " + mv.STATEMENTS["energy_sink"],
        paper="(not in the paper: no dissipation)",
        reads=("maneuver_energy_sink: craft, zeta, time_constant_slow, time_constant_full, "
               "grows_slow, grows_full, platform_rate, H_over_A",),
        tolerance="5 % on the time constant (averaging neglects O(zeta) corrections); the "
                  "sign from both the average and the full equations",
        template=template("energy_sink"),
        check=_maneuver_check("maneuver_energy_sink", mv.verdict_energy_sink),
    ),
    Claim(
        key="resonance_passage",
        statement="Beyond the paper: " + mv.STATEMENTS["resonance_passage"],
        paper="(not in the paper: gamma is fixed)",
        reads=("maneuver_resonance: torque, sweep_rate, nutation_share, landau_zener_share, "
               "theta_full, theta_rigid, free_torsion_amplitude, gap, torsion_frequency",),
        tolerance="the estimate's own neglected order, the least frequency gap over the "
                  "torsion frequency",
        template=template("resonance_passage"),
        check=_maneuver_check("maneuver_resonance", mv.verdict_resonance),
    ),
)
