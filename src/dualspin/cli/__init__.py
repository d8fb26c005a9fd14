"""Command line: ``dualspin simulate | check | kbm | design | map | view``.

Every flag, output path and case key is checked before any work starts. Bad input prints
one line ``dualspin: error: <flag or case key>: <reason>`` to stderr and exits 2; Ctrl-C
exits 130 and leaves no output behind (every output of one command is written together
or not at all). Realisability warnings go to stderr, one line each.

One module per subcommand (:mod:`~dualspin.cli.simulate`, :mod:`~dualspin.cli.check`,
:mod:`~dualspin.cli.kbm`, :mod:`~dualspin.cli.design`, :mod:`~dualspin.cli.map`,
:mod:`~dualspin.cli.view`), each with ``add(sub)``, which declares its arguments, and
``run(args)``; :mod:`~dualspin.cli.shared` holds the checks and messages they share
(case loading, output paths, time grids, the KBM guards, the mapping of library errors to
flags), :mod:`~dualspin.cli.search` the tip-shape search arguments of ``design`` and
``map``, and :mod:`~dualspin.cli.entry` the parser and :func:`main`.

This package imports nothing heavy itself: ``main``, ``build_parser`` and ``COMMANDS`` are
loaded from :mod:`~dualspin.cli.entry` on first use, so that ``python -m dualspin.cli``
installs its interrupt handlers before numpy is imported.
"""

_ENTRY = ("COMMANDS", "EXIT_USAGE", "StdoutError", "build_parser", "main")


def __getattr__(name):
    if name in _ENTRY:
        from dualspin.cli import entry

        return getattr(entry, name)
    raise AttributeError(f"module 'dualspin.cli' has no attribute {name!r}")


__all__ = list(_ENTRY)
