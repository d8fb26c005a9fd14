"""The README's performance table is rendered from docs/bench.json, never typed."""

from __future__ import annotations

import copy
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def table():
    spec = importlib.util.spec_from_file_location(
        "performance_table", ROOT / "benchmarks" / "performance_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench():
    return json.loads((ROOT / "docs" / "bench.json").read_text(encoding="utf-8"))


def test_readme_table_is_the_rendering_of_docs_bench_json(table):
    assert table.main(["--check"]) == 0


def test_table_follows_the_numbers_and_goal_verdicts(table, bench):
    text = table.render(bench)
    fused = bench["kbm"]["sizes"][-1]["fused"]["points_per_s"]
    assert f"**{fused / 1e6:.1f} million points/s**" in text
    slow = copy.deepcopy(bench)
    slow["kbm"]["sizes"][-1]["fused"]["points_per_s"] = 3.0e6
    slow["goals"]["kbm_points_per_s"].update(measured=3.0e6, met=False)
    row = next(r for r in table.render(slow).splitlines() if r.startswith("| KBM coefficients"))
    assert "**3.0 million points/s**" in row and row.endswith("≥ 25 million: **not met** |")
    flow = copy.deepcopy(bench)
    flow["slow_flow"].update(speedup_vs_baseline=500.0, speedup_vs_fast_path=2.0)
    assert "≥ 1,000×: **not met** |" in table.render(flow)
    flow["slow_flow"].update(speedup_vs_baseline=5000.0, speedup_vs_fast_path=2000.0)
    assert "≥ 1,000×: met against both |" in table.render(flow)


def test_check_fails_when_the_readme_block_is_stale(table, bench, tmp_path, monkeypatch):
    stale = copy.deepcopy(bench)
    stale["numerical_map"]["map101_seconds"] *= 2.0
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(stale), encoding="utf-8")
    assert table.main(["--check", "--bench", str(path)]) == 1


def test_fresh_clone_rows_follow_the_measured_times_and_load(table, bench):
    entry = {"commit": "0123456789abcdef", "wall_s": 341.0, "returncode": 0,
             "load_average_before": [0.5, 0.4, 0.3], "load_average_after": [2.1, 1.0, 0.5],
             "load_1min_during": {"mean": 1.9, "max": 2.4, "samples": 30}}
    fresh = copy.deepcopy(bench)
    fresh["fresh_clone"] = {
        "ci": {**entry, "command": ".ci/run", "pytest_s": 250.0, "summary": "9 passed in 250s"},
        "reproduce": {**entry, "command": "python3 bootstrap.py reproduce", "wall_s": 190.0,
                      "setup_s": 20.0, "snakemake_s": 170.0, "jobs": 61},
    }
    rows = [r for r in table.render(fresh).splitlines() if "from a fresh clone" in r]
    assert len(rows) == 2
    assert "**3 min 10 s**" in rows[0] and "61 Snakemake jobs 2 min 50 s" in rows[0]
    assert rows[0].endswith("≤ 3 min idle: **not met** |")
    assert "**5 min 41 s**" in rows[1] and rows[1].endswith("≤ 6 min idle: met |")
    assert "1.9 on average (max 2.4)" in rows[1] and "0.5 before" in rows[1]
    fresh["fresh_clone"]["reproduce"]["command"] += " --configfile config/test.yaml"
    row = next(r for r in table.render(fresh).splitlines() if "reproduction from" in r)
    assert row.endswith("applies to the full config, not measured here |")
