"""Protocol files: what a study declared, read and checked; a bad one is one line naming the key."""

from pathlib import Path

import pytest
import yaml

from nsbench.analysis import protocol

GOOD = {"study": "s", "kind": "confirmatory", "declared": "2026-12-23, before the runs", "budget": "b",
        "sweep": "methods", "tasks": ["hopper"], "methods": ["es", "nsr_knn"], "seeds": [100, 101],
        "alpha": 0.05, "test": "exact paired sign-flip", "final": "paper",
        "delta": {"fraction": 0.1, "from": "x", "anchors": {"hopper": {"random": 34.0, "reference": 1274.0}}},
        "claims": {"2a": {"a": ["nsr_knn"], "b": "es", "tasks": ["hopper"]}}, "sequential": None}


def _write(tmp_path: Path, doc, name="s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def test_the_published_studies_declare_what_the_report_needs():
    for budget, tasks in (("quick", 4), ("long", 2)):
        p = protocol.for_budget(budget)
        assert p.kind == "exploratory" and "after the runs" in p.declared and len(p.tasks) == tasks
        assert {"1", "2a", "2b"} <= set(p.claims) and p.delta(p.tasks[0]) > 0
    assert protocol.for_budget("smoke") is None


def test_delta_is_the_declared_fraction_of_the_frozen_range(tmp_path):
    p = protocol.load(_write(tmp_path, GOOD))
    assert p.delta("hopper") == pytest.approx(0.1 * 1240.0)
    assert [(c.task, c.a, c.b) for c in p.family("2a")] == [("hopper", "nsr_knn", "es")]


@pytest.mark.parametrize("change,message", [
    ({"kind": "maybe"}, "kind='maybe': one of exploratory, confirmatory"),
    ({"seeds": [1, 1]}, "seeds=[1, 1]: a non-empty list of distinct whole numbers >= 0"),
    ({"alpha": 1.5}, "alpha=1.5: a number in (0, 1)"),
    ({"methods": ["es", "nsr_kn"]}, "methods: 'nsr_kn': allowed are es, ns_knn, ns_ae, nsr_knn, nsr_ae"),
    ({"claims": {"2a": {"a": ["ns_ae"], "b": "es", "tasks": ["hopper"]}}},
     "claims.2a: method 'ns_ae' is not one of the study's (es, nsr_knn)"),
    ({"delta": {"fraction": 0.1, "anchors": {}}}, "delta.anchors.hopper: needs numbers random and reference"),
    ({"final": "evaluation"}, "evaluation: missing (a mapping with episodes (K >= 1) and seed (final=evaluation))"),
    ({"final": "evaluation", "evaluation": {"episodes": 0, "seed": 1}},
     "evaluation={'episodes': 0, 'seed': 1}: needs whole numbers episodes >= 1 and seed >= 0"),
    ({"sequential": {"looks": [1, 3], "threshold": 0.0139}},
     "sequential={'looks': [1, 3], 'threshold': 0.0139}: needs looks (increasing seed counts, the last all 2 seeds) "
     "and a per-look threshold in (0, alpha/2]"),
    ({"sequential": {"looks": [1, 2], "threshold": 0.03}},
     "sequential={'looks': [1, 2], 'threshold': 0.03}: needs looks (increasing seed counts, the last all 2 seeds) "
     "and a per-look threshold in (0, alpha/2]"),
])
def test_a_bad_protocol_is_one_line_naming_the_key(tmp_path, change, message):
    path = _write(tmp_path, {**GOOD, **change})
    with pytest.raises(protocol.ProtocolError) as err:
        protocol.load(path)
    assert str(err.value) == f"{path}: {message}"


def test_two_protocols_for_one_budget_are_refused(tmp_path):
    _write(tmp_path, GOOD, "a.yaml")
    _write(tmp_path, GOOD, "b.yaml")
    with pytest.raises(protocol.ProtocolError, match="budget=b: two protocols declare it"):
        protocol.for_budget("b", tmp_path)


def test_the_paper_study_is_declared_confirmatory_with_its_looks_and_evaluation_episodes():
    p = protocol.for_budget("paper")
    assert p.confirmatory and "before any of its runs" in p.declared and p.final == "evaluation"
    assert min(p.seeds) >= 100 and p.looks == (11, 22) and p.threshold < p.alpha / 2
    earlier = set().union(*(protocol.for_budget(b).seeds for b in ("quick", "long")))
    assert not earlier & set(p.seeds)  # a new study's seeds are disjoint from every earlier study's


def test_a_study_launches_its_declared_runs_and_nothing_else():
    p = protocol.for_budget("paper")
    first = p.launch(p.looks[0])
    assert first[:4] == ["budget=paper", "+sweep=methods", "env=inverted_pendulum,inverted_double_pendulum,half_cheetah",
                         "method=es,ns_knn,ns_ae,nsr_knn,nsr_ae"]
    assert first[4] == "seed=" + ",".join(str(s) for s in range(100, 111))
    assert "evaluation.episodes=10" in first and "hydra.sweep.dir=results/sweeps/methods/paper" in first
    assert p.launch()[4].endswith(",121") and p.launch(24)[4].endswith(",121,122,123")  # costing a longer plan
