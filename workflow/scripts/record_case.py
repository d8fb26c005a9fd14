"""Write one case's .rrd recording from its comparison table."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import recording_inputs
from dualspin.io import read_table
from dualspin.model.parameters import load_case
from dualspin.output.recording import write_recording

with script_log(snakemake):
    table = read_table(snakemake.input.table).iloc[:: snakemake.params.stride]
    traj, overlays = recording_inputs(table.reset_index(drop=True))
    props = {"integrator": snakemake.params.integrator, "pipeline": {"code": snakemake.params.code}}
    write_recording(
        snakemake.output.rrd, load_case(snakemake.input.case), traj, overlays, properties=props
    )
