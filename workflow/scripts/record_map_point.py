"""A Rerun recording of one point of the numerical map (full equations vs KBM)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import comparison_table, map_point_case, recording_inputs
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case
from dualspin.output.recording import write_recording

with script_log(snakemake):
    p, w = snakemake.params, snakemake.wildcards
    case = map_point_case(
        load_case(snakemake.input.case),
        float(w.k1),
        float(w.k2),
        p.sweep["mass"],
        p.sweep["density"],
        w.model,
    )
    nm = p.numerical_map
    table = comparison_table(case, nm["tau_end"], nm["dtau"], Integrator(**p.integrator))
    traj, overlays = recording_inputs(table)
    props = {
        "map_point": {"k1": float(w.k1), "k2": float(w.k2), "shape_model": w.model},
        "integrator": p.integrator,
        "pipeline": {"code": p.code},
    }
    write_recording(snakemake.output.rrd, case, traj, overlays, properties=props)
