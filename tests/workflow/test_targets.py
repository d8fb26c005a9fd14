"""Stage group targets resolve to their stage's jobs (dry runs); every rule declares resources."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def planned_rules(target: str) -> set[str]:
    # --forceall: every job the target needs, whatever results/ already holds
    cmd = [sys.executable, "-m", "snakemake", target, "-n", "--forceall", "--quiet", "rules",
           "--cores", "1"]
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
@pytest.mark.slow  # builds the DAG (dry runs)
def test_stage_target_plans_its_stage(target, inside, outside):
    rules = planned_rules(target)
    assert target in rules and inside <= rules and not outside & rules


DECLARED = (r"^    threads: \d+$", r"^        mem_mb=\d+,$", r"^        runtime=\d+,$")


def undeclared_resources(smk_text: str) -> list[str]:
    """Rules that run a command but do not declare threads, mem_mb and runtime."""
    missing = []
    for block in re.split(r"(?m)^(?=rule )", smk_text)[1:]:
        name = block.split(":", 1)[0].removeprefix("rule ")
        runs = re.search(r"(?m)^    (script|shell|run|notebook|wrapper):", block)
        declared = all(re.search(p, block, re.M) for p in DECLARED)
        if runs and not declared:
            missing.append(name)
    return missing


def test_every_rule_declares_threads_memory_and_runtime():
    text = "".join(p.read_text() for p in sorted((REPO / "workflow/rules").glob("*.smk")))
    assert undeclared_resources(text) == []
    without = text.replace("        runtime=5,\n", "", 1)
    assert len(undeclared_resources(without)) == 1


def rules_hashing_another_script(smk_text: str) -> list[str]:
    """Rules whose ``code`` param is not the digest of the script they run
    (``code=code_digest("<script>", ...)``, as workflow/rules/common.smk defines it)."""
    wrong = []
    for block in re.split(r"(?m)^(?=rule )", smk_text)[1:]:
        name = block.split(":", 1)[0].removeprefix("rule ")
        script = re.search(r'(?m)^    script:\n        "\.\./scripts/([^"]+)"', block)
        code = re.search(r'(?m)^        code=code_digest\("([^"]+)"', block)
        if script and not (code and code.group(1) == script.group(1)):
            wrong.append(name)
    return wrong


def test_every_rule_hashes_the_code_of_its_own_script():
    text = "".join(p.read_text() for p in sorted((REPO / "workflow/rules").glob("*.smk")))
    assert rules_hashing_another_script(text) == []
    swapped = text.replace('code=code_digest("report.py")', 'code=code_digest("claims.py")')
    assert rules_hashing_another_script(swapped) == ["report"]
