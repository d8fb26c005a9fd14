"""The ``dualspin`` parser and entry point: every subcommand's arguments in one parser, and
:func:`main`, which maps every failure to one line and an exit status."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import warnings

import dualspin
from dualspin.cli import check, design, kbm, map, shared, simulate, view
from dualspin.errors import (
    RECEIVED,
    DualspinError,
    ParameterError,
    interrupted_code,
    interruptible,
)

EXIT_USAGE, EXIT_BROKEN_PIPE = 2, 141  # 141 = 128 + SIGPIPE, as the shell reports a tool
# that its reader's exit killed

COMMANDS = {  # name -> (declare arguments, run)
    "simulate": (simulate.add, simulate.run),
    "check": (check.add, check.run),
    "kbm": (kbm.add, kbm.run),
    "design": (design.add, design.run),
    "map": (map.add, map.run),
    "view": (view.add, view.run),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``dualspin`` argument parser: every subcommand with its options and defaults.

    Returns
    -------
    argparse.ArgumentParser
        A parser whose errors raise :class:`~dualspin.errors.ParameterError` naming the flag
        (``main`` maps them to one line and exit 2). The documentation's command-line
        reference is generated from it.
    """
    p = shared.Parser(prog="dualspin", formatter_class=shared.formatter,
                      description="Integrate, check and solve dual-spin satellite cases (Stabb "
                      "& Schlack 1993); bad input stops with one line and exit code 2.")
    p.add_argument("--version", action="version", version=f"dualspin {dualspin.__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=shared.Parser,
                           metavar="COMMAND")
    for add, _ in COMMANDS.values():
        add(sub)
    return p


def _error(exc: Exception) -> None:
    """One line on stderr, whatever the message holds (a key typed with a line break)."""
    text = str(exc).replace("\r", "\\r").replace("\n", "\\n")
    with contextlib.suppress(OSError):  # stderr itself gone: nothing left to tell
        print(f"dualspin: error: {text}", file=sys.stderr, flush=True)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A numpy or scipy warning as one ``dualspin: warning:`` line, not its source line."""
    shared.warn(f"{category.__name__}: {message}".replace("\n", " "))


class _Stdout:
    """sys.stdout whose write errors are :class:`StdoutError` (a broken pipe stays
    BrokenPipeError), so that they are told apart from an output file's."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text: str) -> int:
        try:
            return self.stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(f"stdout: {exc.strerror or exc}") from None

    def flush(self) -> None:
        try:
            self.stream.flush()
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(f"stdout: {exc.strerror or exc}") from None

    def __getattr__(self, name):
        return getattr(self.stream, name)


class StdoutError(DualspinError):
    """Writing the command's stdout failed (a full disk, a closed descriptor)."""


def _discard_stdout() -> None:
    """Point fd 1 at /dev/null so that the interpreter's final flush cannot fail again."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _interrupted(exc: BaseException) -> int:
    with contextlib.suppress(OSError):
        print("dualspin: interrupted; no output written", file=sys.stderr)
    return interrupted_code(exc)


def main(argv=None) -> int:
    """Run one command; return its exit status (0, 1 failed, 2 bad input, 130 interrupted,
    141 stdout closed by its reader, 143 terminated)."""
    os.environ.setdefault("RUST_LOG", "off")  # Rerun's own log lines: its errors reach
    # the user as this command's one line
    real_stdout = sys.stdout
    sys.stdout = _Stdout(real_stdout)
    try:
        with interruptible(), warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = _show_warning
            args = build_parser().parse_args(argv)
            COMMANDS[args.command][1](args)
            sys.stdout.flush()
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    except ParameterError as exc:
        _error(exc)
        return EXIT_USAGE
    except BrokenPipeError:  # the reader went away (`dualspin check c.yaml | head -1`)
        sys.stdout = real_stdout
        _discard_stdout()
        return EXIT_BROKEN_PIPE
    except StdoutError as exc:
        sys.stdout = real_stdout
        _discard_stdout()
        _error(exc)
        return 1
    except DualspinError as exc:
        _error(exc)
        return 1
    except Exception as exc:  # an interrupt that surfaced as another error
        if not RECEIVED:
            raise
        return _interrupted(exc)
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    finally:
        if isinstance(sys.stdout, _Stdout):
            sys.stdout = real_stdout
    return 0
