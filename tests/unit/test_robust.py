"""The robust design tool: spec validation, quantiles, verdicts, binding requirement, the
search and its confirmation with the full equations on independent samples."""

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.stats import binom

from dualspin.analysis import robust as R
from dualspin.errors import ParameterError
from dualspin.verdict import Verdict

DATA = Path(__file__).parents[1] / "data" / "designs"
UNSEEN = DATA / "unseen.yaml"


def _spec(**over):
    data = yaml.safe_load(UNSEEN.read_text())
    for key, value in over.items():
        node = data
        *path, last = key.split("/")
        for k in path:
            node = node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    return data


# -- spec validation: every bad key gets one line naming it --------------------------------
BAD = [  # (mutation path, value, expected key)
    ("bogus", 1, "bogus"),
    ("base", 3, "base"),
    ("base", "missing.yaml", "base"),
    ("variables/spacecraft.K_y/min", "x", "variables.spacecraft.K_y.min"),
    ("variables/spacecraft.K_y/max", 10.0, "variables.spacecraft.K_y.max"),
    ("variables/spacecraft.K_y/n", 1, "variables.spacecraft.K_y.n"),
    ("variables/spacecraft.K_y/scale", "cubic", "variables.spacecraft.K_y.scale"),
    ("variables/spacecraft.L", {"min": 1.0, "max": 2.0}, "variables.spacecraft.L"),
    ("variables/tip.shape.k2/max", 1.0, "variables.tip.shape.k2.max"),
    ("variables/tip.shape.mass/min", -1.0, "variables.tip.shape.mass.min"),
    ("requirements/pointing/max_deg", -0.1, "requirements.pointing.max_deg"),
    ("requirements/pointing/boresight", [1, 0], "requirements.pointing.boresight"),
    ("requirements/pointing/boresight", [0, 0, 0], "requirements.pointing.boresight"),
    ("requirements/resonance_margin/min", True, "requirements.resonance_margin.min"),
    ("requirements/decay_time/max", 10, "requirements.decay_time.max"),
    ("requirements/tip_mass", {}, "requirements.tip_mass.max_kg"),
    ("tolerances/confidence", 1.0, "tolerances.confidence"),
    ("tolerances/samples", 5, "tolerances.samples"),
    ("tolerances/seed", None, "tolerances.seed"),
    ("tolerances/confirm_samples", 100, "tolerances.confirm_samples"),
    ("tolerances/parameters/spacecraft.K_y/kind", "percent",
     "tolerances.parameters.spacecraft.K_y.kind"),
    ("tolerances/parameters/spacecraft.K_y/value", -0.1,
     "tolerances.parameters.spacecraft.K_y.value"),
    ("tolerances/parameters/spacecraft.L", {"kind": "relative", "value": 0.1},
     "tolerances.parameters.spacecraft.L"),
    ("objective", ["speed"], "objective[0]"),
    ("objective", ["pointing", "pointing"], "objective"),
    ("objective", [], "objective"),
    ("variant", "best", "variant"),
]


@pytest.mark.parametrize(("path", "value", "key"), BAD, ids=[b[2] + "-" + b[0] for b in BAD])
def test_bad_spec_key_named(path, value, key):
    with pytest.raises(ParameterError) as err:
        R.spec_from_dict(_spec(**{path: value}), UNSEEN)
    assert err.value.key == key, str(err.value)
    assert "\n" not in str(err.value)


def test_cli_bad_spec_one_line(tmp_path, capsys):
    from dualspin.cli import main

    data = _spec(**{"tolerances/samples": 5, "base": str(DATA / "unseen_base.yaml")})
    spec = tmp_path / "bad.yaml"
    spec.write_text(yaml.safe_dump(data))
    assert main(["design", str(spec), "--out-dir", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dualspin: error: tolerances.samples:")
    assert not (tmp_path / "d" / "design.json").exists()


# -- quantiles from order statistics -----------------------------------------------------
def test_min_samples_is_where_the_maximum_becomes_a_bound():
    assert R.min_samples(0.99, 0.95) == 299
    assert R.min_samples(0.9, 0.95) == 29
    for p, c in ((0.99, 0.95), (0.9, 0.95), (0.95, 0.99)):
        n = R.min_samples(p, c)
        assert R.order_statistics(n, p, c)[2] is not None
        assert R.order_statistics(n - 1, p, c)[2] is None


@pytest.mark.parametrize("n", [50, 300, 1000])
def test_order_statistic_ranks_cover_the_quantile(n):
    p, c = 0.9, 0.95
    lo, mid, hi = R.order_statistics(n, p, c)
    assert lo <= mid <= hi
    # X_(hi) >= q_p  iff fewer than hi samples fall below q_p
    assert binom.cdf(hi - 1, n, p) >= c > binom.cdf(hi - 2, n, p)
    assert binom.sf(lo - 1, n, p) >= c > binom.sf(lo, n, p)


def test_quantiles_orient_minimum_requirements_and_mask_as_worst():
    v = np.arange(1.0, 101.0)[None, :]
    q = R.quantiles("pointing", v, 0.9, 0.95)
    assert q["quantile"][0] == 90.0 and q["confident"][0] > 90.0 > q["optimistic"][0]
    m = R.quantiles("resonance_margin", v, 0.9, 0.95)
    assert m["quantile"][0] == 11.0 and m["confident"][0] < 11.0 < m["optimistic"][0]
    v[0, :20] = np.nan  # masked samples count as the worst
    assert R.quantiles("pointing", v, 0.9, 0.95)["confident"][0] == np.inf
    assert R.quantiles("resonance_margin", v, 0.9, 0.95)["confident"][0] == -np.inf


# -- verdicts flip with the numbers ---------------------------------------------------------
@pytest.mark.parametrize(("name", "confident", "optimistic", "limit", "word"), [
    ("pointing", 0.30, 0.28, 0.31, Verdict.CONFIRMED),
    ("pointing", 0.32, 0.30, 0.31, Verdict.INCONCLUSIVE),
    ("pointing", 0.34, 0.32, 0.31, Verdict.REFUTED),
    ("pointing", np.nan, 0.30, 0.31, Verdict.INCONCLUSIVE),
    ("resonance_margin", 0.25, 0.30, 0.2, Verdict.CONFIRMED),
    ("resonance_margin", 0.15, 0.25, 0.2, Verdict.INCONCLUSIVE),
    ("resonance_margin", 0.10, 0.15, 0.2, Verdict.REFUTED),
    ("decay_time", np.inf, np.inf, 100.0, Verdict.REFUTED),
])
def test_verdict_flips(name, confident, optimistic, limit, word):
    v = R.verdict(name, confident, optimistic, limit)
    assert v["verdict"] == word
    if word == Verdict.REFUTED and np.isfinite(optimistic):
        assert v["by"] == pytest.approx(abs(optimistic - limit))


def test_overall_names_the_refuted_requirement():
    ok, bad = {"verdict": Verdict.CONFIRMED, "by": None}, {"verdict": Verdict.REFUTED, "by": 0.02}
    assert R.overall({"a": ok, "b": ok})["verdict"] == Verdict.CONFIRMED
    assert R.overall({"a": ok, "b": {"verdict": Verdict.INCONCLUSIVE, "by": None}})["verdict"] \
        == Verdict.INCONCLUSIVE
    out = R.overall({"a": {"verdict": Verdict.INCONCLUSIVE, "by": None}, "b": bad})
    assert (out["verdict"], out["requirement"], out["by"]) == (Verdict.REFUTED, "b", 0.02)


def test_judge_flips_with_altered_full_equation_samples():
    spec = R.spec_from_dict(_spec(), UNSEEN)
    n = 1000
    base = {"sample": np.arange(n), "valid": np.ones(n, bool), "tau_end": np.full(n, 400.0),
            "dtau": np.full(n, 0.1), "pointing_resolution": np.zeros(n),
            "pointing": np.full(n, 0.2), "resonance_margin": np.full(n, 0.5),
            "decay_time": np.full(n, 1000.0), "tip_mass": np.full(n, 14.0)}
    assert R.judge(spec, {}, base)["verdict"] == Verdict.CONFIRMED
    worse = copy.deepcopy(base)
    worse["decay_time"][:] = 3000.0
    out = R.judge(spec, {}, worse)
    assert (out["verdict"], out["requirement"]) == (Verdict.REFUTED, "decay_time")
    assert out["by"] == pytest.approx(500.0)
    edge = copy.deepcopy(base)  # 10 % of the samples beyond the limit: p = 0.9 undecided
    edge["pointing"][:100] = 0.3
    assert R.judge(spec, {}, edge)["verdict"] == Verdict.INCONCLUSIVE
    masked = copy.deepcopy(base)
    masked["valid"][:200] = False
    masked["pointing"][:200] = np.nan
    assert R.judge(spec, {}, masked)["verdict"] == Verdict.REFUTED


# -- Pareto front, knee, binding requirement ---------------------------------------------
def test_pareto_front_and_knee():
    a = np.array([1.0, 2.0, 3.0, 2.5, 4.0, 1.5])
    b = np.array([5.0, 2.0, 1.0, 3.0, 0.5, 6.0])
    front = R.pareto_front(a, b)
    assert front.tolist() == [0, 1, 2, 4]
    assert R.knee(a[front], b[front]) == 1


def test_binding_requirement_rules():
    f = {"realisable": np.array([0, 0, 0, 0], bool), "pointing": np.array([1, 1, 1, 0], bool),
         "decay_time": np.array([0, 1, 1, 1], bool)}
    b = R.binding(f)
    assert b["requirement"] == "pointing" and b["counts"]["pointing"]["alone"] == 1
    f["decay_time"][0] = True
    f["pointing"][3] = True  # every candidate fails both: the most-failed one binds
    f["decay_time"][3] = True
    b = R.binding(f)
    assert b["counts"]["pointing"]["alone"] == 0 and "no candidate" in b["rule"]


# -- the search -------------------------------------------------------------------------------
def test_samples_are_deterministic_and_streams_independent():
    spec = R.spec_from_dict(_spec(), UNSEEN)
    a, b = R.draw(spec, 50, R.SEARCH), R.draw(spec, 50, R.SEARCH)
    c = R.draw(spec, 50, R.CONFIRM)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not any(np.allclose(a[k], c[k]) for k in a)


@pytest.fixture(scope="module")
def unseen():
    spec = R.load_spec(UNSEEN)
    return spec, *R.search(spec)


def test_feasible_designs_meet_every_requirement_on_the_closed_form(unseen):
    spec, result, table = unseen
    assert result["feasible"] >= 1 and result["best"] is not None
    feas = table["feasible"]
    for name, limit in spec.requirements.items():
        assert np.all(R.meets(name, table[f"{name}_confident"][feas], limit))
    assert result["best"]["variables"]["tip.shape.mass"] <= spec.requirements["tip_mass"]
    # a masked nominal is never feasible
    assert not np.any(feas & ~table["nominal_valid"])


def test_infeasible_spec_names_the_binding_requirement():
    spec = R.spec_from_dict(_spec(**{"requirements/decay_time/max_s": 20.0}), UNSEEN)
    result, _ = R.search(spec)
    assert result["feasible"] == 0 and result["best"] is None
    assert result["no_feasible_design"]["requirement"] == "decay_time"
    assert result["pareto"] == [] and R.chosen(result) == {}


def test_robust_answer_differs_from_the_nominal_one():
    """Tolerances on K_y push the nominal optimum (the fastest decay, next to the resonance
    band) across the margin; the robust one lies elsewhere."""
    data = _spec(**{"requirements/resonance_margin/min": 0.15,
                    "tolerances/parameters/spacecraft.K_y/value": 0.2})
    spec = R.spec_from_dict(data, UNSEEN)
    result, table = R.search(spec)
    assert result["best"] is not None and result["nominal_best"] is not None
    assert result["robust_differs_from_nominal"]
    assert result["best"]["index"] != result["nominal_best"]["index"]
    assert not result["nominal_best"]["robust_feasible"]


# -- confirmation with the full equations on independent samples ------------------------------
@pytest.mark.slow
def test_reported_designs_hold_in_the_full_equations_on_independent_samples(unseen):
    spec, result, _ = unseen
    other = R.spec_from_dict(_spec(**{"tolerances/seed": 12345}), UNSEEN)  # independent
    n = 300
    for label, row in R.chosen(result).items():
        if label == "nominal":  # the nominal optimum is confirmed to show how it fails
            continue
        full = R.confirm_samples(other, row["variables"], 0, n)
        assert full["valid"].all(), label
        p, c = spec.confidence, spec.statement_confidence
        for name, limit in spec.requirements.items():
            q = R.quantiles(name, full[name][None, :], p, c)
            assert R.meets(name, q["quantile"][0], limit), (label, name, q)
        assert math.isfinite(full["pointing"].max())
