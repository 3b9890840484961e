"""Runs that cannot go on say so and never look complete."""

import json

from tests.helpers import run_cli


def test_read_only_results_folder_fails_with_a_clear_message(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "run").write_text("a file where the run folder should be")
    proc = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={ro / 'run'}", check=False)
    assert proc.returncode != 0 and "run" in proc.stderr


def test_failed_run_is_marked_failed_not_complete(tmp_path):
    # an impossible gymnasium kwarg passes config validation but fails when the env is made
    proc = run_cli("budget=smoke", "rerun=off", "+env.kwargs.no_such_kwarg=1", f"hydra.run.dir={tmp_path}",
                   check=False)
    assert proc.returncode == 1 and "nsbench: error:" in proc.stderr
    info = json.loads((tmp_path / "run.json").read_text()) if (tmp_path / "run.json").exists() else {}
    assert info.get("status") != "complete"
