"""``dualspin check``: validate a case and print its derived quantities as JSON."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING

from dualspin.cli import shared
from dualspin.errors import ResonanceRefusal

if TYPE_CHECKING:
    from dualspin.model.parameters import Case


def add(sub) -> None:
    """Declare the ``check`` subcommand and its arguments on ``sub`` (subparsers)."""
    c = sub.add_parser("check", help="validate a case and print its derived quantities (JSON)",
                       description="Validate a case; print its Eq 14 quantities, gamma, "
                       "omega_z' and warnings as JSON on stdout (warnings also on stderr).",
                       formatter_class=shared.formatter)
    shared.add_case(c)


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin check``: the JSON on stdout, the warnings also on stderr."""
    from dualspin.model.parameters import EPSILON_RANGE
    from dualspin.model.scaling import barred, barred_initial

    case = shared.load(args)
    bar = barred(case)
    k1, k2 = case.k
    resonance = resonance_warnings(case)
    for w in resonance:
        shared.warn(w)
    info = {
        "case": case.name,
        "tip_inertia": [case.Ix, case.Iy, case.Iz],
        "k1": k1,
        "k2": k2,
        "omega_z_prime": bar.omega_z_prime,
        "omega_z_prime_evaluated_at": "t = 0 (constant of the motion when rotor_torque = 0)",
        "gamma": bar.gamma,
        "epsilon": {
            "value": case.epsilon,
            "accepted": list(EPSILON_RANGE),
            "tip_inertia_over_A": case.Iy / case.A,
            "note": "a bookkeeping parameter of Eq 14: physical results do not depend on it; "
            "the small parameter is the tip's inertia over A",
        },
        "barred": bar.as_dict(),
        "barred_initial": vars(barred_initial(case)),
        "warnings": case.warnings() + resonance,
    }
    print(json.dumps(info, indent=2, allow_nan=False))


def resonance_warnings(case: Case) -> list[str]:
    """Where the KBM closed form is singular or refuses the case (gamma = 1, 3 gamma = 1),
    one message each."""
    from dualspin import kbm

    out = []
    for variant in kbm.VARIANTS:
        try:
            kbm.solve_case(case, variant, allow_unmodelled=True)
        except ResonanceRefusal as exc:
            out.append(f"{exc.reason}{shared.opt_in_hint(exc)} (checked for 'dualspin kbm')")
    return out
