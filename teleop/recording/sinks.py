"""Where a recording goes: an ``.rrd`` file written as ``PATH.partial`` and renamed when finished,
a running viewer (``--connect``), a viewer started for it (``--spawn``), a web viewer served to a
browser while the session runs (``--serve``: :class:`WebViewerServer`), or several of these.

A file is written under :func:`partial_path` while the recording runs and renamed to its final
name by :meth:`RecordingSinks.close` once its footer reads back
(:func:`teleop.recording.reader.rrd_problem`), so a file under the final name is always complete.
A process killed mid-run (SIGKILL, power loss) leaves ``PATH.partial``: the recording up to its
last flush without Rerun's footer (:func:`teleop.recording.reader.read_rrd`, ``rerun FILE`` and
``rerun rrd merge`` read it; ``rerun rrd verify`` rejects it: "Missing RRD footer"; see
docs/file-formats.md). A write that fails (a full disk, an I/O error: Rerun's file thread stops
and its next flush fails) is a :class:`RecorderError` naming the file; the cut ``.partial`` is
removed, nothing is published. The blueprint goes to every sink first.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.parse
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from glove.atomic import signals_held
from teleop.recording.errors import RecorderError

__all__ = [
    "PARTIAL_SUFFIX",
    "SERVE_PORT",
    "SPAWN_HOST",
    "SPAWN_PORT",
    "RecordingSinks",
    "ViewerTarget",
    "WebViewerServer",
    "partial_path",
    "spawn_viewer",
]

log = logging.getLogger(__name__)

PARTIAL_SUFFIX = ".partial"
"""Appended to a recording's file name while it is being written."""

FLUSH_TIMEOUT_S = 10.0
"""The longest a flush may take before the recording counts as failed. Rerun waits forever by
default, and after its file thread stops on a write error (a full disk) a flush may do just that
(rerun-sdk 0.41; as often it fails at once); a flush of a second of session takes milliseconds,
on a loaded machine well under a second."""

DISCONNECT_AFTER_FAILURE_S = 2.0
"""After a write failure, the longest wait for Rerun to let go of the file: its ``disconnect``
(and its at-exit shutdown) can then wait forever (rerun-sdk 0.41), so it runs on a thread of its
own and is given up after this, with Rerun's at-exit shutdown unregistered."""

SPAWN_PORT = 9876
"""The port of a viewer started by ``--spawn`` (Rerun's default)."""
SPAWN_HOST = "127.0.0.1"
"""The address a viewer started by ``--spawn`` listens on: this machine only (Rerun's own spawn
listens on every interface, which would open a teleop session's stream to the network)."""


SERVE_PORT = 9090
"""The web viewer's HTTP port of ``--serve`` without a port (Rerun's default)."""


def _listening(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.settimeout(0.2)
        return sock.connect_ex((host, port)) == 0


def spawn_viewer(
    port: int = SPAWN_PORT,
    *,
    host: str = SPAWN_HOST,
    rerun_argv: Sequence[str] | None = None,
    timeout_s: float = 30.0,
) -> subprocess.Popen | None:
    """Start a native Rerun viewer that listens on ``host:port`` only, unless something listens
    there already (a viewer left open: it is reused, as Rerun's own spawn does); wait until it
    accepts connections. The viewer outlives this process (its own session), like Rerun's.

    Args:
        rerun_argv: how to run the viewer (default: this interpreter's ``-m rerun``).
        timeout_s: the longest wait for it to listen (a generous bound: a loaded machine starts
            a viewer slowly; nothing else depends on it).

    Returns:
        the viewer's process, or ``None`` when one was listening already.

    Raises:
        RecorderError: the viewer could not start, exited, or did not listen in time.
    """
    if _listening(host, port):
        return None
    argv = [*(rerun_argv or (sys.executable, "-m", "rerun"))]
    argv += ["--bind", host, "--port", str(port), "--expect-data-soon"]
    try:
        proc = subprocess.Popen(
            argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, "RERUN_APP_ONLY": "true"},
        )
    except OSError as exc:
        raise RecorderError(f"--spawn: cannot start the Rerun viewer ({exc})") from None
    deadline = time.monotonic() + timeout_s
    while not _listening(host, port):
        if proc.poll() is not None:
            raise RecorderError(
                f"--spawn: the Rerun viewer exited (status {proc.returncode}) before listening "
                f"on {host}:{port}"
            )
        if time.monotonic() > deadline:
            proc.kill()
            raise RecorderError(
                f"--spawn: the Rerun viewer did not listen on {host}:{port} within {timeout_s:g} s"
            )
        time.sleep(0.05)
    return proc


def _free_port(host: str) -> int:
    with socket.socket() as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


class WebViewerServer:
    """Rerun's web viewer and a gRPC server beside it, listening on ``host`` only, for a browser
    to watch a session live (``--serve``).

    The SDK's own ``rr.serve_grpc`` and ``rr.serve_web_viewer`` take no bind address and listen
    on every interface (0.0.0.0; rerun-sdk 0.41), so the servers run as ``rerun --serve-web
    --bind HOST`` in a process of their own, and the recording streams to its gRPC port like
    ``--connect``. :meth:`stop` ends it: a page opened on :attr:`url` keeps what it received.

    Args:
        web_port: the HTTP port of the viewer page.
        grpc_port: the gRPC port (default: a free one).
        rerun_argv: how to run Rerun (default: this interpreter's ``-m rerun``).
        timeout_s: the longest wait for both ports to listen.

    Raises:
        RecorderError: the web port is taken, or Rerun could not start, exited, or did not listen
            in time.
    """

    def __init__(
        self,
        web_port: int = SERVE_PORT,
        *,
        host: str = SPAWN_HOST,
        grpc_port: int | None = None,
        rerun_argv: Sequence[str] | None = None,
        timeout_s: float = 30.0,
    ) -> None:
        if _listening(host, web_port):
            raise RecorderError(
                f"--serve: {host}:{web_port} is in use (another viewer?); give a free port: "
                "--serve PORT"
            )
        self.host, self.web_port = host, web_port
        self.grpc_port = _free_port(host) if grpc_port is None else grpc_port
        argv = [*(rerun_argv or (sys.executable, "-m", "rerun"))]
        argv += ["--serve-web", "--bind", host, "--port", str(self.grpc_port)]
        argv += ["--web-viewer-port", str(web_port)]
        try:
            self.proc: subprocess.Popen | None = subprocess.Popen(
                argv,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,  # `rerun` is a wrapper: its binary stops with it
                env={**os.environ, "RERUN_ANALYTICS": "false"},
            )
        except OSError as exc:
            raise RecorderError(f"--serve: cannot start Rerun's web viewer ({exc})") from None
        deadline = time.monotonic() + timeout_s
        while not (_listening(host, web_port) and _listening(host, self.grpc_port)):
            if self.proc.poll() is not None:
                status = self.proc.returncode
                self.proc = None
                raise RecorderError(
                    f"--serve: Rerun's web viewer exited (status {status}) before listening on "
                    f"{host}:{web_port}"
                )
            if time.monotonic() > deadline:
                self.stop()
                raise RecorderError(
                    f"--serve: Rerun's web viewer did not listen on {host}:{web_port} within "
                    f"{timeout_s:g} s"
                )
            time.sleep(0.05)

    @property
    def grpc_url(self) -> str:
        """Where the recording streams to."""
        return f"rerun+http://{self.host}:{self.grpc_port}/proxy"

    @property
    def url(self) -> str:
        """The page to open in a browser: the viewer, connected to :attr:`grpc_url`."""
        query = urllib.parse.quote(self.grpc_url, safe="")
        return f"http://{self.host}:{self.web_port}/?url={query}"

    def stop(self) -> None:
        """End the servers (SIGTERM to the process group, SIGKILL after 10 s)."""
        proc, self.proc = self.proc, None
        if proc is None:
            return
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                continue
            try:  # what the wrapper left behind in its group
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            break
        proc.wait()


def partial_path(path: str | os.PathLike[str]) -> Path:
    """The name a recording has while it is written: ``session.rrd`` → ``session.rrd.partial``."""
    p = Path(path)
    return p.with_name(p.name + PARTIAL_SUFFIX)


@dataclass(frozen=True)
class ViewerTarget:
    """A live viewer to stream to, besides or instead of a file.

    Attributes:
        connect: a gRPC URL of a running viewer or server (``rerun+http://HOST:PORT/proxy``), or
            ``None``.
        spawn: start a native viewer on :data:`SPAWN_PORT` and stream to it.
        serve: serve a web viewer on this HTTP port of 127.0.0.1 and stream to it
            (:class:`WebViewerServer`), or ``None``.
        on_serve: called with the page's URL once the web viewer listens (the command line
            prints it).
    """

    connect: str | None = None
    spawn: bool = False
    serve: int | None = None
    on_serve: Callable[[str], None] | None = None

    @property
    def live(self) -> bool:
        return self.connect is not None or self.spawn or self.serve is not None


class RecordingSinks:
    """One Rerun recording stream and the sinks it writes to.

    Args:
        path: the ``.rrd`` file (written as ``path.partial`` until :meth:`close`), or ``None``.
        viewer: live viewers to stream to as well.
        app_id, recording_id: Rerun's application and recording ids.
        blueprint: the layout, sent first to every sink (embedded in the file).

    Raises:
        RecorderError: the folder of ``path`` does not exist, or ``path`` is a folder.
    """

    def __init__(
        self,
        path: str | os.PathLike[str] | None,
        *,
        viewer: ViewerTarget | None = None,
        app_id: str = "glove-teleop",
        recording_id: str | None = None,
        blueprint: rrb.Blueprint | None = None,
    ) -> None:
        self.path = None if path is None else Path(path)
        self.partial = None if self.path is None else partial_path(self.path)
        viewer = viewer or ViewerTarget()
        if self.path is not None:
            if not self.path.parent.is_dir():
                raise RecorderError(
                    f"recording {self.path}: folder {self.path.parent} does not exist"
                )
            if self.path.is_dir():
                raise RecorderError(f"recording {self.path}: is a folder, expected a file name")
        self.rec = rr.RecordingStream(app_id, recording_id=recording_id)
        self.server: WebViewerServer | None = None
        self._servers: list[WebViewerServer] = []  # the served web viewer, for the finaliser
        self._open = True
        self._failure: str | None = None  # why the file could not be written, once it failed
        # dropped without close(): the partial file is removed, never published
        self._finalizer = weakref.finalize(
            self, _discard, self.rec, self.partial, self.path, self._servers
        )
        try:
            sinks: list[rr.FileSink | rr.GrpcSink] = []
            if self.partial is not None:
                sinks.append(rr.FileSink(str(self.partial)))
            if viewer.spawn:
                spawn_viewer(SPAWN_PORT)
                sinks.append(rr.GrpcSink(f"rerun+http://{SPAWN_HOST}:{SPAWN_PORT}/proxy"))
            if viewer.connect is not None:
                sinks.append(rr.GrpcSink(viewer.connect))
            if viewer.serve is not None:
                self.server = WebViewerServer(viewer.serve)
                self._servers.append(self.server)
                sinks.append(rr.GrpcSink(self.server.grpc_url))
            # the default blueprint goes into the file (a Blueprint store) and to every viewer
            self.rec.set_sinks(*sinks, default_blueprint=blueprint)
            if self.server is not None and viewer.on_serve is not None:
                viewer.on_serve(self.server.url)
        except BaseException as exc:
            # interrupted while opening (Ctrl-C, or SIGTERM / SIGHUP turned into it): the file is
            # finished and kept, as any later interrupt keeps it; any other error removes it
            if self.partial is not None and self.partial.exists():
                self.close(publish=isinstance(exc, KeyboardInterrupt))
            else:
                self._open = False
                self._finalizer.detach()
                self._stop_server()
            raise

    @property
    def open(self) -> bool:
        return self._open

    def flush(self) -> None:
        """Block until everything logged so far is written to the file (and sent to viewers).

        Raises:
            RecorderError: the file could not be written (Rerun's file thread stopped: a full
                disk, an I/O error), naming it; the recording stays open for :meth:`close`.
        """
        if self._open:
            self._flush()
            if self._failure is not None:
                raise RecorderError(self._failure)

    def _flush(self) -> None:
        """Flush, noting a failure in ``_failure`` (once failed, Rerun is not waited on again)."""
        if self._failure is not None:
            return
        try:
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
        except RuntimeError as exc:  # "File-writer thread shut down prematurely", "timed out"
            self._failure = self._failed(exc)

    def close(self, *, publish: bool = True) -> None:
        """Finish the file and rename it to its final name (``publish``), or delete it.

        SIGINT, SIGTERM and SIGHUP are held while it runs and delivered after
        (:func:`glove.atomic.signals_held`): a second Ctrl-C cannot cut the footer off.

        Raises:
            RecorderError: with ``publish``, the file could not be written or does not read back
                complete (:func:`~teleop.recording.reader.rrd_problem`); it is removed, naming it.
        """
        if not self._open:
            return
        self._open = False
        self._finalizer.detach()
        published = False
        with signals_held():
            try:
                self._flush()
                failure = self._failure
                _disconnect(self.rec, failed=failure is not None)  # writes the footer
                if publish and self.partial is not None and self.path is not None:
                    if failure is None:
                        from teleop.recording.reader import rrd_problem

                        problem = rrd_problem(self.partial)
                        if problem is not None:
                            failure = f"recording {self.path}: {self.partial}: {problem}"
                    if failure is None:
                        os.replace(self.partial, self.path)
                        published = True
            finally:
                self._stop_server()  # after the disconnect: everything was sent to it
                if not published and self.partial is not None:
                    self.partial.unlink(missing_ok=True)
                    if failure is None:
                        log.warning(
                            "recording %s not written (discarded after an error)", self.path
                        )
        if failure is not None and publish:
            raise RecorderError(f"{failure}; not written, {self.partial} removed")

    def _stop_server(self) -> None:
        if self.server is not None:
            self.server.stop()

    def _failed(self, exc: BaseException) -> str:
        where = self.partial if self.partial is not None else "the viewer"
        return (
            f"recording {self.path if self.path is not None else '(viewer only)'}: writing "
            f"{where} failed (Rerun: {exc}; a full disk or an I/O error)"
        )


def _disconnect(rec: rr.RecordingStream, *, failed: bool) -> None:
    """Close the sinks (the file sink writes its footer); after a write failure, on a thread of
    its own, given up after :data:`DISCONNECT_AFTER_FAILURE_S` (Rerun may wait forever then)."""
    if not failed:
        rec.disconnect()
        return
    thread = threading.Thread(target=rec.disconnect, name="rerun-disconnect", daemon=True)
    thread.start()
    thread.join(DISCONNECT_AFTER_FAILURE_S)
    if thread.is_alive():
        log.debug("Rerun did not let go of the failed file sink: its at-exit shutdown skipped")
        rr.unregister_shutdown()


def _discard(
    rec: rr.RecordingStream,
    partial: Path | None,
    path: Path | None,
    servers: Sequence[WebViewerServer] = (),
) -> None:
    try:
        rec.disconnect()
    except Exception:  # pragma: no cover - at interpreter exit Rerun may already be gone
        pass
    for server in servers:
        server.stop()
    if partial is not None:
        partial.unlink(missing_ok=True)
        log.warning("recording %s was never closed: discarded", path)
