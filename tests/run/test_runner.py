"""The runner's own records: a piece's start-up (the figure `--plan` adds per run and `make bench`
reports), and a stopped run's status however often the signal comes."""

import json
import subprocess
import sys
import time

from nsbench.run import build, provenance, runner
from tests.helpers import ROOT, smoke_config


def test_a_pieces_start_up_runs_to_its_first_generation_with_the_recorder_built(tmp_path, monkeypatch):
    """From the job's start to the first generation's start: what is built after the run writer (the
    Rerun recorder: its import alone is most of a second) is start-up too, as the issue defines it."""
    made = build.make_recorder

    def slow_recorder(*args, **kwargs):
        time.sleep(2.0)
        return made(*args, **kwargs)

    monkeypatch.setattr(build, "make_recorder", slow_recorder)
    monkeypatch.setattr(provenance, "_job_began", [time.time()])  # the job begins now
    began = time.time()
    info = runner.run(smoke_config(env="inverted_pendulum", method="es", generations=2), tmp_path)
    startup = info["pieces"][0]["startup_seconds"]
    assert 2.0 <= startup <= time.time() - began


def test_a_sigterm_repeated_while_the_run_records_its_stop_still_leaves_it_interrupted(tmp_path):
    """A sweep's launcher passes SIGTERM on to its workers again every second until they are gone.
    One that arrived after the run had stopped but before run.json said so met the worker's default
    handler: the process ended there, and the stopped run read "running" (seen in CI under load)."""
    code = f"""
import os, signal
from nsbench.run import runner
from nsbench.run.stopping import Interrupted
from tests.helpers import smoke_config

class TermAt:
    def on_generation(self, record):
        if record.generation == 1:
            os.kill(os.getpid(), signal.SIGTERM)  # kill <pid>: stop after this generation

record = runner.RunSession._record_failure
def repeated(self, exc):
    os.kill(os.getpid(), signal.SIGTERM)  # the launcher's repeat, as the stop is being recorded
    record(self, exc)
runner.RunSession._record_failure = repeated
cfg = smoke_config(env="inverted_pendulum", method="es", generations=5, checkpoint_every=1)
try:
    runner.run(cfg, {str(tmp_path / "run")!r}, extra_callbacks=[TermAt()])
except Interrupted:
    print("interrupted")
"""
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert (proc.returncode, proc.stdout.strip(), info["status"]) == (0, "interrupted", "interrupted"), proc.stderr[-500:]
    rows = (tmp_path / "run" / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + 2  # generations 0 and 1, then the stop
