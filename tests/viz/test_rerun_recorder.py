"""The Rerun adapter, read back through the `rerun` CLI that ships with the wheel."""

import os
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

from nsbench.records import GenerationRecord, Rollouts
from tests.helpers import RERUN, entity_rows


def fake_record(g, m=6, length=5):
    rng = np.random.default_rng(g)
    pop = Rollouts(rng.normal(size=m), rng.normal(size=(m, length * 2)), rng.normal(size=(m, length, 2)),
                   np.full(m, 10), np.zeros((m, 2)), np.zeros((m, 2)), np.ones(m))
    metrics = {"generation": g, "centre_return": 1.0 + g, "pop_return_mean": 0.5, "pop_return_max": 2.0,
               "novelty_mean": 0.3, "novelty_max": 0.9, "w": 0.5, "model_loss": 0.1}
    return GenerationRecord(g, metrics, pop, pop.take(slice(0, 1)), rng.random(m), rng.normal(size=(20, length * 2)))


def test_adapter_logs_expected_entities_per_generation(tmp_path):
    from nsbench.viz.rerun_recorder import RerunRecorder

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="r1", bc_dim=2,
                        behavior_length=5, every=2, max_paths=4)
    for g in range(6):
        rec.on_generation(fake_record(g))
    rec.close()
    rows = entity_rows(tmp_path / "recording.rrd")
    for k in ("centre_return", "pop_return_mean", "pop_return_max"):
        assert rows[f"/metrics/returns/{k}"] == 6
    assert rows["/metrics/pressure/w"] == 6
    for path in ("/paths/population", "/paths/centre", "/behavior/population", "/behavior/archive"):
        assert rows[path] == 3, path  # every=2: generations 0, 2, 4


def test_sanitized_ids():
    from nsbench.viz.rerun_recorder import sanitize

    assert sanitize("env=hopper,method=ns_ae,novelty.hidden=[100,50],seed=0") == \
        "env_hopper_method_ns_ae_novelty.hidden_100_50_seed_0"


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.skipif(not Path("/usr/bin/chromium").exists(), reason="Debian's chromium is not installed")
def test_web_viewer_serves_a_recording_and_headless_chromium_renders_it(tmp_path):
    import time

    from matplotlib import image

    from nsbench.viz.rerun_recorder import RerunRecorder, _wait_for_port

    rec = RerunRecorder("save", tmp_path, application_id="nsbench_test", recording_id="web", bc_dim=2,
                        behavior_length=5)
    for g in range(5):
        rec.on_generation(fake_record(g))
    rec.close()
    grpc, web = _free_port(), _free_port()
    env = dict(os.environ, RERUN_ANALYTICS="0")
    server = subprocess.Popen([RERUN, "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc), "--web-viewer-port",
                               str(web), str(tmp_path / "recording.rrd")], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        assert _wait_for_port("127.0.0.1", web, 30)
        shot = tmp_path / "shot.png"
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
        subprocess.run(["/usr/bin/chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader",
                        "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={tmp_path / 'chrome'}", "--window-size=1280,800",
                        "--virtual-time-budget=20000", f"--screenshot={shot}", url],
                       capture_output=True, timeout=180)
        pixels = image.imread(shot)
        assert pixels.shape[:2] == (800, 1280) and pixels[..., :3].std() > 0.02  # a drawn page, not blank
    finally:
        # the `rerun` entry point runs the viewer binary as a child: end the whole group
        os.killpg(server.pid, signal.SIGKILL)
        server.wait()
        time.sleep(0.2)
