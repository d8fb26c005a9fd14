"""Closed-form search of one design spec: the candidate table and the search result."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.robust import load_spec, with_confirm_samples
from dualspin.io import write_json
from dualspin.output.commands import robust_search

with script_log(snakemake):
    p = snakemake.params
    spec = with_confirm_samples(load_spec(snakemake.input.spec), p.confirm_samples or None)
    result = robust_search(spec, snakemake.output.candidates)
    write_json(result, snakemake.output.search)
