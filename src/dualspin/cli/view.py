"""``dualspin view``: open a ``.rrd`` recording in the Rerun viewer."""

from __future__ import annotations

import argparse

from dualspin.cli import shared


def add(sub) -> None:
    """Declare the ``view`` subcommand and its arguments on ``sub`` (subparsers)."""
    v = sub.add_parser("view", help="open a .rrd recording in the Rerun viewer",
                       description="Open a recording written by 'simulate --rrd' or the "
                       "pipeline in the Rerun viewer (or explain how, without a display).",
                       formatter_class=shared.formatter)
    v.add_argument("rrd", help="recording file (.rrd)")


def run(args: argparse.Namespace) -> None:
    """Run ``dualspin view``."""
    from dualspin.output.recording import view

    view(args.rrd, key="rrd")
