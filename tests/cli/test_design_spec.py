"""The robust design end to end on a spec the project does not ship (the command's library
path, with fewer confirmation samples than a spec may ask for), and the command's refusal of
a bad spec before any work."""

import json
from pathlib import Path

import pytest
import yaml

from dualspin.analysis import robust
from dualspin.cli import main
from dualspin.output.commands import ROBUST_FILES, run_robust
from dualspin.output.recording import read_properties

DATA = Path(__file__).parents[1] / "data" / "designs"


def _spec(tmp_path, **tolerances):
    data = yaml.safe_load((DATA / "unseen.yaml").read_text())
    data["base"] = str(DATA / "unseen_base.yaml")
    data["tolerances"].update(tolerances)
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.slow
def test_design_spec_writes_every_output_with_its_verdicts(tmp_path):
    out = tmp_path / "out"
    spec = robust.with_confirm_samples(robust.load_spec(_spec(tmp_path)), 60)
    run_robust(spec, out)
    assert sorted(p.name for p in out.iterdir()) == sorted(ROBUST_FILES.values())
    result = json.loads((out / "design.json").read_text())
    assert result["feasible"] >= 1 and result["best"] is not None
    assert {c["samples"] for c in result["confirmation"].values()} == {60}
    assert result["confirmation"]["best"]["verdict"] == "confirmed"
    assert read_properties(out / "design_worst.rrd")["design"]


def test_design_spec_too_few_confirmation_samples_is_refused_before_work(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["design", str(_spec(tmp_path, confirm_samples=999)), "--out-dir",
                 str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dualspin: error: tolerances.confirm_samples:")
    assert not out.exists() or not any(out.iterdir())
