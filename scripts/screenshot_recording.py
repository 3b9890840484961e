"""A screenshot of a recording in Rerun's web viewer, taken by headless Chromium: how the README's
recording pictures are made, and how to look at a recording on a machine without a display.

    python scripts/screenshot_recording.py results/runs/<run>/recording.rrd docs/shot.png [--wait 30]
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, timeout: float) -> bool:
    end = time.time() + timeout
    while time.time() < end:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return True
        time.sleep(0.2)
    return False


async def shoot(chromium: str, url: str, size: str, wait: float) -> bytes:
    """Load the page in headless Chromium, give the viewer `wait` real seconds (its WebAssembly
    and the recording load in real time, which --virtual-time-budget skips), capture it over the
    DevTools protocol (the `websockets` package)."""
    import websockets

    port = free_port()
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as profile:  # chromium's children may still write
        proc = subprocess.Popen([chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader",
                                 "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
                                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                                 f"--user-data-dir={profile}", f"--window-size={size}",
                                 f"--remote-debugging-port={port}", "about:blank"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            if not wait_for_port(port, 30):
                raise RuntimeError("chromium's DevTools port did not open")
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as r:
                page = next(t for t in json.load(r) if t["type"] == "page")
            async with websockets.connect(page["webSocketDebuggerUrl"], max_size=None) as ws:
                ids = iter(range(1, 1000))

                async def call(method, **params):
                    i = next(ids)
                    await ws.send(json.dumps({"id": i, "method": method, "params": params}))
                    while True:
                        msg = json.loads(await ws.recv())
                        if msg.get("id") == i:
                            return msg.get("result", {})

                width, height = (int(v) for v in size.split(","))
                await call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                           mobile=False)  # the page exactly this size (the window's frame takes some)
                await call("Page.navigate", url=url)
                await asyncio.sleep(wait)
                shot = await call("Page.captureScreenshot", format="png")
            return base64.b64decode(shot["data"])
        finally:
            proc.kill()
            proc.wait()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", type=Path)
    ap.add_argument("--blueprint", type=Path, help="an .rbl blueprint to open with it (rrb.Blueprint.save)")
    ap.add_argument("out", type=Path)
    ap.add_argument("--wait", type=float, default=30, help="seconds the viewer gets before the shot")
    ap.add_argument("--size", default="1600,900")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = ap.parse_args(argv)
    if not args.recording.is_file():
        print(f"recording={args.recording}: no such file", file=sys.stderr)
        return 2
    rerun = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    grpc, web = free_port(), free_port()
    env = dict(os.environ, RERUN_ANALYTICS="0")
    server = subprocess.Popen([rerun, "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc),
                               "--web-viewer-port", str(web), str(args.recording),
                               *([str(args.blueprint)] if args.blueprint else [])], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        if not wait_for_port(web, 30):
            print("the rerun web viewer did not start", file=sys.stderr)
            return 1
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
        png = asyncio.run(shoot(args.chromium, url, args.size, args.wait))
        args.out.write_bytes(png)
    finally:
        os.killpg(server.pid, signal.SIGKILL)  # the rerun entry point runs the viewer as a child
        server.wait()
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
