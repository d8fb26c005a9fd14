"""One scatter chunk of a design spec's full-equation confirmation: its share of the samples."""

import json
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.robust import confirm_chunk, load_spec, with_confirm_samples
from dualspin.io import write_table

with script_log(snakemake):
    import pandas as pd

    p, w = snakemake.params, snakemake.wildcards
    spec = with_confirm_samples(load_spec(snakemake.input.spec), p.confirm_samples or None)
    result = json.loads(open(snakemake.input.search).read())
    cols = confirm_chunk(spec, result, int(w.i), int(w.n), p.integrator["rtol"],
                         p.integrator["atol"], threads=snakemake.threads)
    table = pd.DataFrame(cols) if cols else pd.DataFrame({"design": [], "sample": []})
    write_table(table, snakemake.output[0], key="chunk")
