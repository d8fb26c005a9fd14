"""Runs of the pipeline that must stop, each in its own copy of the workflow (no shared run):
a bad config or case file stops the dry run with one line before any job; a broken
integration, a loose integrator setting and a failing import in a script fail their rule with
the traceback in its log and no output. And the full DAG resolves with the default config.
"""

from __future__ import annotations

import pytest
import yaml
from workflow_run import copy_workflow as _copy_workflow
from workflow_run import smk

pytestmark = pytest.mark.slow  # builds or runs the DAG


def test_full_dag_resolves_with_default_config(tmp_path):
    wd = _copy_workflow(tmp_path)
    res = smk(wd, "-n", "--quiet", "rules", configfile=None)
    for rule in (
        "derive_eom",
        "derive_kbm",
        "sweep_chunk",
        "numerical_map_chunk",
        "validate_integrators",
        "integrator_study",
        "fig3",
        "fig5_8",
        "record_case",
        "report",
    ):
        assert rule in res.stdout


def test_missing_case_stops_the_dry_run(tmp_path):
    wd = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((wd / "config/test.yaml").read_text())
    cfg["validation_cases"][1] = "config/cases/missing.yaml"
    (wd / "config/missing.yaml").write_text(yaml.safe_dump(cfg))
    res = smk(wd, "-n", configfile="config/missing.yaml", check=False)
    assert res.returncode == 2
    err = res.stderr.strip().splitlines()[-1]
    assert "validation_cases[1]" in err and "config/cases/missing.yaml" in err
    assert "Traceback" not in res.stderr and "File " not in res.stderr


def test_invalid_case_stops_the_dry_run(tmp_path):
    wd = _copy_workflow(tmp_path)
    case = wd / "config/cases/far_box.yaml"
    case.write_text(case.read_text().replace("epsilon:", "epsilon: -1 #", 1))
    res = smk(wd, "-n", check=False)
    assert res.returncode == 2
    err = res.stderr.strip().splitlines()[-1]
    assert "config/cases/far_box.yaml" in err and "epsilon" in err


@pytest.mark.parametrize(
    "mutate, needle",
    [
        (lambda c: c["sweep"].pop("k1"), "k1"),
        (lambda c: c["validation"].update(t_end="long"), "t_end"),
        (lambda c: c["sweep"].update(shape_models=["sphere"]), "sphere"),
        (lambda c: c["sweep"]["k2"].update(n=0), "n"),
        (lambda c: c["numerical_map"]["k1"].update(min=0.5, max=-0.5), "numerical_map.k1"),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, mutate, needle):
    wd = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((wd / "config/config.yaml").read_text())
    mutate(cfg)
    (wd / "config/config.yaml").write_text(yaml.safe_dump(cfg))
    res = smk(wd, configfile=None, check=False)
    assert res.returncode != 0
    assert needle in res.stdout + res.stderr
    assert not (wd / "results/derivation").exists()


def test_validation_rule_fails_on_a_broken_integration(tmp_path):
    """A loose study tolerance that breaks the drift bound stops the run; no table is written.

    The settings in use pass the gate (their drift is far below the bound); the study fails."""
    wd = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((wd / "config/test.yaml").read_text())
    cfg["validation"].update(rtols=[1.0e-3, 1.0e-4], drift_bound=1.0e-12)
    (wd / "config/broken.yaml").write_text(yaml.safe_dump(cfg))
    target = "results/validation/integrators.csv"
    res = smk(wd, target, configfile="config/broken.yaml", check=False)
    assert res.returncode != 0
    assert "drifts by" in res.stdout + res.stderr
    assert not (wd / target).exists()
    assert (wd / "results/validation/integrators_verdict.json").exists()  # the gate passed
    # the rule's log holds the full traceback of the failing script
    log = (wd / "logs/integrator_study.log").read_text()
    assert "Traceback (most recent call last)" in log
    assert "ValidationFailed: integrator validation failed" in log


def test_a_failing_import_in_a_script_reaches_the_rule_log(tmp_path):
    """An exception raised while a script's own imports run is logged once in the rule log."""
    wd = _copy_workflow(tmp_path)
    script = wd / "workflow/scripts/tip_inertia.py"
    text = script.read_text()
    script.write_text(text.replace("from _common import script_log\n",
                                   "from _common import script_log\n\nimport no_such_module\n"))
    target = "results/derivation/tip_inertia.json"
    res = smk(wd, target, check=False)
    assert res.returncode != 0
    log = (wd / "logs/tip_inertia.log").read_text()
    assert log.count("Traceback (most recent call last)") == 1
    assert "ModuleNotFoundError: No module named 'no_such_module'" in log
    assert not (wd / target).exists()


def test_loose_integrator_settings_fail_the_gate(tmp_path):
    """config.integrator.rtol 1e-4: the settings every later rule uses fail the validation."""
    wd = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((wd / "config/test.yaml").read_text())
    cfg["integrator"] = {"method": "DOP853", "rtol": 1.0e-4, "atol": 1.0e-6}
    (wd / "config/loose.yaml").write_text(yaml.safe_dump(cfg))
    target = "results/validation/integrators_verdict.json"
    res = smk(wd, target, configfile="config/loose.yaml", check=False)
    assert res.returncode != 0
    log = (wd / "logs/validate_integrators.log").read_text()
    assert "used solve_ivp DOP853 rtol=0.0001" in log and "> truth_accuracy" in log
    assert not (wd / target).exists()
