"""config/README.md is generated from the schema, and every config key is described."""

from __future__ import annotations

import copy
from pathlib import Path

import yaml

from dualspin import configdoc

REPO = Path(__file__).resolve().parents[2]
SCHEMA = yaml.safe_load((REPO / configdoc.SCHEMA).read_text())


def _load(rel):
    return yaml.safe_load((REPO / rel).read_text())


def test_committed_config_readme_is_the_generated_one():
    text = configdoc.generate(REPO / configdoc.SCHEMA, REPO / configdoc.FULL, REPO / configdoc.TEST)
    text = text.replace((REPO / configdoc.SCHEMA).as_posix(), configdoc.SCHEMA.as_posix())
    assert (REPO / configdoc.OUTPUT).read_text() == text


def test_every_key_of_both_presets_is_described():
    for preset in (configdoc.FULL, configdoc.TEST):
        assert configdoc.missing_descriptions(SCHEMA, _load(preset)) == []


def test_a_key_without_description_is_found():
    schema = copy.deepcopy(SCHEMA)
    del schema["properties"]["validation"]["properties"]["dt"]["description"]
    del schema["$defs"]["axis"]["properties"]["n"]["description"]
    config = _load(configdoc.FULL)
    missing = configdoc.missing_descriptions(schema, config)
    assert "validation.dt" in missing
    assert {"sweep.k1.n", "sweep.cut_k2.n", "numerical_map.k2.n"} <= set(missing)
    config["sweep"]["undocumented"] = 1
    assert "sweep.undocumented" in configdoc.missing_descriptions(SCHEMA, config)


def test_every_key_is_a_row_with_both_values():
    text = (REPO / configdoc.OUTPUT).read_text()
    row = next(line for line in text.splitlines() if line.startswith("| `validation.t_end`"))
    cells = [c.strip() for c in row.strip("|").split(" | ")]
    assert cells[2:4] == ["`30.0`", "`5.0`"]
    assert "| `sweep.k1` | axis (see below) | `{min: -0.95, max: 0.95, n: 191}`" in text


def test_check_flags_a_stale_readme_and_bad_paths(tmp_path, capsys):
    stale = tmp_path / "README.md"
    stale.write_text("old\n")
    args = ["--schema", str(REPO / configdoc.SCHEMA), "--full", str(REPO / configdoc.FULL)]
    args += ["--test", str(REPO / configdoc.TEST), "--output", str(stale)]
    assert configdoc.main([*args, "--check"]) == 1
    assert configdoc.main(args) == 0
    assert configdoc.main([*args, "--check"]) == 0
    assert configdoc.main([*args, "--full", str(tmp_path / "none.yaml")]) == 2
    assert capsys.readouterr().err.strip().endswith("none.yaml")
