"""The registry of the result files the report reads: one name, the rule that writes it, its path.

:data:`RESULTS` is the one list: the claims name their inputs by its keys
(:attr:`dualspin.output.claims.Claim.reads`), the report loads them by it
(:func:`dualspin.output.report.load_results`) and the pipeline's report rule takes its
inputs from :func:`report_inputs`, so a result the claims read cannot be missing from the
DAG. ``<case>`` in a path stands for a case name (the paper's case, or each peer case),
``<spec>`` for each design spec's name.
This module imports nothing, so the Snakefile can read it at every load.
"""

#: name -> (rule, file): every result a claim or the report reads
RESULTS = {
    "checks": ("errata", "results/derivation/checks.json"),
    "eom_audit": ("derive_eom", "results/derivation/eom_audit.json"),
    "tip_inertia": ("tip_inertia", "results/derivation/tip_inertia.json"),
    "minimum": ("sweep_cut", "results/sweep/minimum.json"),
    "cut": ("sweep_cut", "results/sweep/cut_k1_0.parquet"),
    "fit": ("fit_metrics", "results/validation/fit_metrics.csv"),
    "fit_long": ("fit_metrics", "results/validation/fit_metrics_long.csv"),
    "frequencies": ("fit_metrics", "results/validation/frequencies.csv"),
    "comparison": ("comparison", "results/validation/comparison_<case>_figure.parquet"),
    "slopes": ("epsilon_study", "results/validation/epsilon_slopes.csv"),
    "integrators": ("integrator_study", "results/validation/integrators.csv"),
    "verdict": ("validate_integrators", "results/validation/integrators_verdict.json"),
    "numerical_map": ("numerical_map_gather", "results/sweep/numerical_map.parquet"),
    "pointing_design": ("pointing_design_point", "results/pointing/design_point.json"),
    "validity": ("validity_summary", "results/sweep/validity.json"),
    "peer": ("peer_case", "results/peer/<case>.json"),
    "maneuver_spin_up": ("maneuver_spin_up", "results/maneuver/spin_up.json"),
    "maneuver_energy_sink": ("maneuver_energy_sink", "results/maneuver/energy_sink.json"),
    "maneuver_resonance": ("maneuver_resonance", "results/maneuver/resonance.json"),
    "design": ("design", "results/design/<case>.json"),
    "claims": ("claims", "results/claims.json"),
    "robust": ("robust_design", "results/robust/<spec>/design.json"),
}
#: results computed from the others (the claims table is the claims' own verdicts and numbers)
DERIVED = ("claims",)


def report_inputs(case: str, peer_cases=(), specs=(), derived: bool = True
                  ) -> dict[str, str | list[str]]:
    """Every file of :data:`RESULTS` by name, ``<case>`` filled in.

    Parameters
    ----------
    case : str
        Name (file stem) of the paper's case.
    peer_cases : iterable of str
        Names of the cases compared with Basilisk (``peer`` becomes a list, empty when the
        peer is off).
    specs : iterable of str
        Names of the design specs of the robust design (``robust`` becomes a list).
    derived : bool
        Include the results computed from the others (:data:`DERIVED`); False gives the
        inputs of the rule that computes them.

    Returns
    -------
    dict
        Result name -> path, as the report rule's named inputs.
    """
    out: dict[str, str | list[str]] = {}
    for name, (_, path) in RESULTS.items():
        if name in DERIVED and not derived:
            continue
        if name == "peer":
            out[name] = [path.replace("<case>", c) for c in peer_cases]
        elif name == "robust":
            out[name] = [path.replace("<spec>", s) for s in specs]
        else:
            out[name] = path.replace("<case>", case)
    return out
