"""Open a Rerun recording in the real web viewer, in headless Chromium, and check that it rendered.

    .venv/bin/python scripts/check_viewer.py out/demo.rrd [--out docs/images/viewer.png]

Serves FILE with ``rerun --web-viewer`` on loopback, opens the viewer in Debian's Chromium
(``apt-get install chromium``; software WebGL) through the DevTools protocol, waits until the
screenshot shows the cell (the arm's orange) and the plots (many colours, not a blank or an error
page), saves it, and exits 0; exit 1 if the viewer never rendered within ``--timeout`` seconds,
2 on bad input. Only loopback addresses are used.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
import zlib
from pathlib import Path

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
    """A minimal client of Chrome's DevTools protocol over one WebSocket (RFC 6455, text frames)."""

    def __init__(self, ws_url: str, timeout_s: float = 30.0) -> None:
        rest = ws_url.removeprefix("ws://")
        hostport, path = rest.split("/", 1)
        host, port = hostport.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=timeout_s)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("DevTools closed the connection during the handshake")
            head += chunk
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise ConnectionError(f"DevTools refused the WebSocket: {head[:200]!r}")
        self._buf = head.split(b"\r\n\r\n", 1)[1]
        self._id = 0

    def _recv_exact(self, n: int) -> bytes:
        while len(self._buf) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("DevTools closed the connection")
            self._buf += chunk
        out, self._buf = self._buf[:n], self._buf[n:]
        return out

    def _recv_message(self) -> dict:
        payload = b""
        while True:
            b0, b1 = self._recv_exact(2)
            n = b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack(">H", self._recv_exact(2))
            elif n == 127:
                (n,) = struct.unpack(">Q", self._recv_exact(8))
            payload += self._recv_exact(n)
            if b0 & 0x80:  # FIN
                return json.loads(payload)

    def call(self, method: str, **params: object) -> dict:
        self._id += 1
        data = json.dumps({"id": self._id, "method": method, "params": params}).encode()
        n = len(data)
        header = bytes([0x81])  # FIN + text
        if n < 126:
            header += bytes([0x80 | n])
        elif n < 1 << 16:
            header += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
        self.sock.sendall(header + mask + masked)
        while True:
            msg = self._recv_message()
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"DevTools {method}: {msg['error']}")
                return msg.get("result", {})

    def close(self) -> None:
        self.sock.close()


def decode_png(data: bytes) -> np.ndarray:
    """An 8-bit RGB or RGBA PNG (what Chromium writes) as an (H, W, 3) uint8 array."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour not in (2, 6):
                raise ValueError(f"unsupported PNG: depth {depth}, colour type {colour}")
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    stride = width * channels
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + stride)
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 0xFF
        else:  # sub, average, paeth depend on the pixel to the left: per pixel
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - channels] if x >= channels else 0
                b = prev[x]
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) >> 1
                else:
                    c = prev[x - channels] if x >= channels else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(height, width, channels)[:, :, :3].astype(np.uint8)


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


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("rrd", type=Path)
    p.add_argument("--out", type=Path, default=Path("out/viewer.png"))
    p.add_argument("--timeout", type=float, default=150.0, help="seconds to wait for the render")
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=800)
    args = p.parse_args(argv)
    if not args.rrd.is_file():
        print(f"check_viewer: error: {args.rrd}: no such recording", file=sys.stderr)
        return 2
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    rerun = Path(sys.executable).with_name("rerun")
    if chromium is None or not rerun.exists():
        print(
            "check_viewer: error: needs chromium (apt-get install chromium) and rerun",
            file=sys.stderr,
        )
        return 2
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
    tools = DevTools(pages[0]["webSocketDebuggerUrl"])
    proxy = urllib.parse.quote(f"rerun+http://{HOST}:{grpc}/proxy", safe="")
    url = f"http://{HOST}:{web}/?url={proxy}"
    tools.call("Page.enable")
    tools.call("Page.navigate", url=url)
    why = "no screenshot yet"
    while time.monotonic() - t0 < args.timeout:
        time.sleep(5)
        shot = tools.call("Page.captureScreenshot", format="png")
        img = decode_png(base64.b64decode(shot["data"]))
        ok, why = judge(img)
        print(f"  {time.monotonic() - t0:5.1f} s: {why}", file=sys.stderr)
        if ok:
            time.sleep(5)  # let the last panels settle, then keep that frame
            shot = tools.call("Page.captureScreenshot", format="png")
            args.out.parent.mkdir(parents=True, exist_ok=True)
            tmp = args.out.with_name(args.out.name + ".tmp")
            tmp.write_bytes(base64.b64decode(shot["data"]))
            tmp.replace(args.out)
            print(
                f"viewer rendered {args.rrd} in {time.monotonic() - t0:.0f} s ({why}): {args.out}"
            )
            tools.close()
            return 0
    tools.close()
    print(f"check_viewer: failed: the viewer did not render within {args.timeout:.0f} s ({why})",
          file=sys.stderr)  # fmt: skip
    return 1


if __name__ == "__main__":
    sys.exit(main())
