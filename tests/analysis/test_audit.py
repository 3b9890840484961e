"""The audit trail of a confirmatory study: a verdict only from runs made from a commit that holds
the protocol as it reads now, with no uncommitted changes, begun after the protocol's commit; any
other run makes its row "not judged", with the reason. And a study's runs are launched only from a
committed protocol."""

import subprocess
import sys

import pandas as pd
import yaml

from nsbench.analysis import audit, judged, protocol
from tests.analysis.test_protocol import GOOD
from tests.helpers import ROOT

SEEDS = list(range(100, 108))


def _git(repo, *args) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True).stdout.strip()


def _commit(repo, message) -> tuple[str, float]:
    _git(repo, "add", "-A")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", message)
    return _git(repo, "rev-parse", "HEAD"), float(_git(repo, "log", "-1", "--format=%ct"))


def _study(tmp_path):
    """A checkout with a commit before the protocol, then the protocol's commit."""
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / "README").write_text("before the study\n")
    before, _ = _commit(repo, "before")
    path = repo / "paper.yaml"
    path.write_text(yaml.safe_dump({**GOOD, "budget": "smoke", "seeds": SEEDS}))
    declared, when = _commit(repo, "the protocol, before its runs")
    return path, before, declared, when


def _runs(commit, started, dirty=False) -> pd.DataFrame:
    """Every declared run (budget=smoke, Hopper, ES and NSR-KNN, 8 seeds), with the config_hash make study gives it."""
    rows = [{"run_dir": f"{m}/{s}", "env.name": "hopper", "method.name": m, "seed": s, "final": 500.0 + d,
             "full_episodes": False, "run_git_commit": commit, "run_git_dirty": dirty, "run_started": started,
             "config_hash": audit._declared_hash(("budget=smoke", "env=hopper", f"method={m}"), s)}
            for s in SEEDS for m, d in (("es", 0.0), ("nsr_knn", 300.0 + s))]
    return pd.DataFrame(rows)


def _verdict(path, runs) -> str:
    return judged.family(runs, protocol.load(path), "2a")["verdict"].item()


def test_runs_made_from_the_protocols_commit_after_it_are_judged(tmp_path):
    path, _, declared, when = _study(tmp_path)
    assert _verdict(path, _runs(declared, when + 60)) == "holds"


def test_a_run_made_before_its_protocols_commit_is_not_judged(tmp_path):
    path, _, declared, when = _study(tmp_path)
    runs = _runs(declared, when + 60)
    runs.loc[runs["seed"] == 103, "run_started"] = when - 3600  # one seed's runs began before the protocol
    assert _verdict(path, runs) == ("not judged: 2 of 16 runs fail the protocol's audit trail (begun before the "
                                    f"protocol's commit {declared[:12]})")


def test_a_run_from_a_commit_without_the_protocol_or_from_a_dirty_checkout_is_not_judged(tmp_path):
    path, before, declared, when = _study(tmp_path)
    assert "which has no paper.yaml: the run is older than its protocol" in _verdict(path, _runs(before, when + 60))
    assert "with uncommitted changes" in _verdict(path, _runs(declared, when + 60, dirty=True))
    assert "made from no recorded commit" in _verdict(path, _runs(None, when + 60))


def test_a_run_of_another_config_or_a_second_run_of_a_seed_is_not_judged(tmp_path):
    path, _, declared, when = _study(tmp_path)
    runs = _runs(declared, when + 60)
    other = runs.copy()
    other.loc[other["run_dir"] == "es/101", "config_hash"] = audit._declared_hash(("budget=smoke", "env=hopper", "method=es", "es.sigma=0.05"), 101)
    assert "es/101 is not the declared run of its task, method and seed" in _verdict(path, other)
    twice = pd.concat([runs, runs.iloc[[0]].assign(run_dir="es/100-again")], ignore_index=True)
    assert "two runs of hopper es seed 100 (es/100, es/100-again)" in _verdict(path, twice)


def test_changing_a_protocol_after_its_runs_leaves_them_unjudged(tmp_path):
    path, _, declared, when = _study(tmp_path)
    runs = _runs(declared, when + 60)
    path.write_text(yaml.safe_dump({**GOOD, "budget": "smoke", "seeds": SEEDS, "alpha": 0.1}))
    assert _verdict(path, runs).startswith("not judged: 16 of 16 runs fail the protocol's audit trail (no git history")
    _commit(repo=path.parent, message="alpha raised after the runs")
    assert "whose paper.yaml differs from the present one: the protocol changed" in _verdict(path, runs)


def test_a_study_is_not_launched_from_a_protocol_with_uncommitted_changes(tmp_path):
    path, _, _, _ = _study(tmp_path)
    path.write_text(path.read_text().replace("alpha: 0.05", "alpha: 0.1"))
    proc = subprocess.run([sys.executable, "-m", "nsbench.analysis", "study", "--protocol", str(path)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert f"{path}: has uncommitted changes; commit the protocol before its runs" in proc.stderr
    assert not (tmp_path / "repo" / "results").exists()


def test_a_resumed_run_is_judged_only_if_every_piece_passes(tmp_path):
    import json

    path, _, declared, when = _study(tmp_path)
    clean = {"git_commit": declared, "git_dirty": False, "began": when + 60, "from_generation": 0}
    runs = _runs(declared, when + 60).assign(run_pieces=json.dumps([clean, dict(clean, from_generation=40)]))
    assert _verdict(path, runs) == "holds"
    begun_dirty = json.dumps([dict(clean, git_dirty=True), dict(clean, from_generation=40)])
    runs.loc[runs["run_dir"] == "es/100", "run_pieces"] = begun_dirty  # begun dirty, resumed clean
    assert "with uncommitted changes" in _verdict(path, runs)


def test_an_interim_confirmatory_row_prints_no_numbers(tmp_path):
    path, _, declared, when = _study(tmp_path)
    runs = _runs(declared, when + 60)
    row = judged.family(runs[runs["seed"] < 105], protocol.load(path), "2a").iloc[0]  # 5 of the 8 declared seeds
    assert row["verdict"] == "interim (5 of 8 seeds)" and row["flags"] == ""
    assert all(pd.isna(row[c]) for c in judged.BLINDED)
