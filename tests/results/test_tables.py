"""Run folders on disk and the loader: damaged files are named, configs are read as data."""

import json
import warnings

import pytest

from nsbench.core.final import final_performance
from nsbench.results import run_folder, tables
from tests.helpers import run_cli


def test_truncated_metrics_of_a_complete_run_is_detected_naming_the_file(tmp_path):
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={tmp_path}")
    lines = (tmp_path / "metrics.csv").read_text().splitlines()
    (tmp_path / "metrics.csv").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(ValueError, match=r"metrics.csv: not the file the run wrote"):
        tables.load(tmp_path, strict=True)


def test_corrupted_run_json_is_detected(tmp_path):
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={tmp_path}")
    (tmp_path / "run.json").write_text('{"status": "compl')
    with pytest.raises(ValueError, match="run.json: corrupted"):
        tables.load(tmp_path, strict=True)


def test_configs_are_read_as_data_never_constructed(tmp_path):
    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "config.yaml").write_text("x: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(ValueError, match="config.yaml: unreadable config"):
        run_folder.read_config(tmp_path)


def test_half_written_run_is_skipped_with_a_warning_naming_it(tmp_path):
    good = tmp_path / "good"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={good}")
    bad = tmp_path / "bad"
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={bad}")
    info = json.loads((bad / "run.json").read_text())
    info["status"] = "running"
    (bad / "run.json").write_text(json.dumps(info))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = tables.load(tmp_path)
    assert set(df["run_dir"]) == {str(good)}
    assert any(str(bad) in str(w.message) for w in caught)


def test_load_names_each_runs_sweep_and_identity(tmp_path):
    sweep = tmp_path / "s"
    run_cli("-m", "+sweep=methods", "budget=smoke", "rerun=off", "quiet=true", "env=inverted_pendulum",
            "method=es", "seed=0", f"hydra.sweep.dir={sweep}")
    lone = tmp_path / "lone"
    run_cli("budget=smoke", "rerun=off", "method=es", "env=inverted_pendulum", f"hydra.run.dir={lone}")
    runs = tables.load(tmp_path, per="run").set_index("run_dir")
    assert runs.loc[str(lone), "sweep"] is None
    (swept,) = [d for d in runs.index if d != str(lone)]
    assert runs.loc[swept, "sweep"] == "methods"
    # the same configuration run twice is one computation: the same config hash
    assert runs.loc[swept, "config_hash"] == runs.loc[str(lone), "config_hash"]


def test_final_performance_paper_and_the_authors_box_plot_value():
    import numpy as np

    x = np.arange(300, dtype=float)
    assert final_performance(x) == np.mean(x[-30:])
    # theirs: np.mean(data[:-100]) of the 50-iteration trailing mean of the returns after updates 1..299
    trailing = [np.mean(np.r_[np.full(50, x[1]), x[1:]][j : j + 50]) for j in range(299)]
    assert final_performance(x, "authors") == pytest.approx(np.mean(trailing[:-100]), abs=0.5)
    assert np.isnan(final_performance(x[:100], "authors"))
    with pytest.raises(ValueError, match="final='best'"):
        final_performance(x, "best")
