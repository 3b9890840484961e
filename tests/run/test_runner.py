"""The runner's own record of a run's piece: its start-up, the figure `--plan` adds per run and
`make bench` reports."""

import time

from nsbench.run import build, provenance, runner
from tests.helpers import smoke_config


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
