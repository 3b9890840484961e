"""Results bundles: packing is deterministic and loses nothing a figure or report reads, merging
equals packing at once, duplicates and conflicts are decided by (config_hash, seed), and a
bundle unpacked on a fresh machine lets a relaunched sweep skip what it holds."""

import hashlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from nsbench.core.final import final_performance
from nsbench.core.metrics import COLUMNS, TIMING
from nsbench.results import bundle, integrity, packing, run_folder, tables, unpacking
from tests.helpers import ROOT, run_cli

SWEEP = ("-m", "+sweep=methods", "budget=smoke", "rerun=off", "quiet=true", "budget.sweep_envs=inverted_pendulum")


def _sweep(root: Path, *over):
    run_cli(*SWEEP, *over, f"hydra.sweep.dir={root}/sweeps/methods/smoke")
    return root


@pytest.fixture(scope="module")
def roots(tmp_path_factory):
    """Two results roots, as two machines would leave them: seeds 0 and 1 of ES and NS-AE, and
    a maze run that keeps its end points."""
    a = _sweep(tmp_path_factory.mktemp("machine_a"), "method=es,ns_ae", "budget.method_seeds=0")
    run_cli("-m", "+sweep=maze", "method=ns_knn", "seed=0", "budget=smoke", "rerun=off", "quiet=true",
            f"hydra.sweep.dir={a}/sweeps/maze/smoke")
    b = _sweep(tmp_path_factory.mktemp("machine_b"), "method=es,ns_ae", "budget.method_seeds=1")
    return a, b


def _digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _relative(df: pd.DataFrame, root: Path) -> pd.DataFrame:
    return df.assign(run_dir=[Path(p).relative_to(root).as_posix() for p in df["run_dir"]])


def test_the_same_runs_pack_to_the_same_bytes(roots, tmp_path):
    a, _ = roots
    packing.pack([a], tmp_path / "one.parquet")
    packing.pack([a], tmp_path / "two.parquet")
    assert _digest(tmp_path / "one.parquet") == _digest(tmp_path / "two.parquet")


def test_a_bundle_loads_as_the_folders_do(roots, tmp_path):
    a, _ = roots
    path = packing.pack([a], tmp_path / "a.parquet")
    for per in ("generation", "run"):
        folders = _relative(tables.load(a, per=per), a)
        packed = tables.load(path, per=per)
        assert len(folders["run_dir"].unique()) == 3
        pd.testing.assert_frame_equal(folders, packed[folders.columns], check_like=False)
        assert set(packed.columns) == set(folders.columns)


def test_the_bundle_keeps_what_the_issue_lists(roots, tmp_path):
    a, _ = roots
    rows, meta = bundle.read_table(packing.pack([a], tmp_path / "a.parquet"))
    run = rows[rows["grid_point"] == "env=inverted_pendulum,method=ns_ae,seed=0"]
    assert len(run) == 3 and run["sweep"].eq("methods").all() and run["budget"].eq("smoke").all()
    info = json.loads((a / "sweeps/methods/smoke" / run["grid_point"].iloc[0] / "run.json").read_text())
    assert run["config_hash"].iloc[0] == info["config_hash"] and run["run.git_commit"].iloc[0] == info["git_commit"]
    assert run["run.kernels.policy"].iloc[0] == info["kernels"]["policy"] == "pinned"  # which runs replay where
    assert run["run.versions.torch"].iloc[0] == info["versions"]["torch"]
    assert run["run.kernels.blas"].iloc[0] == info["kernels"]["blas"] and info["kernels"]["blas"]
    assert run["run.wall_seconds"].iloc[0] == info["wall_seconds"] and run["run.status"].iloc[0] == "complete"
    assert run["cfg.novelty.kind"].iloc[0] == "ae" and run["cfg.seed"].iloc[0] == 0
    assert meta["grids"]["sweeps/methods/smoke"]["points"] == [
        "env=inverted_pendulum,method=es,seed=0", "env=inverted_pendulum,method=ns_ae,seed=0"]


def test_end_points_travel_with_the_bundle_and_back(roots, tmp_path):
    a, _ = roots
    run_dir = a / "sweeps/maze/smoke/env=point_maze,method=ns_knn,seed=0"
    path = packing.pack([a], tmp_path / "a.parquet")
    kept = tables.load(path, behaviors=True)
    kept = kept[kept["run_dir"] == "sweeps/maze/smoke/env=point_maze,method=ns_knn,seed=0"]
    original = run_folder.read_behaviors(run_dir)
    np.testing.assert_array_equal(np.stack(kept[bundle.END_POINTS].to_list()), original["final"])
    unpacking.unpack(path, tmp_path / "fresh")
    back = run_folder.read_behaviors(tmp_path / "fresh" / run_dir.relative_to(a))
    for k in ("generation", "final", "returns"):
        np.testing.assert_array_equal(back[k], original[k])


def test_merging_two_bundles_equals_packing_both_folders_at_once(roots, tmp_path):
    a, b = roots
    packing.pack([a], tmp_path / "a.parquet")
    packing.pack([b], tmp_path / "b.parquet")
    packing.merge([tmp_path / "a.parquet", tmp_path / "b.parquet"], tmp_path / "merged.parquet")
    packing.pack([a, b], tmp_path / "both.parquet")
    assert _digest(tmp_path / "merged.parquet") == _digest(tmp_path / "both.parquet")
    packing.merge([tmp_path / "b.parquet", tmp_path / "a.parquet"], tmp_path / "other_order.parquet")
    assert _digest(tmp_path / "other_order.parquet") == _digest(tmp_path / "both.parquet")
    grid = bundle.metadata(tmp_path / "both.parquet")["grids"]["sweeps/methods/smoke"]["points"]
    assert len(grid) == 4  # the union of both machines' launches
    # packing onto an existing bundle adds to it
    packing.pack([b], tmp_path / "a.parquet")
    assert _digest(tmp_path / "a.parquet") == _digest(tmp_path / "both.parquet")


def _copy_with_metrics(root: Path, to: Path, change) -> Path:
    """A copy of a results root whose ES seed-0 run wrote change(df) as its metrics.csv (and sealed it)."""
    shutil.copytree(root, to)
    metrics = to / "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0/metrics.csv"
    _written(metrics, change(pd.read_csv(metrics)))
    return to


def _written(metrics: Path, df: pd.DataFrame) -> None:
    """df as a run that computed these centre returns would have written and sealed it, its running
    best and run.json's summary with them (another computation's rows, not a damaged file)."""
    df = df.assign(best_return=df["centre_return"].cummax())
    df.to_csv(metrics, index=False)
    info = json.loads((metrics.parent / "run.json").read_text())
    summary = {"final_performance": final_performance(df["centre_return"].to_numpy()),
               "best_return": float(df["centre_return"].max())}
    (metrics.parent / "run.json").write_text(json.dumps({**info, **summary, integrity.SEAL: integrity.seal(metrics)}))


def test_an_identical_rerun_is_kept_once(roots, tmp_path):
    a, _ = roots
    again = _copy_with_metrics(a, tmp_path / "again", lambda df: df.assign(wall_time=df["wall_time"] + 1.0))
    packing.pack([a, again], tmp_path / "both.parquet")  # a rerun: same numbers, other timings
    rows = tables.load(tmp_path / "both.parquet")
    assert len(rows) == 3 * 3 and rows.groupby("run_dir")["generation"].apply(list).map(lambda g: g == [0, 1, 2]).all()


def test_a_run_resumed_before_wall_time_was_checkpointed_has_unknown_wall_seconds(roots, tmp_path):
    """Such a run's metrics.csv lost the wall_time of the rows before its resume, and its run.json
    counted only the last piece's seconds: per run, the bundle says unknown rather than too few."""
    a, _ = roots

    def lose_first_rows(df):
        df.loc[:1, "wall_time"] = np.nan
        return df

    old = _copy_with_metrics(a, tmp_path / "old", lose_first_rows)
    runs = tables.load(packing.pack([old], tmp_path / "old.parquet"), per="run").set_index("run_dir")
    resumed = "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0"
    assert np.isnan(runs.loc[resumed, "wall_seconds"])
    assert runs.drop(index=resumed)["wall_seconds"].gt(0).all()


def test_two_different_results_for_one_run_are_an_error_naming_both(roots, tmp_path):
    a, _ = roots

    def nudge(df):
        df.loc[1, "centre_return"] += 1e-9
        return df

    other = _copy_with_metrics(a, tmp_path / "other", nudge)
    with pytest.raises(bundle.BundleError, match=rf"two different results .*{a.name}.*{other.name}|"
                                                   rf"two different results .*{other.name}.*{a.name}"):
        packing.pack([a, other], tmp_path / "both.parquet")
    assert not (tmp_path / "both.parquet").exists()


def test_one_run_on_another_cpus_kernels_is_a_result_of_its_own(roots, tmp_path):
    """nsbench/core/kernels.py: the same config and seed on other kernels gives other numbers, both
    legitimate. In another sweep's folder both are kept; in the same folder it is an error."""
    import json

    a, _ = roots
    run = "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0"

    def elsewhere(to, folder):
        root = _copy_with_metrics(a, to, lambda df: df.assign(centre_return=df["centre_return"] + 1.0))
        info = json.loads((root / run / "run.json").read_text())
        info["kernels"] = {**info["kernels"], "blas": "openblas Sandybridge"}
        (root / run / "run.json").write_text(json.dumps(info))
        if folder != run:
            (root / folder).parent.mkdir(parents=True)
            shutil.move(root / run, root / folder)
        return root

    moved = elsewhere(tmp_path / "other_sweep", "sweeps/conjectures/smoke/method=es,seed=0")
    packing.pack([a, moved], tmp_path / "both.parquet")
    kept = pd.read_parquet(tmp_path / "both.parquet").drop_duplicates("run_dir")
    both = kept[kept["config_hash"] == kept.loc[kept["run_dir"] == run, "config_hash"].iloc[0]]
    assert set(both["run_dir"]) == {run, "sweeps/conjectures/smoke/method=es,seed=0"}
    assert both["run.kernels.blas"].nunique() == 2
    with pytest.raises(bundle.BundleError, match=r"holds two different runs: one run on two CPUs' kernels"):
        packing.pack([a, elsewhere(tmp_path / "same_folder", run)], tmp_path / "clash.parquet")


def test_an_es_run_recorded_with_torchs_kernels_and_one_recorded_without_are_one_run(roots, tmp_path):
    """Before 2026-12-25 every run recorded torch's kernels; an ES or kNN run now records none (it never
    imports torch, whose kernels decide none of its numbers). Its two copies are one run: packed once
    when they agree, an error when they do not, as for any run."""
    a, _ = roots
    run = "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0"

    def copy(to, torch_recorded: bool, shift: float = 0.0) -> Path:
        root = _copy_with_metrics(a, to, lambda df: df.assign(centre_return=df["centre_return"] + shift))
        info = json.loads((root / run / "run.json").read_text())
        recorded = {k: v for k, v in info["kernels"].items() if k not in ("torch_cpu", "mkl_cbwr")}
        info["kernels"] = {**recorded, **({"torch_cpu": "AVX2", "mkl_cbwr": "COMPATIBLE"} if torch_recorded else {})}
        (root / run / "run.json").write_text(json.dumps(info))
        return root

    packing.pack([copy(tmp_path / "before", True), copy(tmp_path / "since", False)], tmp_path / "both.parquet")
    both = pd.read_parquet(tmp_path / "both.parquet")
    assert len(both[both["run_dir"] == run]) == len(pd.read_csv(a / run / "metrics.csv"))  # once
    with pytest.raises(bundle.BundleError, match=r"two different results for run .* seed=0 on the same kernels"):
        packing.pack([copy(tmp_path / "before2", True), copy(tmp_path / "since2", False, 1.0)], tmp_path / "clash.parquet")


def test_the_kinds_whose_identity_counts_torchs_kernels_are_those_whose_scorer_uses_torch():
    """The config's sections and the scorers share their names (config/novelty.py, novelty/)."""
    import sys

    import nsbench.novelty
    from nsbench.config.novelty import NOVELTY_KINDS

    for kind, section in NOVELTY_KINDS.items():
        scorer = getattr(nsbench.novelty, section.__name__)
        assert ("torch" in vars(sys.modules[scorer.__module__])) == (kind in nsbench.novelty.TORCH_KINDS), kind


def test_a_rerun_on_other_kernels_replaces_its_run_and_the_bundle_keeps_the_rest(roots, tmp_path):
    """pack --replace: a published run re-run under other kernels (issue 48's pinned re-runs) takes
    its run's place, in the same folder; the bundle's other runs and its records stay as they were.
    A "re-run" under another config is refused, and the bundle is left unchanged."""
    a, _ = roots
    run = "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0"
    published = packing.pack([a], tmp_path / "published.parquet")
    rerun = _copy_with_metrics(a, tmp_path / "rerun", lambda df: df.assign(centre_return=df["centre_return"] + 1.0))
    info = json.loads((rerun / run / "run.json").read_text())
    (rerun / run / "run.json").write_text(json.dumps({**info, "kernels": {**info["kernels"], "policy": "other"}}))
    before, meta = pd.read_parquet(published), bundle.metadata(published)
    with pytest.warns(UserWarning, match=r"replaced by its re-run: " + re.escape(run)):
        packing.pack([rerun], published, include=[run], replace=True)
    after = pd.read_parquet(published)
    assert sorted(after["run_dir"].unique()) == sorted(before["run_dir"].unique())
    mine = after[after["run_dir"] == run]
    assert (mine["centre_return"].to_numpy() == before.loc[before["run_dir"] == run, "centre_return"].to_numpy() + 1).all()
    assert mine["run.kernels.policy"].eq("other").all()
    others = after["run_dir"] != run
    pd.testing.assert_frame_equal(after[others].reset_index(drop=True),
                                  before[before["run_dir"] != run][after.columns].reset_index(drop=True))
    assert bundle.metadata(published) == meta  # the bundle's grids (how its sweeps were launched) and studies

    (rerun / "sweeps" / "maze").rename(rerun / "sweeps" / "maze_again")  # a run the bundle does not hold
    with pytest.raises(bundle.BundleError, match=r"--replace: sweeps/maze_again/.* is not in the bundle"):
        packing.pack([rerun], published, include=["sweeps/maze_again/*"], replace=True)

    info = json.loads((rerun / run / "run.json").read_text())
    (rerun / run / "run.json").write_text(json.dumps({**info, "config_hash": "0" * 16}))
    kept = _digest(published)
    with pytest.raises(bundle.BundleError, match=r"--replace: .*is config_hash=.* a re-run has its run's config"):
        packing.pack([rerun], published, include=[run], replace=True)
    assert _digest(published) == kept


def test_an_unpacked_bundle_lets_a_relaunched_sweep_skip_its_runs(roots, tmp_path):
    a, _ = roots
    path = packing.pack([a], tmp_path / "a.parquet")
    fresh = tmp_path / "fresh"
    assert unpacking.unpack(path, fresh) == 3
    proc = run_cli(*SWEEP, "method=es,ns_ae", "budget.method_seeds=0", f"hydra.sweep.dir={fresh}/sweeps/methods/smoke")
    text = proc.stdout + proc.stderr
    assert text.count("already complete") == 2 and "complete: final performance" not in text  # nothing trained
    repacked = packing.pack([fresh], tmp_path / "re.parquet", include=["sweeps/methods/*"])
    original = packing.pack([a], tmp_path / "a_methods.parquet", include=["sweeps/methods/*"])
    pd.testing.assert_frame_equal(tables.load(repacked), tables.load(original))



def test_unpack_can_leave_out_runs_of_unrecorded_kernels_so_the_relaunch_computes_them_here(roots, tmp_path):
    """`unpack --leave-out-recorded unknown`: the runs made before run.json recorded kernels are not
    written, so the relaunched sweep re-runs exactly those, pinned, and skips the rest."""
    a, _ = roots
    old = tmp_path / "old"
    shutil.copytree(a, old)
    es = next(d for d in run_folder.run_dirs(old / "sweeps/methods/smoke") if "method=es" in d.name)
    info = json.loads((es / run_folder.RUN_FILE).read_text())
    del info["kernels"]  # as the runs of 2026-12-15 and 18 were written
    (es / run_folder.RUN_FILE).write_text(json.dumps(info))
    path = packing.pack([old], tmp_path / "old.parquet")
    fresh = tmp_path / "fresh"
    out = _analysis("unpack", path, "-o", fresh, "--leave-out-recorded", "unknown")
    assert out.returncode == 0 and "unpack: 2 run folders written" in out.stdout, out.stderr
    assert not (fresh / es.relative_to(old)).exists()
    proc = run_cli(*SWEEP, "method=es,ns_ae", "budget.method_seeds=0", f"hydra.sweep.dir={fresh}/sweeps/methods/smoke")
    text = proc.stdout + proc.stderr
    assert text.count("already complete") == 1 and text.count("complete: final performance") == 1
    again = json.loads((fresh / es.relative_to(old) / run_folder.RUN_FILE).read_text())
    assert again["kernels"]["policy"] == "pinned"
    cols = [c for c in COLUMNS if c not in TIMING]
    rerun, first = (pd.read_csv(d / run_folder.METRICS_FILE)[cols] for d in (fresh / es.relative_to(old), a / es.relative_to(old)))
    pd.testing.assert_frame_equal(rerun, first)  # here, the same numbers again

def _analysis(*args):
    return subprocess.run([sys.executable, "-m", "nsbench.analysis", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_figures_and_report_from_a_bundle_equal_those_from_the_folders(roots, tmp_path):
    a, _ = roots
    path = tmp_path / "a.parquet"
    assert _analysis("pack", a, "-o", path).returncode == 0
    folders, packed = tmp_path / "folders", tmp_path / "packed"
    for what in ("fig1", "fig_maze"):
        for out, source in ((folders, ["--root", a]), (packed, ["--from", path])):
            proc = _analysis(what, "--budget", "smoke", "--out", out, *source)
            assert proc.returncode == 0, proc.stderr
        stem = what
        assert (folders / f"{stem}.csv").read_bytes() == (packed / f"{stem}.csv").read_bytes()
    proc = _analysis("report", "--budget", "smoke", "--root", a)
    assert proc.returncode == 0, proc.stderr
    proc = _analysis("report", "--budget", "smoke", "--root", packed, "--from", path)
    assert proc.returncode == 0, proc.stderr
    assert (a / "REPORT.md").read_text() == (packed / "REPORT.md").read_text()


@pytest.mark.parametrize("args, message", [
    (["pack", "nowhere", "-o", "x.parquet"], "nowhere: no such results folder"),
    (["pack", ".", "-o", "x.csv"], "-o x.csv: a bundle's name ends in .parquet"),
    (["merge", "a.csv", "-o", "x.parquet"], "not a bundle (*.parquet): a.csv"),
    (["fig1", "--from", "missing.parquet"], "--from missing.parquet: no such file"),
])
def test_bad_input_is_one_line_naming_it(args, message, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "nsbench.analysis", *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode != 0
    assert proc.stderr.strip().splitlines() == [f"analysis: error: {message}"]
    assert not (tmp_path / "x.parquet").exists()


def test_one_configuration_in_two_sweeps_keeps_both_folders(roots, tmp_path):
    """Fig 5's seq_length at L=50 and archive_size at 1000 are one configuration: each sweep keeps
    its grid point (the same result under both folders), and a different result under the other
    folder is still an error."""
    a, _ = roots
    root = tmp_path / "root"
    shutil.copytree(a, root)
    src = root / "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0"
    shutil.copytree(src, root / "sweeps/other/smoke/env=inverted_pendulum,method=es,seed=0")
    runs = packing.pack([root], tmp_path / "both.parquet")
    dirs = set(bundle.tidy(runs, per="run")["run_dir"])
    assert {"sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0",
            "sweeps/other/smoke/env=inverted_pendulum,method=es,seed=0"} <= dirs
    metrics = root / "sweeps/other/smoke/env=inverted_pendulum,method=es,seed=0/metrics.csv"
    df = pd.read_csv(metrics)
    df.loc[0, "centre_return"] += 1.0
    _written(metrics, df)
    with pytest.raises(bundle.BundleError, match="two different results"):
        packing.pack([root], tmp_path / "bad.parquet")


def test_one_sweep_from_a_bundle_is_typed_as_its_folder_alone(roots, tmp_path):
    """The figures read one sweep at a time: from a bundle that also holds other sweeps (the maze,
    with other config keys), a sweep's frame has the columns and dtypes its folder alone gives."""
    from nsbench.analysis.data import Results

    a, _ = roots
    path = packing.pack([a], tmp_path / "a.parquet")
    folders, packed = Results(a).runs("methods", "smoke"), Results(a, path).runs("methods", "smoke")
    folders = _relative(folders, a)
    pd.testing.assert_frame_equal(folders, packed[folders.columns])
    assert set(packed.columns) == set(folders.columns)


def test_one_run_folder_holding_two_different_runs_is_an_error(roots, tmp_path):
    a, _ = roots
    other = tmp_path / "other"
    shutil.copytree(a, other)
    info_path = other / "sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0/run.json"
    info = json.loads(info_path.read_text())
    info["config_hash"] = "0" * 16  # as if its config changed between two packs
    info_path.write_text(json.dumps(info))
    with pytest.raises(bundle.BundleError, match="env=inverted_pendulum,method=es,seed=0 holds two different runs"):
        packing.pack([a, other], tmp_path / "both.parquet")


def _with_bench(source: Path, root: Path, timings: str) -> Path:
    """A copy of the results root `source` whose bench measured `timings`."""
    shutil.copytree(source, root)
    (root / "bench").mkdir(exist_ok=True)
    (root / "bench/novelty.json").write_text(timings)
    return root


def test_a_bench_result_packed_onto_a_bundle_replaces_its_own_but_two_bundles_still_conflict(roots, tmp_path):
    """make bench re-measures: packing the root onto the bundle keeps the newer timings; merging
    two bundles whose timings differ is still an error (neither is newer)."""
    root = _with_bench(roots[0], tmp_path / "root", '{"rows": "first"}')
    path = packing.pack([root], tmp_path / "b.parquet")
    (root / "bench/novelty.json").write_text('{"rows": "again"}')
    packing.pack([root], path)
    assert bundle.metadata(path)["bench"]["novelty"] == '{"rows": "again"}'
    other = packing.pack([root], tmp_path / "other.parquet", onto=False)
    (root / "bench/novelty.json").write_text('{"rows": "third"}')
    third = packing.pack([root], tmp_path / "third.parquet", onto=False)
    with pytest.raises(bundle.BundleError, match="two different bench results 'novelty'"):
        packing.merge([other, third], tmp_path / "merged.parquet")


def test_bench_timings_unpacked_from_one_bundle_are_not_packed_into_another(roots, tmp_path):
    """A root unpacked from the quick bundle holds its bench/ timings for reports; packing that root
    into the paper bundle must not carry them there as if measured with the paper's runs. They go
    back into the bundle they came from, and a re-measurement (make bench) goes anywhere."""
    quick = packing.pack([_with_bench(roots[0], tmp_path / "quick_root", '{"rows": "quick"}')], tmp_path / "quick.parquet")
    here = tmp_path / "here"
    unpacking.unpack(quick, here)
    assert (here / "bench/novelty.json").read_text() == '{"rows": "quick"}'  # a report from the folder reads it
    shutil.copytree(roots[1], here, dirs_exist_ok=True)  # this machine's own runs beside the unpacked ones
    with pytest.warns(UserWarning, match=r"left out .*bench/novelty.json: unpacked from .*quick.parquet"):
        paper = packing.pack([here], tmp_path / "paper.parquet")
    assert bundle.metadata(paper)["bench"] == {}
    packing.pack([here], quick)  # back into its own bundle: the same timings, kept
    assert bundle.metadata(quick)["bench"]["novelty"] == '{"rows": "quick"}'
    (here / "bench/novelty.json").write_text('{"rows": "measured here"}')
    packing.pack([here], paper)
    assert bundle.metadata(paper)["bench"]["novelty"] == '{"rows": "measured here"}'


def test_replay_agrees_with_runs_made_here_and_names_where_one_differs(roots, tmp_path):
    """python -m nsbench.launch.replay reruns a bundle's first generations under this process's kernels:
    the runs made here agree; a run whose rows differ (as another CPU's would) is named, with the
    generation and the column where it first differs."""
    from nsbench.launch import replay

    a, _ = roots
    copy = tmp_path / "copy"
    shutil.copytree(a / "sweeps/methods", copy / "sweeps/methods")
    changed = copy / "sweeps/methods/smoke/env=inverted_pendulum,method=ns_ae,seed=0/metrics.csv"
    metrics = pd.read_csv(changed)
    metrics.loc[1, "novelty_mean"] = np.nextafter(metrics.loc[1, "novelty_mean"], np.inf)  # one last bit
    _written(changed, metrics)
    table = replay.replay(packing.pack([copy], tmp_path / "b.parquet"), generations=2, log=lambda line: None)
    by_run = table.set_index("run_dir")
    assert by_run["agrees"].to_dict() == {"sweeps/methods/smoke/env=inverted_pendulum,method=es,seed=0": True,
                                          "sweeps/methods/smoke/env=inverted_pendulum,method=ns_ae,seed=0": False}
    row = by_run.loc["sweeps/methods/smoke/env=inverted_pendulum,method=ns_ae,seed=0"]
    assert (row["first_difference"], row["columns"]) == (1, "novelty_mean")


def test_include_picks_runs_from_a_bundle_as_from_its_folders_and_keeps_the_bundle_packed_onto(roots, tmp_path):
    """--include filters a bundle source's runs and sweep records as it filters a folder's, so one sweep
    can be taken out of a published bundle; the bundle being added to is never filtered."""
    a, b = roots
    whole = packing.pack([a], tmp_path / "whole.parquet")
    from_folder = packing.pack([a], tmp_path / "folder.parquet", include=["sweeps/maze/*"])
    from_bundle = packing.pack([whole], tmp_path / "bundle.parquet", include=["sweeps/maze/*"])
    packed, folder = tables.load(from_bundle, per="generation"), tables.load(from_folder, per="generation")
    pd.testing.assert_frame_equal(packed[folder.columns], folder)  # the whole bundle's other columns: empty here
    assert packed.drop(columns=folder.columns).isna().all().all()
    assert set(tables.load(from_bundle, per="run")["run_dir"].str.split("/").str[1]) == {"maze"}
    assert list(bundle.read_table(from_bundle)[1]["grids"]) == ["sweeps/maze/smoke"]

    packing.pack([b], from_bundle, include=["sweeps/methods/*"])  # onto: the maze run stays
    kept = tables.load(from_bundle, per="run")["run_dir"].str.split("/").str[1]
    assert sorted(kept) == ["maze", "methods", "methods"]


def test_the_bundle_named_again_as_a_source_is_read_once_as_the_bundle(roots, tmp_path):
    """`pack sub/../x.parquet -o x.parquet --replace` is the bundle itself, not re-runs of all its runs."""
    import warnings

    a, _ = roots
    whole = packing.pack([a], tmp_path / "whole.parquet")
    before = _digest(whole)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        (tmp_path / "sub").mkdir()
        packing.pack([tmp_path / "sub" / ".." / "whole.parquet"], whole, replace=True)
    assert not [w for w in caught if "replaced" in str(w.message)]
    assert _digest(whole) == before
