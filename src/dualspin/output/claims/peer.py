"""Beyond the paper: the same craft in Basilisk, one claim per compared case."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from dualspin.analysis import peer
from dualspin.output.claims.base import Claim, finite, template
from dualspin.verdict import Outcome, Verdict


def _peer_check(case: str) -> Callable[[Mapping], Outcome]:
    def check(results: Mapping) -> Outcome:
        s = results["peer"][case]
        values = {k: s.get(k) for k in ("max_rate_diff", "peer_error", "own_error", "target",
                                        "method", "setting")}
        values["case"] = case
        values["drift"] = s["drift"]
        numbers = [values[k] for k in ("max_rate_diff", "peer_error", "own_error", "target")]
        if not finite(*numbers):
            return Outcome(Verdict.INCONCLUSIVE, values)
        return Outcome(Verdict(peer.verdict(*(float(x) for x in numbers))), values)

    return check


def peer_claim(case: str) -> Claim:
    """dualspin's full equations against Basilisk for one case (computed by
    :func:`dualspin.analysis.peer.verdict`)."""
    return Claim(
        key=f"peer_{case}",
        statement=f"{case}: dualspin's full equations agree with the multibody engine "
        "Basilisk (hub + spinning bodies) in the rates",
        paper="(beyond the paper)",
        reads=("peer: max_rate_diff, peer_error, own_error, target, drift",),
        tolerance="agreement within peer.target when both codes are converged below it "
        "(Basilisk: its last refinement change; dualspin: its change at rtol/100); a larger "
        "difference counts only when resolved, above 3 x both codes' errors together",
        template=template("peer"),
        check=_peer_check(case),
        case=case,
    )


def peer_claims(results: Mapping) -> list[Claim]:
    """One claim per case compared with Basilisk (none when the peer check did not run)."""
    return [peer_claim(c) for c in results.get("peer", {})]
