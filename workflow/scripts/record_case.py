"""Write one case's .rrd recording from its comparison table."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.validation import recording_inputs
from dualspin.io import read_table
from dualspin.model.parameters import load_case
from dualspin.output.recording import Live, write_recording

with script_log(snakemake):
    table = read_table(snakemake.input.table).iloc[:: snakemake.params.stride]
    traj, overlays = recording_inputs(table.reset_index(drop=True))
    props = {"integrator": snakemake.params.integrator, "pipeline": {"code": snakemake.params.code}}
    # with recording.connect set, the recording is also streamed there, 200 samples at a time
    write_recording(
        snakemake.output.rrd,
        load_case(snakemake.input.case),
        traj,
        overlays,
        properties=props,
        live=Live(connect=snakemake.params.connect),
        segment=200,
    )
