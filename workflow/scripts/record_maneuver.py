"""Rerun recording of one maneuver study (the study wildcard) from its tables."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import _common  # noqa: F401 (the rule's log gets the traceback, stderr one line)
import numpy as np

from dualspin.io import read_table
from dualspin.output.recording.maneuver import write_maneuver_recording

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
study, df = snakemake.wildcards.study, read_table(snakemake.input.table)
if study == "spin_up":
    runs = {f"torque_{T:g}": d for T, d in df.groupby("torque")}
    series = {"nutation_energy": ("nutation_energy", "full"),
              "nutation_energy_slow": ("nutation_energy", "averaged"),
              "nutation_energy_rigid": ("nutation_energy", "rigid"),
              "h_a": ("rotor_momentum", "full")}
elif study == "energy_sink":
    df = df.assign(theta_deg=np.degrees(df["theta"]), theta_slow_deg=np.degrees(df["theta_slow"]))
    runs = {f"{c}_zeta_{z:g}": d for (c, z), d in df.groupby(["craft", "zeta"])}
    series = {"theta_deg": ("nutation_deg", "full"), "theta_slow_deg": ("nutation_deg", "averaged"),
              "nutation_energy": ("nutation_energy", "full")}
else:
    df = df.assign(theta_deg=np.degrees(df["theta"]), alpha_deg=np.degrees(df["alpha"]))
    runs = {f"torque_{T:g}": d for T, d in df.groupby("torque")}
    series = {"theta_deg": ("nutation_deg", "full"), "alpha_deg": ("alpha_deg", "full"),
              "h_a": ("rotor_momentum", "full")}
write_maneuver_recording(snakemake.output.rrd, f"maneuver_{study}", runs, series,
                         snakemake.params.max_points)
logging.info("%s: %d runs", study, len(runs))
