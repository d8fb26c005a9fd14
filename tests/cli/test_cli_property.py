"""Property: a mutated valid case gives exit 0 with finite output, or exit 2 with one
error line -- never a traceback, never NaN with exit 0 -- for check, kbm and simulate."""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path

import pandas as pd
import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from dualspin.cli import main  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
VALID = yaml.safe_load((REPO / "config/cases/paper_eq63.yaml").read_text())
SHAPE = {"k1": 0.0, "k2": -0.25, "mass": 20.0, "density": 100.0, "model": "box"}
LEAVES = [("spacecraft", k) for k in VALID["spacecraft"]] + [
    ("initial", k) for k in VALID["initial"]] + [("tip", "inertia"), ("epsilon",),
                                                   ("rotor_torque",), ("name",)]

settings.register_profile("ci", derandomize=True, max_examples=60, deadline=None,
                          database=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

junk = st.one_of(st.none(), st.booleans(), st.text(max_size=4), st.integers(-10**9, 10**9),
                 st.floats(allow_nan=True, allow_infinity=True), st.lists(st.floats(), max_size=4),
                 st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))
magnitude = st.sampled_from([0.0, 1e-300, 1e-12, 1e-3, 0.5, 2.0, 1e3, 1e12, 1e300])


def _get(d, path):
    for k in path[:-1]:
        d = d[k] if isinstance(d, dict) else {}
    return d


@st.composite
def mutated(draw):
    case = copy.deepcopy(VALID)
    if draw(st.booleans()):
        case["tip"] = {"shape": dict(SHAPE)}
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(LEAVES))
        parent = _get(case, path)
        if not isinstance(parent, dict):
            continue
        key = path[-1]
        op = draw(st.sampled_from(["type", "sign", "scale", "drop", "extra", "element"]))
        value = parent.get(key)
        if op == "type":
            parent[key] = draw(junk)
        elif op == "sign" and isinstance(value, int | float):
            parent[key] = -value
        elif op == "scale" and isinstance(value, int | float):
            parent[key] = value * draw(magnitude)
        elif op == "drop":
            parent.pop(key, None)
        elif op == "extra":
            parent[draw(st.text(min_size=1, max_size=5))] = draw(junk)
        elif op == "element" and isinstance(value, list) and value:
            value[draw(st.integers(0, len(value) - 1))] = draw(st.one_of(magnitude, junk))
    return case


def _finite(obj) -> bool:
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return not isinstance(obj, float) or math.isfinite(obj)


def _strict_json(text: str):
    def refuse(name):
        raise AssertionError(f"{name} in JSON output")
    return json.loads(text, parse_constant=refuse)


@given(case=mutated())
def test_mutated_cases(case, tmp_path_factory, capsys):
    tmp = tmp_path_factory.mktemp("prop")
    path = tmp / "case.yaml"
    path.write_text(yaml.safe_dump(case, allow_unicode=True))
    runs = {
        "check": ["check", str(path)],
        "kbm": ["kbm", str(path), "--tau-end", "20", "--dtau", "0.5", "--out", str(tmp / "k.csv")],
        "simulate": ["simulate", str(path), "--t-end", "0.2", "--dt", "0.1",
                     "--out", str(tmp / "s.csv"), "--max-minutes", "0.05"],
    }
    for name, argv in runs.items():
        code = main(argv)
        captured = capsys.readouterr()
        err = captured.err.splitlines()
        assert "Traceback" not in captured.err
        assert code in (0, 2), (name, err)
        if code == 2:
            errors = [line for line in err if line.startswith("dualspin: error: ")]
            assert errors == err[-1:], (name, err)
            continue
        if name == "check":
            assert _finite(_strict_json(captured.out))
        else:
            table = pd.read_csv(tmp / ("k.csv" if name == "kbm" else "s.csv"))
            assert len(table) > 1 and bool(table.map(math.isfinite).all().all()), name
