"""The bench's novelty part writes the JSON the report reads."""

import json
import subprocess
import sys


def test_novelty_part_writes_the_json_the_report_reads(tmp_path):
    from nsbench.analysis import novelty_cost

    proc = subprocess.run([sys.executable, "-m", "nsbench.bench", "--parts", "novelty", "--novelty-sizes", "100,1000", "--novelty-fleet", "3",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    cost = novelty_cost.read((tmp_path / "novelty.json").read_text())
    assert cost["size"].tolist() == [100, 1000] and (cost[["knn_ms", "ae_ms", "seq_ae_ms"]] > 0).all().all()
    fleet = json.loads((tmp_path / "novelty_fleet.json").read_text())["rows"]  # a fleet's novelty, alone vs together
    assert [(r["kind"], r["runs"]) for r in fleet] == [("ae", 3), ("seq_ae", 3)] and fleet[0]["together_s"] > 0
    assert fleet[1]["one_batch_s"] > 0
