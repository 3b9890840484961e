"""make browse without a display (scripts/browse.sh): the web viewer on 127.0.0.1 only, one line
with its address and the ssh tunnel, no analytics banner; the page answers."""

import os
import signal
import socket
import subprocess
import time
import urllib.request

from tests.helpers import RERUN, ROOT, run_cli


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int) -> set[str]:
    """The local addresses listening on `port` (Linux's /proc/net/tcp, hex little-endian IPv4)."""
    found = set()
    for line in open("/proc/net/tcp").read().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        address, hexport = local.split(":")
        if state == "0A" and int(hexport, 16) == port:
            found.add(".".join(str(int(address[i:i + 2], 16)) for i in (6, 4, 2, 0)))
    return found


def test_browse_without_a_display_serves_the_web_viewer_on_loopback_and_says_where(tmp_path):
    run_cli("budget=smoke", "generations=2", f"hydra.run.dir={tmp_path / 'run'}")
    web, grpc = _free_port(), _free_port()
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "XDG_CONFIG_HOME", "CI")}
    env["HOME"] = str(tmp_path / "home")  # a first run of rerun: where it would print its analytics banner
    viewer = subprocess.Popen([str(ROOT / "scripts" / "browse.sh"), "native", str(tmp_path), RERUN],
                              env={**env, "WEB_PORT": str(web), "GRPC_PORT": str(grpc)},
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              start_new_session=True)  # its group: rerun's wrapper and the viewer it starts
    try:
        line = viewer.stdout.readline().strip()
        assert line == (f"browse: no display here, so the web viewer: 1 recording(s) at http://localhost:{web}/?url="
                        f"rerun%2Bhttp%3A%2F%2Flocalhost%3A{grpc}%2Fproxy (from another machine: ssh -L "
                        f"{web}:localhost:{web} -L {grpc}:localhost:{grpc} {socket.gethostname()}, then open it "
                        "there); Ctrl-C stops")
        deadline = time.time() + 60
        while time.time() < deadline and not (_listening(web) and _listening(grpc)):
            time.sleep(0.2)
        assert _listening(web) == {"127.0.0.1"} and _listening(grpc) == {"127.0.0.1"}
        assert urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=30).status == 200
    finally:
        os.killpg(viewer.pid, signal.SIGINT)  # Ctrl-C, as the line says, to the group as a terminal sends it
        try:
            rest, _ = viewer.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(viewer.pid, signal.SIGKILL)
            rest, _ = viewer.communicate(timeout=30)
    assert "analytics" not in rest.lower() and " INFO " not in rest  # nothing but the one line


def test_browse_with_nothing_to_open_says_so(tmp_path):
    out = subprocess.run([str(ROOT / "scripts" / "browse.sh"), "web", str(tmp_path), RERUN], capture_output=True,
                         text=True)
    assert out.returncode == 2 and out.stderr.strip() == (
        f"browse: no recording (*.rrd) under RUN={tmp_path}; a run writes one with rerun=save (the default)")
