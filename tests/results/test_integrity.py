"""Damaged run folders are caught, named and left out: a finished run's metrics.csv is sealed
(row count and SHA-256 in run.json), runs written before seals are checked against their summary,
and no damaged file changes a number a reader computes."""

import hashlib
import io
import json
import shutil
import warnings

import pandas as pd
import pytest
import yaml

from nsbench.core.metrics import TIMING
from nsbench.results import integrity, packing, tables
from nsbench.run import runner
from tests.helpers import CrashAt, smoke_config


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Two complete smoke runs, made once; each test damages copies of them."""
    root = tmp_path_factory.mktemp("made")
    for seed in (0, 1):
        cfg = smoke_config(env="inverted_pendulum", method="es", seed=seed)
        d = root / f"seed={seed}"
        runner.run(cfg, d)
        (d / ".hydra").mkdir(exist_ok=True)
        (d / ".hydra" / "config.yaml").write_text(yaml.safe_dump(cfg))
    return root


@pytest.fixture
def runs(made, tmp_path):
    shutil.copytree(made, tmp_path / "runs")
    return tmp_path / "runs"


def _load(root, **kw):
    left = {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = tables.load(root, per="run", left_out=left, **kw)
    return df, left, [str(w.message) for w in caught]


def _legacy(run_dir):
    """The run.json a run written before seals has: no metrics_seal."""
    info = json.loads((run_dir / "run.json").read_text())
    info.pop(integrity.SEAL)
    (run_dir / "run.json").write_text(json.dumps(info))


def test_a_finished_run_records_its_metrics_row_count_and_sha256(runs):
    info = json.loads((runs / "seed=0" / "run.json").read_text())
    raw = (runs / "seed=0" / "metrics.csv").read_bytes()
    assert info[integrity.SEAL] == {"rows": info["generations_done"], "sha256": hashlib.sha256(raw).hexdigest()}
    df, left, said = _load(runs)
    assert len(df) == 2 and not left and not said


@pytest.mark.parametrize("legacy", [False, True], ids=["sealed", "before seals"])
def test_a_cut_last_line_is_left_out_naming_the_run_and_strict_fails(runs, legacy):
    bad = runs / "seed=1"
    if legacy:
        _legacy(bad)
    raw = (bad / "metrics.csv").read_bytes()
    (bad / "metrics.csv").write_bytes(raw[: len(raw) - 20])  # a partial copy: the end of the last line lost
    df, left, said = _load(runs)
    assert df["run_dir"].tolist() == [str(runs / "seed=0")]
    assert list(left) == [str(bad)] and "its last line is cut" in left[str(bad)]  # named as what it is, sealed or not
    assert len(said) == 1 and str(bad / "metrics.csv") in said[0] and "\n" not in said[0]
    with pytest.raises(integrity.DamagedRun, match="seed=1/metrics.csv"):
        tables.load(runs, strict=True)


def test_a_changed_value_in_a_run_written_before_seals_is_caught_by_its_summary(runs):
    bad = runs / "seed=1"
    _legacy(bad)
    lines = (bad / "metrics.csv").read_text().splitlines(keepends=True)
    header, last = lines[0].strip().split(","), lines[-1].split(",")
    col = header.index("centre_return")
    last[col] = str(float(last[col]) + 1.5)  # a flipped digit: the line is whole, the number is not
    (bad / "metrics.csv").write_text("".join(lines[:-1]) + ",".join(last))
    _, left, _ = _load(runs)
    assert "rows give final_performance" in left[str(bad)]


def test_nan_in_a_required_column_is_damage(runs):
    bad = runs / "seed=1"
    _legacy(bad)
    lines = (bad / "metrics.csv").read_text().splitlines(keepends=True)
    header = lines[0].strip().split(",")
    row = lines[2].split(",")
    row[header.index("env_steps")] = ""
    lines[2] = ",".join(row)
    (bad / "metrics.csv").write_text("".join(lines))
    _, left, _ = _load(runs)
    assert "required column 'env_steps'" in left[str(bad)]


@pytest.mark.parametrize("name,damage", [
    ("metrics.csv", b"\xff\xfe\x00garbage\x80\n"), ("metrics.csv", b""), ("run.json", b"\xff\xfe\x00\x80"),
    ("run.json", b""), ("run.json", b"[1, 2]"), (".hydra/config.yaml", b"\xff\xfe\x00\x80"),
    (".hydra/overrides.yaml", b"\xff\xfe\x00\x80"), (".hydra/overrides.yaml", b"{a: 1}"),
])
def test_one_unreadable_file_leaves_out_its_run_only(runs, name, damage):
    (runs / "seed=1" / name).write_bytes(damage)
    df, left, said = _load(runs)
    assert df["run_dir"].tolist() == [str(runs / "seed=0")]
    assert list(left) == [str(runs / "seed=1")] and name.split("/")[-1] in left[str(runs / "seed=1")]
    assert len(said) == 1 and "\n" not in said[0]


def test_pack_leaves_a_damaged_run_out_of_the_bundle_and_names_it(runs, tmp_path):
    raw = (runs / "seed=1" / "metrics.csv").read_bytes()
    (runs / "seed=1" / "metrics.csv").write_bytes(raw[:-5])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = packing.pack([runs], tmp_path / "b.parquet")
    packed = tables.load(out, per="run")
    assert packed["run_dir"].tolist() == ["seed=0"]
    assert any("seed=1/metrics.csv" in str(w.message) for w in caught)


def test_a_relaunch_computes_a_damaged_run_again_and_keeps_the_damaged_files(runs):
    bad = runs / "seed=1"
    whole = (bad / "metrics.csv").read_bytes()
    (bad / "metrics.csv").write_bytes(whole[:-7])
    info = runner.run(smoke_config(env="inverted_pendulum", method="es", seed=1), bad)
    assert info["status"] == "complete"
    again = pd.read_csv(bad / "metrics.csv").drop(columns=list(TIMING))
    pd.testing.assert_frame_equal(again, pd.read_csv(io.BytesIO(whole)).drop(columns=list(TIMING)))
    (kept,) = bad.glob("metrics.csv.damaged-*")
    assert kept.read_bytes() == whole[:-7] and len(list(bad.glob("run.json.damaged-*"))) == 1
    assert list(_load(runs)[1]) == []


def test_flipped_bytes_inside_a_bundles_data_are_an_error_never_a_number(runs, tmp_path):
    """In the middle of a column's pages (written without page checksums, such bytes were read as
    other numbers without a word: the bundle's CRC-32 per page is what catches them)."""
    import pyarrow.parquet as pq

    from nsbench.results import bundle

    path = packing.pack([runs], tmp_path / "b.parquet")
    meta = pq.ParquetFile(path).metadata
    chunks = [meta.row_group(0).column(i) for i in range(meta.num_columns)]
    big = max(chunks, key=lambda c: c.total_compressed_size)
    start = big.dictionary_page_offset if big.has_dictionary_page else big.data_page_offset
    at = start + big.total_compressed_size // 2
    raw = bytearray(path.read_bytes())
    raw[at : at + 8] = bytes(b ^ 0xFF for b in raw[at : at + 8])
    path.write_bytes(bytes(raw))
    with pytest.raises(bundle.BundleError, match="b.parquet: unreadable bundle .*CRC checksum verification failed"):
        tables.load(path)


def _rewritten(path, meta=None, run_dir=None):
    """The bundle at `path` with its metadata or its rows' run_dir replaced (as a hostile or broken file would)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from nsbench.results import bundle

    table = pq.read_table(path)
    if run_dir is not None:
        table = table.set_column(table.schema.get_field_index("run_dir"), "run_dir",
                                 pa.array([run_dir] * table.num_rows))
    raw = table.schema.metadata[bundle.META_KEY]
    table = table.replace_schema_metadata({bundle.META_KEY: raw if meta is None else meta})
    pq.write_table(table, path)
    return path


@pytest.mark.parametrize("what", ["grid folder", "absolute grid folder", "run folder", "not json", "no grids",
                                  "grid not lists"])
def test_unpack_writes_only_inside_its_root_and_malformed_metadata_is_one_line(runs, tmp_path, what):
    from nsbench.results import bundle, unpacking

    path = packing.pack([runs], tmp_path / "b.parquet")
    meta = bundle.metadata(path)
    if what == "grid folder":
        _rewritten(path, json.dumps({**meta, "grids": {"../../escaped": {"points": [], "overrides": []}}}).encode())
    elif what == "absolute grid folder":
        _rewritten(path, json.dumps({**meta, "grids": {str(tmp_path / "escaped"): {"points": [], "overrides": []}}}
                                    ).encode())
    elif what == "run folder":
        _rewritten(path, run_dir="../../escaped")
    elif what == "not json":
        _rewritten(path, b"{not json")
    elif what == "grid not lists":
        _rewritten(path, json.dumps({**meta, "grids": {"a": 5}}).encode())
    else:
        _rewritten(path, json.dumps({k: v for k, v in meta.items() if k != "grids"}).encode())
    root = tmp_path / "deep" / "er" / "root"
    with pytest.raises(bundle.BundleError) as err:
        unpacking.unpack(path, root)
    assert str(err.value).startswith(f"{path}: ") and "\n" not in str(err.value)
    assert not (tmp_path / "escaped").exists() and not (tmp_path / "deep" / "escaped").exists()
    assert not root.exists() or not list(root.rglob("run.json"))


def test_a_sweeps_interpolated_override_is_kept_as_typed_never_resolved_into_a_bundle(tmp_path, monkeypatch):
    """`es.optimizer=${oc.env:...}` on the command line: Hydra names the folder by what was typed; the
    bundle keeps that, not the packing user's environment (and packs where the variable is unset)."""
    from tests.helpers import run_cli

    monkeypatch.setenv("NSBENCH_TEST_OPT", "sgd")
    sweep = tmp_path / "sweeps" / "methods" / "smoke"
    run_cli("-m", "+sweep=methods", "budget=smoke", "rerun=off", "quiet=true", "budget.sweep_envs=inverted_pendulum",
            "method=es", "es.optimizer=${oc.env:NSBENCH_TEST_OPT}", f"hydra.sweep.dir={sweep}")
    monkeypatch.delenv("NSBENCH_TEST_OPT")
    path = packing.pack([tmp_path], tmp_path / "b.parquet")
    from nsbench.results import bundle

    (grid,) = bundle.metadata(path)["grids"].values()
    assert any("es.optimizer=${oc.env:NSBENCH_TEST_OPT}" in o for o in grid["overrides"]), grid
    assert "sgd" not in " ".join(grid["overrides"])
    assert tables.load(path, per="run")["config_hash"].tolist() == tables.load(tmp_path, per="run")["config_hash"].tolist()


def test_a_mid_run_value_changed_in_a_run_written_before_seals_is_caught_where_it_breaks_the_running_best(runs):
    bad = runs / "seed=1"
    _legacy(bad)
    df = pd.read_csv(bad / "metrics.csv")
    df.loc[0, "centre_return"] += 1000.0  # a new best no later row's best_return knows of
    df.to_csv(bad / "metrics.csv", index=False)
    _, left, _ = _load(runs)
    assert "best_return is not the running maximum" in left[str(bad)]


def test_a_bundle_run_whose_rows_disagree_with_its_run_json_is_left_out_and_never_unpacked(runs, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from nsbench.results import unpacking

    path = packing.pack([runs], tmp_path / "b.parquet")
    table = pq.read_table(path)
    df = table.to_pandas()
    df.loc[(df["run_dir"] == "seed=1") & (df["generation"] == 0), "centre_return"] += 1000.0
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(table.schema.metadata), path)
    with pytest.warns(UserWarning, match="run seed=1 of the bundle: best_return is not the running maximum"):
        assert tables.load(path, per="generation")["run_dir"].unique().tolist() == ["seed=0"]
    with pytest.warns(UserWarning, match="not unpacked, damaged: .*run seed=1"):
        assert unpacking.unpack(path, tmp_path / "root") == 1
    assert not (tmp_path / "root" / "seed=1").exists()


def test_a_damaged_run_json_of_an_interrupted_run_still_resumes_from_its_checkpoint(tmp_path):
    cfg = smoke_config(env="inverted_pendulum", method="es", generations=5, checkpoint_every=1)
    whole = runner.run(cfg, tmp_path / "whole")
    with pytest.raises(RuntimeError):
        runner.run(cfg, tmp_path / "broken", extra_callbacks=[CrashAt(2)])
    (tmp_path / "broken" / "run.json").write_bytes(b"\x00\xff")
    info = runner.run(cfg, tmp_path / "broken")
    assert info["status"] == "complete" and info["final_performance"] == whole["final_performance"]
    assert info["pieces"][-1]["from_generation"] == 3 and info["git_dirty"] is True  # resumed; first piece unknown


def test_a_damaged_bundle_run_is_named_in_left_out_fails_strict_and_is_never_repacked(runs, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = packing.pack([runs], tmp_path / "b.parquet")
    table = pq.read_table(path)
    df = table.to_pandas()
    df.loc[(df["run_dir"] == "seed=1") & (df["generation"] == 1), "env_steps"] = 1  # no longer rising
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(table.schema.metadata), path)
    left = {}
    with pytest.warns(UserWarning, match="env_steps does not rise"):
        assert tables.load(path, per="run", left_out=left)["run_dir"].tolist() == ["seed=0"]
    assert list(left) == ["seed=1"]
    with pytest.raises(integrity.DamagedRun, match="run seed=1 of the bundle"):
        tables.load(path, strict=True)
    with pytest.warns(UserWarning, match="left out, damaged"):
        again = packing.merge([path], tmp_path / "again.parquet")
    assert tables.load(again, per="run")["run_dir"].tolist() == ["seed=0"]


def _damaged(run_dir, how: str) -> None:
    """One line of a run's metrics.csv damaged as `how` says (the run made legacy first where its seal would
    catch the change before the rows do)."""
    path = run_dir / "metrics.csv"
    lines = path.read_text().splitlines(keepends=True)
    header = lines[0].strip().split(",")
    row = lines[2].rstrip("\n").split(",")
    if how == "sealed file changed":
        row[header.index("centre_return")] += "1"
    else:
        _legacy(run_dir)
    if how == "flipped value":
        row[header.index("centre_return")] = str(float(row[header.index("centre_return")]) + 1000.0)
    elif how == "empty required field":
        row[header.index("w")] = ""
    elif how == "NA spelt out":
        row[header.index("centre_steps")] = "NA"
    elif how == "not a number":
        row[header.index("env_steps")] = "many"
    elif how == "short row":
        row = row[: header.index("best_return")]
    elif how == "extra field":
        row = row + ["1"]
    elif how == "row lost":
        row = None
    lines[2] = None if row is None else ",".join(row) + "\n"
    if how == "blank line":
        lines.insert(2, "\n")
    elif how == "whitespace line":
        lines.insert(2, "   \n")
    text = "".join(line for line in lines if line is not None)
    if how == "BOM":
        text = "\ufeff" + text
    elif how == "old Mac line ends":
        text = text[:-1].replace("\n", "\r") + "\n"
    path.write_text(text)


@pytest.mark.parametrize("how", ["sealed file changed", "flipped value", "empty required field", "NA spelt out",
                                 "not a number", "short row", "extra field", "row lost", "blank line",
                                 "whitespace line", "BOM", "old Mac line ends", "whole"])
def test_the_check_without_pandas_judges_a_run_as_the_loader_does(runs, how):
    """A sweep's plan and skips, and a resume of a complete run, ask integrity.damage (csv, no pandas)
    whether a run is whole; the loader reads it with pandas. One file, one verdict: both accept it
    or both leave it out, for the same reason."""
    bad = runs / "seed=1"
    _damaged(bad, how)
    _, left, _ = _load(runs)
    found = integrity.damage(bad)
    if how in ("blank line", "whitespace line", "BOM", "old Mac line ends", "whole"):  # pandas reads the run's rows
        assert found is None and not left
    else:
        assert found is not None and list(left) == [str(bad)]
        assert found.split(": ", 1)[1].split(" (")[0] == left[str(bad)].split(": ", 1)[1].split(" (")[0], (found, left)
