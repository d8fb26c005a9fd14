"""The ``dualspin`` command's entry point (also ``python -m dualspin``).

It runs before the command line's heavy imports (numpy, scipy, pandas: ~0.2 s), so a
Ctrl-C or SIGTERM at any moment ends the run with one line and exit 130 (143), never a
traceback. A standard stream closed at start is reopened on ``/dev/null``, so that no
output file takes its descriptor, and writing to a closed stdout is an error.
"""

import contextlib
import errno
import os
import signal
import sys

from dualspin.errors import RECEIVED, install_interrupt_handlers, interrupted_code


class _ClosedStream:
    """Stands for a stdout that was closed when the command started."""

    def write(self, text: str) -> int:
        raise OSError(errno.EBADF, os.strerror(errno.EBADF))

    def flush(self) -> None:
        pass


def run() -> int:
    """Entry point of the ``dualspin`` console script."""
    install_interrupt_handlers()
    try:
        closed = sys.stdout is None
        for fd in (0, 1, 2):
            try:
                os.fstat(fd)
            except OSError:
                os.open(os.devnull, os.O_RDWR)  # takes the lowest free descriptor: fd
        if closed:
            sys.stdout = _ClosedStream()
        from dualspin.cli import main

        code = main()
    except BaseException as exc:
        if not (isinstance(exc, KeyboardInterrupt) or RECEIVED):
            raise
        os.write(2, b"dualspin: interrupted; no output written\n")
        code = interrupted_code(exc)
    for sig in (signal.SIGINT, signal.SIGTERM):  # the outputs are complete: exit undisturbed
        signal.signal(sig, signal.SIG_IGN)
    if RECEIVED:  # interrupted: everything is cleaned up; skip the interpreter's teardown,
        for stream in (sys.stdout, sys.stderr):  # which may still act on the signal
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(code)
    return code


if __name__ == "__main__":
    sys.exit(run())
