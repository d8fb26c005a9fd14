"""The docs' findings section is rendered from a claims table, never typed (docs/_ext)."""

import copy
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location("findings", ROOT / "docs" / "_ext" / "findings.py")
findings = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(findings)

SNAPSHOT = json.loads(findings.SNAPSHOT.read_text(encoding="utf-8"))


def _section(text: str, heading: str) -> str:
    start = text.index(heading) + len(heading)
    end = text.find("\n## ", start)
    return text[start:] if end < 0 else text[start:end]


def test_report_page_findings_hold_no_typed_number():
    section = _section((ROOT / "docs" / "report.md").read_text(encoding="utf-8"),
                       "## What the reproduction finds")
    assert "{include} _generated/findings.md" in section
    prose = section.replace("_generated/findings.md", "")
    assert not re.search(r"\d", prose), "a number typed into the findings section"


def test_conf_renders_the_findings_page_from_the_module():
    conf = (ROOT / "docs" / "conf.py").read_text(encoding="utf-8")
    assert '_write("findings.md", _findings())' in conf
    assert "findings.section(ROOT)" in conf


def test_snapshot_names_the_full_run_it_was_copied_from():
    src = SNAPSHOT["source"]
    assert re.fullmatch(r"[0-9a-f]{40}", src["commit"])
    assert src["configfile"] == "config/config.yaml"
    keys = {"key", "table", "statement", "verdict", "label", "quantity", "paper",
            "reproduced", "band"}
    assert SNAPSHOT["claims"] and all(keys <= set(r) for r in SNAPSHOT["claims"])


def test_every_claim_of_the_table_is_on_the_page_with_its_verdict():
    page = findings.render(SNAPSHOT["claims"], "source")
    rows = [line for line in page.splitlines() if line.startswith("| ") and "**" in line]
    assert len(rows) == len(SNAPSHOT["claims"])
    for r, line in zip(SNAPSHOT["claims"], rows, strict=True):
        assert line.startswith(f"| {' '.join(r['statement'].split())} |")
        assert line.endswith(f"{findings.badge(r['verdict'])} |")
        assert f"| {findings.number(r['reproduced'])} |" in line
    n = sum(r["verdict"] == "reproduced" for r in SNAPSHOT["claims"])
    assert f"Of {len(rows)} claims: {n} ✓ **reproduced**," in page


def test_perturbing_the_table_changes_the_page():
    table = copy.deepcopy(SNAPSHOT["claims"])
    before = findings.render(table, "source")
    eq63 = next(r for r in table if r["key"] == "eq63")
    eq63["reproduced"] = 123456.0
    eq63["verdict"] = "reproduced"
    after = findings.render(table, "source")
    assert after != before
    line = next(ln for ln in after.splitlines() if ln.startswith("| Eq 63:"))
    assert "| 1.23e+05 |" in line and line.endswith("✓ **reproduced** |")
    n = sum(r["verdict"] == "reproduced" for r in table)
    assert f"{n} ✓ **reproduced**" in after


def test_a_run_in_the_checkout_is_preferred_to_the_snapshot(tmp_path):
    table = copy.deepcopy(SNAPSHOT["claims"][:2])
    table[0]["reproduced"] = 4.5
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "claims.json").write_text(json.dumps(table), encoding="utf-8")
    own = findings.section(tmp_path)
    assert "run in this checkout" in own and "| 4.5 |" in own and "Of 2 claims" in own
    snap = findings.section(tmp_path / "elsewhere")
    assert f"commit `{SNAPSHOT['source']['commit'][:7]}`" in snap
    assert f"Of {len(SNAPSHOT['claims'])} claims" in snap


@pytest.mark.parametrize(("b", "text"), [
    (None, "—"), ([0.0, 0.02], "0 to 0.02"), ([5.0, 5.0], "5"), ([0.0016, None], "≥ 0.0016"),
    ([None, 1.0], "≤ 1"),
])
def test_band_text(b, text):
    assert findings.band(b) == text


def test_a_verdict_that_is_not_a_claim_verdict_is_refused():
    table = copy.deepcopy(SNAPSHOT["claims"][:1])
    table[0]["verdict"] = "confirmed"
    with pytest.raises(ValueError, match=table[0]["key"]):
        findings.render(table, "source")


def test_snapshot_copies_a_clean_clone_with_its_commit(tmp_path):
    import subprocess

    run = tmp_path / "run"
    (run / "results").mkdir(parents=True)
    (run / "results" / "claims.json").write_text(json.dumps(SNAPSHOT["claims"][:1]))
    git = ["git", "-C", str(run)]
    subprocess.run(["git", "init", "-q", str(run)], check=True)
    (run / "src").mkdir()
    (run / "src" / "a.py").write_text("x = 1\n")
    subprocess.run([*git, "add", "src"], check=True)
    subprocess.run([*git, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "a"],
                   check=True)
    head = subprocess.run([*git, "rev-parse", "HEAD"], check=True, capture_output=True,
                          text=True).stdout.strip()
    out = tmp_path / "snap.json"
    data = findings.snapshot(run, out, "config/config.yaml")
    assert json.loads(out.read_text()) == data and data["source"]["commit"] == head
    (run / "src" / "a.py").write_text("x = 2\n")  # sources no longer those of the commit
    with pytest.raises(SystemExit, match="differ from commit"):
        findings.snapshot(run, out, "config/config.yaml")


def test_the_peer_guide_states_the_basilisk_differences_from_the_table():
    page = findings.render(SNAPSHOT["claims"], "source", only="peer")
    peer = [r for r in SNAPSHOT["claims"] if r["table"] == "peer"]
    rows = [line for line in page.splitlines() if line.startswith("| ") and "**" in line]
    assert peer and len(rows) == len(peer) and "Of " not in page
    for r, line in zip(peer, rows, strict=True):
        assert f"| {findings.number(r['reproduced'])} |" in line
    guide = (ROOT / "docs" / "guide" / "peer.md").read_text(encoding="utf-8")
    assert "{include} ../_generated/peer_findings.md" in guide
    for r in peer:  # no reproduced difference typed into the guide
        assert findings.number(r["reproduced"]) not in guide
        short = f"{r['reproduced']:.1e}"
        assert short not in guide and short.replace("e-0", "e-") not in guide
