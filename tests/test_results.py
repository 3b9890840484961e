"""Storage faults, numerical faults and safe loading."""

import json
import os

import numpy as np
import pytest
import torch

from nsbench import checkpoint, results
from nsbench.envs.rollout import Rollouts
from nsbench.es import ES
from nsbench.pressure import RewardPressure
from nsbench.trainer import NumericalError, Trainer
from tests.conftest import run_cli


def test_truncated_metrics_of_a_complete_run_is_detected_naming_the_file(tmp_path):
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={tmp_path}")
    lines = (tmp_path / "metrics.csv").read_text().splitlines()
    (tmp_path / "metrics.csv").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(ValueError, match=r"metrics.csv: truncated or corrupted"):
        results.load(tmp_path)


def test_corrupted_run_json_is_detected(tmp_path):
    run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={tmp_path}")
    (tmp_path / "run.json").write_text('{"status": "compl')
    with pytest.raises(ValueError, match="run.json: corrupted"):
        results.load(tmp_path)


def test_corrupted_checkpoint_is_detected_and_never_unpickled(tmp_path):
    p = tmp_path / "checkpoint.pt"
    checkpoint.save(p, {"x": np.arange(3.0)})
    assert checkpoint.load(p)["x"].tolist() == [0.0, 1.0, 2.0]
    p.write_bytes(p.read_bytes()[:40])
    with pytest.raises(ValueError, match="checkpoint.pt: corrupted checkpoint"):
        checkpoint.load(p)

    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))

    torch.save({"evil": Evil()}, p)
    with pytest.raises(ValueError, match="corrupted checkpoint"):
        checkpoint.load(p)  # weights_only=True refuses arbitrary objects


@pytest.mark.parametrize("writer", ["text", "checkpoint"])
def test_a_full_disk_leaves_the_previous_file_intact(tmp_path, monkeypatch, writer):
    """ENOSPC in the middle of a write (as on a full disk): the old file survives, no temp file."""
    import errno

    target = tmp_path / ("run.json" if writer == "text" else "checkpoint.pt")
    write = (lambda v: results.atomic_write_text(target, v)) if writer == "text" else \
        (lambda v: checkpoint.save(target, {"v": v}))
    write("old")
    before = target.read_bytes()

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left"):
        write("new")
    assert target.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == [target.name]


def test_read_only_results_folder_fails_with_a_clear_message(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "run").write_text("a file where the run folder should be")
    proc = run_cli("budget=smoke", "rerun=off", f"hydra.run.dir={ro / 'run'}", check=False)
    assert proc.returncode != 0 and "run" in proc.stderr


def _fake_eval(returns):
    def run(params, reset_seeds, noise_seeds=None, obs_norm=None, track_obs=False):
        m = len(params)
        r = np.asarray(returns(m), dtype=np.float64)
        return Rollouts(r, np.zeros((m, 4)), np.zeros((m, 2, 2)), np.ones(m, dtype=np.int64), np.zeros((m, 1)),
                        np.zeros((m, 1)), np.ones(m, dtype=np.int64))
    return run


def test_nan_member_return_gets_worst_rank_and_is_counted():
    es = ES(np.zeros(3), seed=0, population=4)

    def returns(m):
        r = np.arange(m, dtype=float)
        r[1] = np.nan
        return r

    t = Trainer(es=es, evaluate=_fake_eval(returns), pressure=RewardPressure(), generations=2, seed=0)
    hist = t.run()
    assert hist[0]["nonfinite_members"] == 1 and np.isfinite(es.theta).all()


def test_nan_centre_return_stops_the_run_naming_generation_and_quantity():
    es = ES(np.zeros(3), seed=0, population=4)
    t = Trainer(es=es, evaluate=_fake_eval(lambda m: np.r_[np.zeros(m - 1), np.nan]), pressure=RewardPressure(),
                generations=3, seed=0)
    with pytest.raises(NumericalError, match="generation 0: centre return is nan"):
        t.run()


def test_failed_run_is_marked_failed_not_complete(tmp_path):
    # an impossible gymnasium kwarg passes config validation but fails when the env is made
    proc = run_cli("budget=smoke", "rerun=off", "+env.kwargs.no_such_kwarg=1", f"hydra.run.dir={tmp_path}",
                   check=False)
    assert proc.returncode == 1 and "nsbench: error:" in proc.stderr
    info = json.loads((tmp_path / "run.json").read_text()) if (tmp_path / "run.json").exists() else {}
    assert info.get("status") != "complete"


def test_configs_are_read_as_data_never_constructed(tmp_path):
    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "config.yaml").write_text("x: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(ValueError, match="config.yaml: unreadable config"):
        results.read_config(tmp_path)
