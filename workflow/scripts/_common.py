"""Logging shared by the rule scripts: the rule's ``log:`` file gets every message and traceback.

Importing this module from a rule script (Snakemake runs it as ``__main__`` with the global
``snakemake``) already points logging at the rule's log and logs an uncaught exception
there, so a failure in the script's own imports reaches the log too.
"""

import contextlib
import logging
import sys


def _configure(snakemake):
    logging.basicConfig(
        filename=snakemake.log[0],
        level=logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        force=True,
    )
    logging.captureWarnings(True)


def _one_line(value) -> bool:
    """A deliberate error of the library (bad input, a damaged file): one line on stderr
    (the traceback is in the log)."""
    from dualspin.errors import DualspinError

    if not isinstance(value, DualspinError):
        return False
    text = str(value).replace("\n", "\\n")
    print(f"dualspin: error: {text}", file=sys.stderr, flush=True)
    return True


def _log_uncaught(kind, value, tb):
    logging.getLogger("script").error("script failed", exc_info=(kind, value, tb))
    if not _one_line(value):
        sys.__excepthook__(kind, value, tb)


_main = sys.modules.get("__main__")
if getattr(getattr(_main, "snakemake", None), "log", None):
    _configure(_main.snakemake)
    sys.excepthook = _log_uncaught


@contextlib.contextmanager
def script_log(snakemake):
    """Log to ``snakemake.log[0]``; a failure writes its full traceback there, then re-raises.

    Warnings go to the same file. The exception still propagates, so the job fails and
    Snakemake names the log.
    """
    _configure(snakemake)
    try:
        yield
    except BaseException as exc:
        logging.getLogger(snakemake.rule).exception("rule %s failed", snakemake.rule)
        sys.excepthook = sys.__excepthook__  # logged once
        if _one_line(exc):
            raise SystemExit(1) from None
        raise
