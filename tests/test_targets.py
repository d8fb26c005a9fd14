"""The stage group targets resolve to their stage's jobs only (dry runs of the full config)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def planned_rules(target: str) -> set[str]:
    cmd = [sys.executable, "-m", "snakemake", target, "-n", "--quiet", "rules", "--cores", "1"]
    cmd += ["--workflow-profile", "none", "--directory", str(REPO)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    rows = (line.split() for line in res.stdout.splitlines())
    return {r[0] for r in rows if len(r) == 2 and r[1].isdigit() and r[0] != "total"}


@pytest.mark.parametrize(
    "target, inside, outside",
    [
        ("audit", {"derive_eom", "derive_kbm", "errata", "tip_inertia"}, {"sweep_chunk"}),
        ("figures", {"fig3", "fig4", "fig5_8", "fig_validity"}, {"report", "record_case"}),
    ],
)
def test_stage_target_plans_its_stage(target, inside, outside):
    rules = planned_rules(target)
    assert target in rules and inside <= rules and not outside & rules
