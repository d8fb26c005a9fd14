"""Logging shared by the rule scripts: the rule's ``log:`` file gets every message and traceback."""

import contextlib
import logging


@contextlib.contextmanager
def script_log(snakemake):
    """Log to ``snakemake.log[0]``; a failure writes its full traceback there, then re-raises.

    Warnings go to the same file. The exception still propagates, so the job fails and
    Snakemake names the log.
    """
    logging.basicConfig(
        filename=snakemake.log[0],
        level=logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        force=True,
    )
    logging.captureWarnings(True)
    try:
        yield
    except BaseException:
        logging.getLogger(snakemake.rule).exception("rule %s failed", snakemake.rule)
        raise
