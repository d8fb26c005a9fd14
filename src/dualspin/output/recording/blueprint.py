"""The viewer layout of a recording (Rerun blueprint) and how to open a recording."""

from __future__ import annotations

import rerun.blueprint as rrb

from dualspin.model.integrate import (
    STATE_COLUMNS,
)
from dualspin.output.recording.series import BARRED_ENTITIES

OPEN_INSTRUCTIONS = """\
The `.rrd` recordings are written with rerun-sdk 0.41.0 and open in the Rerun Viewer 0.41
(a viewer reads its own and the previous minor version; `rerun rrd migrate` upgrades a
file one step). The viewer ships with the Python package, so in the project environment:

    .venv/bin/rerun FILE.rrd                  # native viewer; needs a display

On a machine without a display, serve the web viewer instead and open the URL it prints:

    .venv/bin/rerun --web-viewer --bind 127.0.0.1 FILE.rrd

It serves the page on port 9090 (`--web-viewer-port`) and the data over gRPC on port 9876
(`--port`); from another machine forward both, `ssh -L 9090:127.0.0.1:9090 -L
9876:127.0.0.1:9876 host`, then browse to the printed http://127.0.0.1:9090 URL. Or copy
the file to a machine with `pip install rerun-sdk==0.41.0` and run `rerun FILE.rrd`.
From Python, `dualspin.output.recording.view("FILE.rrd")` starts the native viewer, or explains
the above when there is no display. `rerun rrd verify FILE.rrd` and `rerun rrd stats
FILE.rrd` check a file without any viewer. In the viewer the `tau` timeline is labelled
in seconds: 1 s on it is one unit of the nondimensional time tau; `t` is physical time.
"""


def _series_view(**kwargs) -> rrb.TimeSeriesView:
    """A time-series view whose x axis shows the whole run (Rerun's default is a window
    around the time cursor)."""
    whole = rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                          end=rrb.TimeRangeBoundary.infinite())
    return rrb.TimeSeriesView(axis_x=rrb.TimeAxis(view_range=whole), **kwargs)


def default_blueprint(with_errors: bool = True, with_3d: bool = True,
                      with_pointing_error: bool = False):
    """The default layout of a recording (a Rerun blueprint).

    Time series (solutions over errors) beside the 3-D view, then an invariants/pointing tab
    and a dimensional-state tab; time panel on ``tau``.

    Parameters
    ----------
    with_errors : bool, optional
        An error panel under each solution panel.
    with_3d : bool, optional
        The 3-D spacecraft view.
    with_pointing_error : bool, optional
        A panel for ``/pointing/pointing_deg``.

    Returns
    -------
    rerun.blueprint.Blueprint
    """
    columns = []
    for path, _, label in BARRED_ENTITIES:
        views = [_series_view(origin=f"/{path}", name=label)]
        if with_errors:
            views.append(_series_view(origin=f"/error/{path}", name=f"{label} − numerical"))
        columns.append(rrb.Vertical(*views))
    series = rrb.Grid(*columns, grid_columns=2)
    if with_3d:
        solutions = rrb.Horizontal(series, rrb.Spatial3DView(origin="/world", name="spacecraft"),
                                   column_shares=[3, 2], name="solutions")
    else:
        solutions = rrb.Horizontal(series, name="solutions")
    pointing_views = ["+ /pointing/nutation_deg"]
    if with_pointing_error:
        pointing_views.append("+ /pointing/pointing_deg")
    checks = [
        _series_view(origin="/invariants/relative_drift", name="invariant drift"),
        _series_view(origin="/invariants", contents=["+ /invariants/H_norm"], name="|H|"),
        _series_view(origin="/invariants", contents=["+ /invariants/energy"],
                           name="T + V"),
        _series_view(origin="/pointing", contents=pointing_views, name="pointing [deg]"),
    ]
    if with_3d:
        checks.append(rrb.Spatial2DView(origin="/pointing/footprint",
                                        name="spin axis around H [deg]"))
    state = [_series_view(origin=f"/state/{s}", name=s) for s in STATE_COLUMNS]
    return rrb.Blueprint(
        rrb.Tabs(solutions, rrb.Grid(*checks, grid_columns=2, name="invariants & pointing"),
                 rrb.Grid(*state, grid_columns=3, name="state (SI)"),
                 rrb.TextDocumentView(origin="/about", name="about")),
        rrb.TimePanel(timeline="tau"),
        collapse_panels=False,
    )
