"""Open a Rerun recording in the real web viewer, in headless Chromium, and check that it shows
the whole session.

    .venv/bin/python scripts/check_viewer.py out/demo.rrd [--out docs/images/viewer.png]

Serves FILE with ``rerun --web-viewer`` on loopback, opens the viewer in Debian's Chromium
(``apt-get install chromium``; software WebGL) through the DevTools protocol (the ``websockets``
library; screenshots decoded by Pillow: the extra ``viewer-check``), waits until a screenshot
shows the cell (the arm's orange) and the plots (many colours, not a blank or an error page),
then until the whole session shows: two screenshots ``--settle`` seconds apart match (the file
has finished loading) with the time cursor and the loaded data at the end of the time bar. It
saves that screenshot and exits 0; exit 1 if that did not happen within ``--timeout`` seconds
(the last frame is saved to look at), 2 on bad input. ``--render-only`` stops at the first
rendered frame. Only loopback addresses are used.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

HOST = "127.0.0.1"
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
)
ARM_RGB = np.array([230, 110, 30])
"""The arm's colour in ``models/irb140.xml`` as the viewer shades it, roughly (orange)."""


def stop_group(proc: subprocess.Popen) -> None:
    """Stop a process started with ``start_new_session=True`` and everything it started."""
    for sig, wait_s in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait_s)
            os.killpg(proc.pid, signal.SIGKILL)  # what it left behind in its group
        except subprocess.TimeoutExpired:
            continue
        except ProcessLookupError:
            pass
        return


def free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


class DevTools:
    """A client of Chrome's DevTools protocol over one WebSocket (the ``websockets`` library)."""

    def __init__(self, ws: Any, timeout_s: float = 120.0) -> None:
        self.ws = ws  # a websockets.sync.client.ClientConnection
        self.timeout_s = timeout_s
        self._id = 0

    @classmethod
    @contextlib.contextmanager
    def open(cls, ws_url: str, timeout_s: float = 120.0) -> Iterator[DevTools]:
        """Connect to a page's DevTools WebSocket; closed on leaving the ``with``."""
        from websockets.sync.client import connect

        # a large screenshot is megabytes of base64: above websockets' 1 MiB default
        with connect(ws_url, max_size=64 << 20, open_timeout=timeout_s) as ws:
            yield cls(ws, timeout_s)

    def call(self, method: str, **params: object) -> dict:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:  # events (Page.*) arrive in between; keep the answer to this call
            msg = json.loads(self.ws.recv(timeout=self.timeout_s))
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"DevTools {method}: {msg['error']}")
                return msg.get("result", {})


def decode_png(data: bytes) -> np.ndarray:
    """A PNG (what Chromium writes) as an (H, W, 3) uint8 array."""
    from PIL import Image

    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"), dtype=np.uint8)


CELL_VIEW_WIDTH = 0.6
"""The 3D view's share of the window width in the blueprint (``teleop.recording.blueprint``: the
cell column is 3 of 5 shares); the plots and logs are to its right."""


def judge(img: np.ndarray) -> tuple[bool, str]:
    """Did the viewer render the cell and the plots in the blueprint's layout? (True, why) or
    (False, why not).

    The cell: enough arm-orange pixels, most of them in the 3D view on the left (so the blueprint
    was applied: the default layout puts the 3D view elsewhere, as a thumbnail). The
    plots: many colours overall and in the right-hand column (lines, legends, log text).
    """
    h, w, _ = img.shape
    px = img.reshape(-1, 3).astype(np.int32)
    colours = len(np.unique(px[::3] // 8, axis=0))
    arm_mask = np.abs(img.astype(np.int32) - ARM_RGB).max(axis=2) < 60
    arm = int(arm_mask.sum())
    split = int(w * CELL_VIEW_WIDTH)
    left = int(arm_mask[:, :split].sum())
    right_px = img[:, split:].reshape(-1, 3).astype(np.int32)
    right_colours = len(np.unique(right_px[::3] // 8, axis=0))
    # plot lines may be orange too: most (not all) arm-coloured pixels are in the 3D view
    ok = colours > 300 and left > 400 and left >= 0.7 * arm and right_colours > 40
    return ok, (
        f"{colours} colour bins, {arm} arm-coloured px ({left} in the 3D view on the left), "
        f"{right_colours} colour bins in the plots on the right"
    )


TIME_PANEL_PX = 48
"""The height of the strip at the bottom of the window that holds the collapsed time panel."""
CURSOR_PX = 11
"""How far above the time bar the cursor's marker reaches [px]."""
AT_END = (0.98, 1.02)
"""The positions of the time cursor along the data of the time bar (0 start, 1 end) that count
as the end of the recording."""


def _dark(img: np.ndarray) -> np.ndarray:
    return img.astype(np.int32).sum(axis=2) < 200


def _longest_run(cols: np.ndarray, gap: int = 4) -> tuple[int, int] | None:
    """The first and last index of the longest run of true values, gaps of ``gap`` allowed."""
    idx = np.flatnonzero(cols)
    if idx.size == 0:
        return None
    breaks = np.flatnonzero(np.diff(idx) > gap + 1)
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [idx.size - 1]])
    k = int(np.argmax(idx[ends] - idx[starts]))
    return int(idx[starts[k]]), int(idx[ends[k]])


def time_cursor(img: np.ndarray) -> tuple[float | None, float | None, str]:
    """Where the time cursor is along the time bar of the collapsed time panel, and how far the
    bar's data (the thick part of the bar: what the viewer has loaded) reaches: fractions of the
    bar, 0 at its start, 1 at its end (``None`` when not found), and a readout.

    The bar is the long thin dark line in the bottom strip (:data:`TIME_PANEL_PX`), the data the
    thicker dark band on it, the cursor the dark marker just above them (within
    :data:`CURSOR_PX`; higher up are the tick labels of the plot above the panel).
    """
    strip = _dark(img[-TIME_PANEL_PX:])
    w = strip.shape[1]
    counts = strip.sum(axis=1)
    line = np.flatnonzero(counts >= 0.35 * w)
    bar = None if line.size == 0 else _longest_run(strip[line].any(axis=0))
    if bar is None or bar[1] - bar[0] < 0.3 * w:
        return None, None, "no time bar in the time panel"
    left, right = bar
    span = right - left
    # the data band: columns where the bar is thick (3 px or more), around the line
    lo, hi = max(line[0] - 6, 0), min(line[-1] + 7, len(counts))
    thick = strip[lo:hi, left : right + 1].sum(axis=0) >= 3
    run = _longest_run(thick)
    data = None if run is None or run[1] - run[0] < 0.02 * w else run[1] / span
    rows = np.flatnonzero(counts[lo:hi] >= 0.05 * w)
    top = lo + int(rows[0]) if rows.size else int(line[0])
    above = strip[max(top - CURSOR_PX, 0) : top, left : right + 8]
    marker = np.flatnonzero(above.any(axis=0))
    cursor = None if marker.size == 0 else (float(np.median(marker))) / span
    readout = (
        ("no time cursor" if cursor is None else f"time cursor at {cursor:.3f}")
        + " and "
        + ("no data" if data is None else f"data to {data:.3f}")
        + " of the time bar"
    )
    return cursor, data, readout


def at_end(cursor: float | None, data: float | None) -> bool:
    """Whether the time cursor and the data both reach the end of the time bar (:data:`AT_END`):
    the whole recording is loaded and shown up to its last sample."""
    lo, hi = AT_END
    return cursor is not None and data is not None and lo <= cursor <= hi and lo <= data <= hi


def settled(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two screenshots show the same plots and time panel (the recording has finished
    loading): the right-hand column and the time panel, below the top bar (whose latency
    readout changes all the time), differ by less than 0.5 grey level on average."""
    split = int(a.shape[1] * CELL_VIEW_WIDTH)
    top = TIME_PANEL_PX  # the top bar is about as high as the time panel
    plots = (slice(top, None), slice(split, None))
    diff = np.abs(a[plots].astype(np.int32) - b[plots].astype(np.int32)).mean()
    return bool(diff < 0.5)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("rrd", type=Path)
    p.add_argument("--out", type=Path, default=Path("out/viewer.png"))
    p.add_argument(
        "--timeout", type=float, default=600.0, help="seconds to wait for the whole session"
    )
    p.add_argument(
        "--settle",
        type=float,
        default=20.0,
        help="seconds between two screenshots that must match (the recording finished loading)",
    )
    p.add_argument(
        "--render-only",
        action="store_true",
        help="stop at the first rendered frame; do not wait for the whole session",
    )
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=800)
    args = p.parse_args(argv)
    for name in ("timeout", "settle"):
        if not getattr(args, name) > 0:
            print(f"check_viewer: error: --{name}: expected seconds > 0", file=sys.stderr)
            return 2
    if not args.rrd.is_file():
        print(f"check_viewer: error: {args.rrd}: no such recording", file=sys.stderr)
        return 2
    try:
        import PIL  # noqa: F401
        import websockets  # noqa: F401
    except ImportError as exc:
        print(
            f"check_viewer: error: needs the extra 'viewer-check' ({exc.name} is missing): "
            "pip install -e '.[viewer-check]' (make viewer-deps)",
            file=sys.stderr,
        )
        return 2
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    rerun = Path(sys.executable).with_name("rerun")
    if chromium is None or not rerun.exists():
        print(
            "check_viewer: error: needs chromium (apt-get install chromium) and rerun",
            file=sys.stderr,
        )
        return 2
    # SIGTERM as an exit, so that the viewer and the browser are stopped on the way out
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    web, grpc, cdp = free_port(), free_port(), free_port()
    env = dict(os.environ, RERUN_ANALYTICS="false")
    procs: list[subprocess.Popen] = []
    with tempfile.TemporaryDirectory() as profile:
        try:
            procs.append(
                subprocess.Popen(
                    [str(rerun), "--web-viewer", "--bind", HOST, "--web-viewer-port", str(web),
                     "--port", str(grpc), str(args.rrd)],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                    start_new_session=True,  # `rerun` is a wrapper: stop its binary with it
                )
            )  # fmt: skip
            procs.append(
                subprocess.Popen(
                    [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                     f"--window-size={args.width},{args.height}",
                     f"--remote-debugging-address={HOST}", f"--remote-debugging-port={cdp}",
                     "about:blank"],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                    start_new_session=True,  # Chromium's helper processes go with it
                )
            )  # fmt: skip
            return _check(args, web, grpc, cdp)
        finally:
            for proc in procs:
                stop_group(proc)


def _check(args: argparse.Namespace, web: int, grpc: int, cdp: int) -> int:
    t0 = time.monotonic()
    pages = None
    while pages is None:
        try:
            with urllib.request.urlopen(f"http://{HOST}:{cdp}/json/list", timeout=5) as r:
                pages = [pg for pg in json.load(r) if pg.get("type") == "page"]
        except OSError:
            if time.monotonic() - t0 > 30:
                print("check_viewer: failed: Chromium's DevTools never answered", file=sys.stderr)
                return 1
            time.sleep(0.5)
    proxy = urllib.parse.quote(f"rerun+http://{HOST}:{grpc}/proxy", safe="")
    url = f"http://{HOST}:{web}/?url={proxy}"
    with DevTools.open(pages[0]["webSocketDebuggerUrl"]) as tools:
        return _watch(args, tools, url, t0)


def _watch(args: argparse.Namespace, tools: DevTools, url: str, t0: float) -> int:
    """Open ``url`` and screenshot it until the whole session shows (or the render, with
    ``--render-only``), saving that frame; 0 then, 1 on ``--timeout``."""
    tools.call("Page.enable")
    tools.call("Page.navigate", url=url)
    why = "no screenshot yet"
    rendered: float | None = None
    last: np.ndarray | None = None
    last_png = b""
    while time.monotonic() - t0 < args.timeout:
        time.sleep(5 if rendered is None else args.settle)
        data = base64.b64decode(tools.call("Page.captureScreenshot", format="png")["data"])
        img = decode_png(data)
        ok, why = judge(img)
        cursor, data_end, where = time_cursor(img)
        why = f"{why}; {where}"
        print(f"  {time.monotonic() - t0:5.1f} s: {why}", file=sys.stderr)
        if not ok:
            continue
        if rendered is None:
            rendered = time.monotonic() - t0
        done = args.render_only or (
            last is not None and settled(last, img) and at_end(cursor, data_end)
        )
        last, last_png = img, data
        if done:
            _save(args.out, data)
            whole = "" if args.render_only else ", the whole session loaded, cursor at the end"
            print(
                f"viewer rendered {args.rrd} in {rendered:.0f} s{whole} "
                f"({time.monotonic() - t0:.0f} s; {why}): {args.out}"
            )
            return 0
    if last_png:  # the last rendered frame, to look at
        _save(args.out, last_png)
    what = "render" if rendered is None else "settle with the time cursor at the end"
    print(f"check_viewer: failed: the viewer did not {what} within {args.timeout:.0f} s ({why})",
          file=sys.stderr)  # fmt: skip
    return 1


def _save(out: Path, png: bytes) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_bytes(png)
    tmp.replace(out)


if __name__ == "__main__":
    sys.exit(main())
