"""The Basilisk peer claims: computed from the summaries, flipping with the numbers, rendered."""

from __future__ import annotations

import json

from test_claims import _write, results

from dualspin.output import claims as C
from dualspin.output import report
from dualspin.verdict import Verdict


def _summary(diff=1.1e-9, peer_error=6.9e-9, own_error=3.1e-10, target=1e-8) -> dict:
    return {"max_rate_diff": diff, "peer_error": peer_error, "own_error": own_error,
            "target": target, "method": "RKF78", "setting": 1e-12,
            "drift": {"basilisk": {"H_norm": 3e-13, "energy": 2e-13},
                      "dualspin": {"H_norm": 1e-15, "energy": 2e-15}}}


def _verdict(summary: dict) -> Verdict:
    res = {"peer": {"paper_eq63": summary}}
    (claim,) = C.peer_claims(res)
    return claim.check(res).verdict


def test_peer_claim_flips_with_the_numbers():
    assert _verdict(_summary()) == Verdict.REPRODUCED
    assert _verdict(_summary(diff=5e-7)) == Verdict.DIFFERS  # resolved disagreement
    assert _verdict(_summary(diff=5e-7, peer_error=1e-6)) == Verdict.INCONCLUSIVE
    assert _verdict(_summary(peer_error=None)) == Verdict.INCONCLUSIVE  # no refinement
    assert _verdict(_summary(target=1e-10)) == Verdict.INCONCLUSIVE  # not converged that far


def test_no_peer_results_no_peer_claims():
    assert C.peer_claims({}) == []


def test_report_renders_the_peer_section_from_the_summaries(tmp_path):
    res = results()
    paths = _write(res, tmp_path)
    md = report.render_markdown(res, paths)
    assert "The Basilisk peer check did not run" in md
    peer_files = []
    for case, s in (("paper_eq63", _summary()), ("far_box", _summary(diff=4e-7))):
        path = tmp_path / f"{case}.json"
        path.write_text(json.dumps(s))
        peer_files.append(str(path))
    paths["peer"] = peer_files
    res = report.load_results(paths, res["config"])
    md = report.render_markdown(res, paths)
    assert "1 reproduced, 1 differs." in md
    assert "max \\|Δω\\| 1.1e-09 rad/s" in md or "max |Δω| 1.1e-09 rad/s" in md
    assert "results/peer/far_box.json" in md
