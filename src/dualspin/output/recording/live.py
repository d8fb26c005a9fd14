"""Live sinks of a recording: a spawned viewer, a running viewer or server, a served port."""

from __future__ import annotations

import os
import re
import signal
import socket
import sys
import time
from dataclasses import dataclass

import rerun as rr

from dualspin.errors import ParameterError, consume_interrupt, quote

SPAWN_PORT = 9876  # gRPC port of a viewer started with Live(spawn=True)
CONNECT_TIMEOUT = 5.0  # [s] for a viewer or server to accept a connection
FLUSH_TIMEOUT = 30.0  # [s] for a live destination to take one segment


@dataclass(frozen=True)
class Live:
    """Where a recording also goes while it is written, besides its ``.rrd`` file.

    Attributes
    ----------
    spawn : bool
        Start a local Rerun Viewer (needs a display) and stream to it.
    connect : str or None
        Stream to a running viewer or server at a gRPC URL (``rerun+http://HOST:PORT/proxy``).
    serve : int or None
        Run a headless gRPC server on 127.0.0.1:PORT that viewers connect to
        (``rerun --connect rerun+http://127.0.0.1:PORT/proxy``); it keeps serving after the
        run until interrupted (Ctrl-C or SIGTERM), then the file is closed.

    Raises
    ------
    ParameterError
        For a malformed URL, a port outside [1, 65535] or ``spawn`` without a display.
    """

    spawn: bool = False
    connect: str | None = None
    serve: int | None = None

    def __post_init__(self):
        if self.connect is not None and not re.match(r"rerun\+https?://[^/\s]+/proxy\Z",
                                                     self.connect):
            raise ParameterError("connect", f"{self.connect!r}: expected a gRPC URL "
                                 "rerun+http://HOST:PORT/proxy")
        if self.serve is not None and (isinstance(self.serve, bool)
                                       or not isinstance(self.serve, int)
                                       or not 1 <= self.serve <= 65535):
            raise ParameterError("serve", f"must be a port number in [1, 65535], got "
                                 f"{self.serve!r}")
        if self.spawn and headless():
            raise ParameterError("spawn", "no display (DISPLAY and WAYLAND_DISPLAY are "
                                 "unset): serve a port or connect to a URL instead")

    @property
    def active(self) -> bool:
        """Whether any live destination is set."""
        return self.spawn or self.connect is not None or self.serve is not None

    def check(self) -> None:
        """Check the live destinations before any work.

        Raises
        ------
        ParameterError
            Keyed ``serve`` when the port is taken on 127.0.0.1, ``connect`` when nobody
            accepts a connection at the URL within :data:`CONNECT_TIMEOUT` seconds.
        """
        if self.serve is not None:
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
                probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as a server does
                try:
                    probe.bind(("127.0.0.1", self.serve))
                except OSError as exc:
                    raise ParameterError("serve", f"cannot serve on 127.0.0.1:{self.serve}: "
                                         f"{exc.strerror}") from None
        if self.connect is not None:
            hostport = self.connect.split("://", 1)[1].rsplit("/", 1)[0]
            host, _, port = hostport.rpartition(":")
            if not port.isdigit() or not 1 <= int(port) <= 65535:
                raise ParameterError("connect", f"{quote(self.connect)}: no port number")
            try:
                socket.create_connection((host.strip("[]"), int(port)), CONNECT_TIMEOUT).close()
            except OSError as exc:
                reason = "timed out" if isinstance(exc, TimeoutError) else exc.strerror or exc
                raise ParameterError("connect", f"cannot connect to {hostport} within "
                                     f"{CONNECT_TIMEOUT:g} s: {reason}") from None

    def sinks(self) -> list:
        """The Rerun sinks (a spawned viewer is started here)."""
        out = []
        if self.spawn:
            rr.spawn(port=SPAWN_PORT, connect=False)
            out.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"))
        if self.connect is not None:
            out.append(rr.GrpcSink(self.connect))
        if self.serve is not None:
            out.append(rr.GrpcServerSink(bind_ip="127.0.0.1", port=self.serve))
        return out

    def wait(self) -> None:
        """With ``serve``: block until interrupted, so viewers can still connect."""
        if self.serve is None:
            return
        print(f"dualspin: serving the recording at rerun+http://127.0.0.1:{self.serve}/proxy "
              "(Ctrl-C to stop)", file=sys.stderr, flush=True)
        previous = signal.signal(signal.SIGTERM, _interrupt)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            consume_interrupt()  # the planned end of serving: the outputs are committed
        finally:
            signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def headless() -> bool:
    return sys.platform not in ("darwin", "win32") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
