"""The library layer of the design and map commands (``dualspin design``, ``dualspin map``
and the pipeline's design rule): run the analysis for one case, then write every output
(tables, JSON, figures, the best design's recording). The CLI parses and maps errors to
flags; everything it runs is here."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dualspin import kbm
from dualspin.analysis import design as design_mod
from dualspin.analysis import sweep
from dualspin.errors import ParameterError
from dualspin.io import read_table, write_json, write_table
from dualspin.model.integrate import Integrator, time_grid
from dualspin.model.parameters import Case
from dualspin.model.scaling import omega_z_prime

log = logging.getLogger(__name__)

#: size guards: closed-form grid points, full-equation trajectories x samples
MAX_MAP_POINTS = 400 * 400
MAX_NUMERICAL_WORK = 60_000 * 400  # trajectories x tau samples (about an hour on one core)


MAP_FILES = ("kbm_map.parquet", "kbm_cut.parquet", "minimum.json", "fig3.pdf", "fig3.png",
             "fig4.pdf", "fig4.png", "map.json")
NUMERICAL_MAP_FILES = ("numerical_map.parquet", "fig_validity.pdf", "fig_validity.png")


@dataclass(frozen=True)
class DesignPaths:
    """Where ``run_design`` writes: JSON, the closed-form grid table, figure, recording."""

    json: Path
    grid: Path
    pdf: Path
    png: Path
    rrd: Path | None = None

    def __post_init__(self):
        for name in ("json", "grid", "pdf", "png", "rrd"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, Path(value))

    @classmethod
    def in_dir(cls, out_dir, name: str, rrd: bool = True) -> DesignPaths:
        d = Path(out_dir)
        return cls(d / f"{name}.json", d / f"{name}_grid.parquet", d / f"{name}.pdf",
                   d / f"{name}.png", d / f"{name}_best.rrd" if rrd else None)


def guard_grid(n1: int, n2: int, key: str) -> None:
    """Refuse a closed-form grid above MAX_MAP_POINTS (before any work)."""
    if n1 * n2 > MAX_MAP_POINTS:
        raise ParameterError(key, f"{n1} x {n2} = {n1 * n2} grid points exceed the limit of "
                             f"{MAX_MAP_POINTS}; choose a smaller resolution")


def guard_numerical(points: int, samples: int, key: str) -> None:
    """Refuse a full-equation workload above MAX_NUMERICAL_WORK (before any work)."""
    if points * samples > MAX_NUMERICAL_WORK:
        raise ParameterError(key, f"{points} trajectories x {samples} samples exceed the limit "
                             f"of {MAX_NUMERICAL_WORK}; lower the resolution or the window")


def require_valid_points(df, column: str) -> None:
    """Refuse a grid where the closed form is masked at every point (one line, naming the
    grid and why), before anything is written or drawn.

    Raises
    ------
    ParameterError
        Keyed ``grid``: every value of ``column`` is missing (the point not realisable, or
        the closed form singular or near-singular there), with the reasons found.
    """
    import numpy as np

    values = df[column].to_numpy(dtype=float)
    if len(values) and not np.isfinite(values).any():
        reasons = ", ".join(sorted(set(df["flags"].astype(str)) - {""})) or "no value"
        raise ParameterError("grid", f"the closed form is masked at all {len(values)} points "
                             f"of the (k1, k2) grid ({reasons}): nothing to map or search")


def run_design(case: Case, tip, spec: dict, variant: str, integrator: Integrator,
               paths: DesignPaths, live=None, threads: int | None = None) -> dict:
    """Search, confirm and write every output; the best design's recording spans the window."""
    from dualspin.output.figures.design import fig_design

    result, grid = design_mod.design(case, tip, spec, variant, vars(integrator), threads)
    require_valid_points(grid, "rms_wx")
    write_table(grid, paths.grid, key="grid")
    fig_design(grid, result, paths.pdf, paths.png)
    best = design_mod.best_case(case, tip, result)
    result["recording"] = None
    if paths.rrd is not None and best is not None:
        from dualspin.output.recording import record_run

        tau = time_grid(spec["tau_end"], spec["dtau"], key="design.tau_end")
        b = result["best"]["rms_wx"]
        record_run(paths.rrd, best, tau / omega_z_prime(best), integrator,
                   variants=(variant,), live=live,
                   properties={"design": {"k1": b["k1"], "k2": b["k2"],
                                          "verdict": b["verdict"]}})
        result["recording"] = {"path": paths.rrd.name, "k1": b["k1"], "k2": b["k2"]}
    write_json(result, paths.json)
    return result


def run_map(case: Case, tip, k1: dict, k2: dict, cut_n: int, variant: str, out_dir,
            numerical: dict | None = None, integrator: Integrator | None = None,
            threads: int | None = None) -> dict:
    """The KBM map (Fig 3), its k1 = 0 cut (Fig 4) and, with ``numerical`` ({n, tau_end,
    dtau}), the full-equation validity map and its trust summary, for one case and tip
    family."""
    from dualspin.analysis.validation import trust_summary
    from dualspin.output.figures.fig3 import fig3
    from dualspin.output.figures.fig4 import fig4
    from dualspin.output.figures.validity import fig_validity

    integrator = integrator or Integrator()
    out = Path(out_dir)
    shape = {"mass": tip.mass, "density": tip.density}
    spec = {"k1": k1, "k2": k2, "shape_models": [tip.model], "variants": [variant], **shape,
            "cut_k2": {"min": k2["min"], "max": k2["max"], "n": cut_n}}
    map_df = sweep.map_chunk(case, spec, 1, 1)
    require_valid_points(map_df, "rms_wx")
    write_table(map_df, out / "kbm_map.parquet", key="out_dir")
    cut_df = sweep.cut(case, {**spec, "variants": list(kbm.VARIANTS)})
    minima = sweep.minima_table(case, cut_df, spec)
    write_table(cut_df, out / "kbm_cut.parquet", key="out_dir")
    write_json(minima, out / "minimum.json")
    info = {
        "case": case.name,
        "tip": {**shape, "model": tip.model},
        "variant": variant,
        "fig3": fig3(map_df, tip.model, variant, out / "fig3.pdf", out / "fig3.png"),
        "fig4": fig4(cut_df, minima, tip.model, variant, out / "fig4.pdf", out / "fig4.png"),
    }
    if numerical is not None:
        n = numerical["n"]
        nspec = {"k1": {**k1, "n": n}, "k2": {**k2, "n": n}, "shape_model": tip.model,
                 "tau_end": numerical["tau_end"], "dtau": numerical["dtau"]}
        num = sweep.numerical_map_chunk(case, spec, nspec, integrator.rtol, integrator.atol,
                                        1, 1, threads=threads)
        write_table(num, out / "numerical_map.parquet", key="out_dir")
        info["validity"] = trust_summary(num, tip.model)
        info["fig_validity"] = fig_validity(num, map_df, info["validity"],
                                            out / "fig_validity.pdf", out / "fig_validity.png")
    write_json(info, out / "map.json")
    return info


# -- the robust design of a spec --------------------------------------------------------------
ROBUST_FILES = {  # output -> file name in the output directory
    "json": "design.json", "candidates": "design_candidates.parquet",
    "samples": "design_samples.parquet", "region_pdf": "design_region.pdf",
    "region_png": "design_region.png", "pareto_pdf": "design_pareto.pdf",
    "pareto_png": "design_pareto.png", "hist_pdf": "design_histogram.pdf",
    "hist_png": "design_histogram.png", "rrd": "design_worst.rrd",
}


def robust_paths(out_dir, rrd: bool = True) -> dict[str, Path]:
    """Where :func:`run_robust` writes, in ``out_dir``."""
    return {k: Path(out_dir) / v for k, v in ROBUST_FILES.items() if rrd or k != "rrd"}


def robust_search(spec, candidates_path, progress=None) -> dict:
    """The closed-form search of a spec: writes the candidate table, returns the result."""
    import pandas as pd

    from dualspin.analysis import robust

    result, table = robust.search(spec, progress=progress)
    result["variables"] = list(spec.axes)
    result["spec_echo"] = spec.raw
    write_table(pd.DataFrame(table), candidates_path, key="candidates")
    return result


def robust_finish(spec, result: dict, table, samples, paths: dict, integrator: Integrator,
                  live=None) -> dict:
    """Verdicts from the confirmation samples, figures, the recording of the best design at
    its worst sample, and design.json (written last)."""
    import pandas as pd

    from dualspin.analysis import robust
    from dualspin.output.figures import design_spec as figures_design

    robust.confirmation(spec, result, {c: samples[c].to_numpy() for c in samples.columns})
    closed = []
    for label, conf in result["confirmation"].items():
        cf = robust.closed_form_samples(spec, conf["variables"])
        conf["closed_form"] = {r: {k: float(v[0]) for k, v in robust.quantiles(
            r, cf[r][None, :], spec.confidence, spec.statement_confidence).items()}
            for r in spec.measured}
        closed.append(pd.DataFrame({"design": label, **{r: cf[r] for r in spec.measured}}))
    closed_df = pd.concat(closed, ignore_index=True) if closed else pd.DataFrame(
        {"design": [], **{r: [] for r in spec.measured}})
    names = list(spec.axes)
    x, y = (names + names)[:2] if len(names) >= 2 else (names[0], names[0])
    result["figures"] = {
        "region": figures_design.fig_region(table, result, x, y, paths["region_pdf"],
                                            paths["region_png"]),
        "pareto": figures_design.fig_pareto(result, paths["pareto_pdf"], paths["pareto_png"]),
    }
    hist_col = robust.deciding_requirement(spec, result) or spec.measured[0]
    result["figures"]["histogram"] = figures_design.fig_histograms(
        samples if len(samples) else pd.DataFrame({"design": [], hist_col: []}), closed_df,
        spec.requirements.get(hist_col), paths["hist_pdf"], paths["hist_png"], hist_col)
    write_table(samples, paths["samples"], key="samples")
    result["recording"] = None
    best = result["confirmation"].get("best")
    if paths.get("rrd") is not None and best and best.get("worst_sample") is not None:
        from dualspin.output.recording import record_run

        case = robust.sample_case(spec, best["variables"], best["worst_sample"])
        tau = np.linspace(0.0, best["window"]["tau_end_max"],
                          int(np.ceil(best["window"]["tau_end_max"] /
                                      best["window"]["dtau_max"])) + 1)
        variants = (spec.variant,) if case.c_y == 0.0 else ()
        record_run(paths["rrd"], case, tau / omega_z_prime(case), integrator,
                   variants=variants, live=live, boresight=spec.pointing["boresight"],
                   properties={"design": {**best["variables"],
                                          "sample": best["worst_sample"],
                                          "verdict": best["verdict"]}})
        result["recording"] = {"path": paths["rrd"].name, "sample": best["worst_sample"]}
    write_json(result, paths["json"])
    return result


def run_robust(spec, out_dir, integrator: Integrator | None = None, rrd: bool = True,
               live=None, progress=None, threads: int | None = None) -> dict:
    """The whole robust design of a spec in one process (``dualspin design SPEC``): search,
    confirmation (one chunk), verdicts and every output of :data:`ROBUST_FILES`."""
    import pandas as pd

    from dualspin.analysis import robust

    integrator = integrator or Integrator()
    paths = robust_paths(out_dir, rrd)
    result = robust_search(spec, paths["candidates"], progress)
    table = read_table(paths["candidates"])
    cols = robust.confirm_chunk(spec, result, 1, 1, integrator.rtol, integrator.atol, threads)
    samples = pd.DataFrame(cols) if cols else pd.DataFrame({"design": [], "sample": []})
    return robust_finish(spec, result, table, samples, paths, integrator, live)
