"""A sub-DAG of the test config through a real SLURM scheduler (snakemake --executor slurm).

Needs a running cluster (ci/slurm-up.sh starts a single-node one; .ci/run does so and sets
DUALSPIN_SLURM_REQUIRED, which turns a missing cluster from a skip into a failure).

The SLURM run (``slurm_run``, :mod:`slurm_run`) starts from a copy of the one local run of the
test session (``workflow_run``, also the reference its outputs are compared with) and re-runs
a sub-DAG of it. Every rule instance of it must run as its own SLURM job, and every result
must equal the local run's.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
from rerun.chunk import RrdReader
from slurm_run import SUB_DAG, SUBMITTED
from workflow_run import smk

from dualspin.io import read_table

RESULTS = ("results", "paper_figures")
CHUNK_DIRS = ("results/sweep/chunks", "results/sweep/numerical_chunks")
LOCAL_RULES = {"all"}
COVERED = {"sweep_chunk": 2, "sweep_gather": 1, "fig3": 1, "record_case": 1, "report": 1}
TIMING = {"seconds", "wall_s", "basilisk_wall_s"}  # run times: differ from run to run


def jobcomp_states() -> dict[str, str] | None:
    """SLURM job id -> final state from the job completion file (None if not kept as a file)."""
    res = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True)
    conf = dict(re.findall(r"^(\w+)\s*=\s*(.*?)\s*$", res.stdout, re.M))
    if conf.get("JobCompType") != "jobcomp/filetxt" or not Path(conf["JobCompLoc"]).is_file():
        return None
    text = Path(conf["JobCompLoc"]).read_text()
    return dict(re.findall(r"JobId=(\d+) .*?JobState=(\S+)", text))


def job_stats(log: str) -> Counter:
    """Rule -> number of jobs, from the job stats table Snakemake prints before running."""
    table = log[log.index("Job stats:") :].split("\n\n")[0]
    rows = (line.split() for line in table.splitlines()[3:])
    return Counter({r[0]: int(r[1]) for r in rows if len(r) == 2 and r[0] != "total"})


@pytest.mark.slow  # a SLURM run and a local DAG run
def test_sub_dag_covers_a_scatter_gather_a_figure_a_recording_and_the_report(slurm_run):
    _, log, _ = slurm_run
    jobs = job_stats(log)
    assert {rule: jobs[rule] for rule in COVERED} == COVERED
    assert set(jobs) <= {*COVERED, "fig_validity", "all"}  # the rest is the local run's


@pytest.mark.slow  # a SLURM run and a local DAG run
def test_every_job_ran_as_its_own_slurm_job(slurm_run):
    wd, log, _ = slurm_run
    submitted = SUBMITTED.findall(log)
    ids = [jobid for jobid, _ in submitted]
    assert len(ids) == len(set(ids)), "two jobs shared a SLURM job id"
    rules = Counter(
        Path(p).relative_to(wd / ".snakemake/slurm_logs").parts[0] for _, p in submitted
    )
    expected = job_stats(log)
    assert rules == Counter({f"rule_{r}": n for r, n in expected.items() if r not in LOCAL_RULES})
    for _, path in submitted:
        assert "1 of 1 steps (100%) done" in Path(path).read_text(), path
    states = jobcomp_states()
    if states is not None:  # the cluster of ci/slurm-up.sh keeps a completion file
        assert {states.get(jobid) for jobid in ids} == {"COMPLETED"}


def _same_json(a, b) -> bool:
    """Equal JSON values (floats to 1e-12), timing fields left out."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = a.keys() - TIMING
        return keys == b.keys() - TIMING and all(_same_json(a[k], b[k]) for k in keys)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(map(_same_json, a, b))
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0) or (math.isnan(a) and math.isnan(b))
    return a == b


def _mask_timing_cells(text: str) -> str:
    """Markdown and HTML tables with the cells of timing columns blanked."""

    def html_table(table):
        heads = re.findall(r"<th[^>]*>(.*?)</th>", table.group(0), re.S)
        cols = {i for i, h in enumerate(heads) if re.sub(r"<[^>]+>", "", h).strip() in TIMING}

        def row(tr):
            index = iter(range(10**6))
            return re.sub(
                r"<td[^>]*>.*?</td>",
                lambda td: "<td></td>" if next(index) in cols else td.group(0),
                tr.group(0),
                flags=re.S,
            )

        return re.sub(r"<tr>.*?</tr>", row, table.group(0), flags=re.S)

    text = re.sub(r"<table>.*?</table>", html_table, text, flags=re.S)
    out, cols = [], None
    for line in text.splitlines():
        if not line.startswith("|"):
            cols = None
            out.append(line)
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cols is None:
            cols = {i for i, c in enumerate(cells) if c in TIMING}
        elif not set("".join(cells)) <= set("-:"):
            cells = ["" if i in cols else c for i, c in enumerate(cells)]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def _same_recording(a: Path, b: Path) -> bool:
    """Equal content per entity (row ids and chunking, which depend on timing, left out)."""

    def content(path):
        rows: dict[str, list[str]] = {}
        for chunk in RrdReader(path).stream().to_chunks():
            batch = chunk.to_record_batch()
            batch = batch.select([c for c in batch.schema.names if not c.startswith("rerun.")])
            rows.setdefault(str(chunk.entity_path), []).extend(map(repr, batch.to_pylist()))
        return {entity: sorted(r) for entity, r in rows.items()}

    return content(a) == content(b)


def _outputs(wd: Path) -> set[str]:
    files = {p for d in RESULTS for p in (wd / d).rglob("*") if p.is_file()}
    rel = {p.relative_to(wd).as_posix() for p in files}
    return {r for r in rel if not r.startswith(CHUNK_DIRS)}


@pytest.mark.slow  # a SLURM run and a local DAG run
def test_outputs_equal_the_local_run(slurm_run, workflow_run):
    wd, _, _ = slurm_run
    names = _outputs(workflow_run)
    assert _outputs(wd) == names
    for name in sorted(names):
        a, b = workflow_run / name, wd / name
        if name.endswith((".parquet", ".csv")):
            ta, tb = (read_table(p).drop(columns=TIMING, errors="ignore") for p in (a, b))
            pd.testing.assert_frame_equal(ta, tb, check_exact=False, rtol=1e-12)
        elif name.endswith(".json"):
            assert _same_json(json.loads(a.read_text()), json.loads(b.read_text())), name
        elif name.endswith(".rrd"):
            assert _same_recording(a, b), name
        elif name.endswith((".md", ".html")):
            assert _mask_timing_cells(a.read_text()) == _mask_timing_cells(b.read_text()), name
        else:
            assert a.read_bytes() == b.read_bytes(), name


def test_comparison_helpers_see_differences():
    assert _same_json({"x": [1.0, 2.0], "wall_s": 1.0}, {"x": [1.0, 2.0], "wall_s": 9.0})
    assert not _same_json({"x": [1.0, 2.0]}, {"x": [1.0, 2.0 + 1e-9]})
    assert not _same_json({"x": 1}, {"x": 1, "y": 2})
    md = "| case | rtol | seconds |\n|---|---|---|\n| a | 1e-06 | {} |\n\ntext {}"
    assert _mask_timing_cells(md.format(0.2, 1)) == _mask_timing_cells(md.format(0.9, 1))
    assert _mask_timing_cells(md.format(0.2, 1)) != _mask_timing_cells(md.format(0.2, 2))
    assert _mask_timing_cells(md.replace("1e-06", "{}").format(1, 0.2, 1)) != _mask_timing_cells(
        md.replace("1e-06", "{}").format(2, 0.2, 1)
    )
    html = "<table>\n<tr>\n<th>rtol</th>\n<th>seconds</th>\n</tr>\n<tr>\n<td>{}</td>\n"
    html += "<td>{}</td>\n</tr>\n</table>"
    assert _mask_timing_cells(html.format(1, 0.2)) == _mask_timing_cells(html.format(1, 0.7))
    assert _mask_timing_cells(html.format(1, 0.2)) != _mask_timing_cells(html.format(2, 0.2))


@pytest.mark.slow  # a SLURM run and a local DAG run
def test_jobs_write_only_declared_files(slurm_run):
    """Outside Snakemake's state, every file the SLURM jobs wrote is a declared output, log or
    benchmark of the workflow."""
    wd, _, start = slurm_run
    plan = smk(wd, "-n", "--forceall", *SUB_DAG[:2]).stdout
    declared = set()
    for files in re.findall(r"^\s+(?:output|log|benchmark): (.+)$", plan, re.M):
        declared |= {f.strip() for f in files.split(",")}
    written = {
        p.relative_to(wd).as_posix()
        for p in wd.rglob("*")
        if p.is_file() and p.stat().st_mtime >= start - 1
    }
    extra = {f for f in written - declared if not f.startswith(".snakemake/")}
    assert {f for f in extra if "__pycache__/" not in f} == set()
    assert written & declared >= {"results/sweep/kbm_map.parquet", "results/report.md"}
