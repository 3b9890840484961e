"""Claims judged by a protocol: holds, fails, negligible against delta, untestable where no
outcome could pass, interim until the declared seeds are in, and the floor and cap flagged."""

import numpy as np
import pandas as pd

from nsbench.analysis import judged, protocol
from tests.analysis.test_protocol import GOOD


def _runs(diffs, task="hopper", steps_full=False, base=500.0):
    rows = []
    for seed, d in enumerate(diffs):
        for method, value in (("es", base), ("nsr_knn", base + d)):
            for g in range(10):
                rows.append({"run_dir": f"{method}/{seed}", "env.name": task, "method.name": method, "seed": seed,
                             "generation": g, "centre_return": value, "env.max_episode_steps": 1000,
                             "centre_steps": 1000 if steps_full else 500})
    return judged.per_run(pd.DataFrame(rows), "paper")


def _protocol(tmp_path, seeds=8, **over):
    import yaml

    path = tmp_path / "p.yaml"
    # exploratory: these tests are of the verdicts; a confirmatory study's audit trail is test_audit.py's
    path.write_text(yaml.safe_dump({**GOOD, "kind": "exploratory", "seeds": list(range(seeds)), **over}))
    return protocol.load(path)  # delta on hopper: 124


def _verdict(tmp_path, diffs, seeds=8, **kw):
    return judged.family(_runs(diffs, **kw), _protocol(tmp_path, seeds), "2a")


def test_a_difference_beyond_delta_holds_and_one_within_it_is_negligible(tmp_path):
    rng = np.random.default_rng(0)
    assert _verdict(tmp_path, 300 + rng.normal(0, 20, 8))["verdict"].item() == "holds"
    assert _verdict(tmp_path, -300 + rng.normal(0, 20, 8))["verdict"].item() == "fails"
    small = _verdict(tmp_path, 4 + rng.normal(0, 2, 8))  # Hopper's long 2a: +4 on a plateau
    assert small["verdict"].item() == "negligible" and abs(small["d/delta"].item()) < 0.1
    assert _verdict(tmp_path, 124 + rng.normal(0, 60, 8))["verdict"].item() == "inconclusive"


def test_rows_whose_methods_have_not_diverged_are_untestable(tmp_path):
    table = _verdict(tmp_path, [0, 0, 0, 0, 0, 0, 0, 5.0])  # one seed differs: 1 x 2^-1 >= 0.025
    assert table["verdict"].item().startswith("untestable at this budget (1 of 8 seeds differ")


def test_until_the_declared_seeds_are_in_the_row_is_interim(tmp_path):
    table = _verdict(tmp_path, [300.0] * 6, seeds=8)
    assert table["verdict"].item() == "interim (6 of 8 seeds)"


def test_an_arm_at_the_cap_is_flagged(tmp_path):
    table = _verdict(tmp_path, [4.0] * 8, steps_full=True)
    assert "ES: 8 of 8 seeds at the cap" in table["flags"].item()
    assert "at the floor" in _verdict(tmp_path, [4.0] * 8, base=0.0)["flags"].item()  # random is 34


def test_all_seeds_differing_but_too_few_for_the_family_is_untestable_with_that_many(tmp_path):
    import yaml

    doc = {**GOOD, "kind": "exploratory", "seeds": list(range(5)), "tasks": ["hopper", "half_cheetah"],
           "delta": {**GOOD["delta"], "anchors": {**GOOD["delta"]["anchors"],
                                                  "half_cheetah": {"random": -150.0, "reference": 2200.0}}},
           "claims": {"2a": {"a": ["nsr_knn"], "b": "es", "tasks": ["hopper", "half_cheetah"]}}}
    path = tmp_path / "four.yaml"
    path.write_text(yaml.safe_dump(doc))
    runs = pd.concat([_runs([300.0] * 5), _runs([300.0] * 5, task="half_cheetah")])
    table = judged.family(runs.assign(run_dir=runs["run_dir"] + runs["env.name"]), protocol.load(path), "2a")
    assert table["verdict"].tolist() == ["untestable with 5 seeds (a directional test's smallest adjusted p, "
                                         "max(2 x 2^-5, 2^-5) = 0.0625, is >= alpha/2 = 0.025)"] * 2


def _sequential(tmp_path, diffs, looks=(8, 16)):
    p = _protocol(tmp_path, seeds=looks[-1], sequential={"looks": list(looks), "threshold": 0.0139})
    return judged.family(_runs(diffs), p, "2a")["verdict"].item()


def test_a_sequential_study_stops_a_row_at_the_first_look_that_decides_it(tmp_path):
    rng = np.random.default_rng(1)
    assert _sequential(tmp_path, [300.0] * 5) == "interim (5 of 8 seeds for look 1 of 2)"
    assert _sequential(tmp_path, 300 + rng.normal(0, 20, 8)) == "holds (look 1 of 2, 8 seeds)"
    noisy = 124 + rng.normal(0, 200, 8)
    assert _sequential(tmp_path, noisy) == "interim (8 of 16 seeds for look 2 of 2; look 1: inconclusive)"
    # look 1 undecided, then 8 more seeds clearly beyond delta: decided at look 2 on all 16
    assert _sequential(tmp_path, np.r_[noisy, 400 + rng.normal(0, 20, 8)]) == "holds (look 2 of 2, 16 seeds)"


def test_final_evaluation_reads_the_evaluation_episodes_and_a_run_without_them_is_not_judged(tmp_path):
    runs = _runs([300.0] * 8)
    p = _protocol(tmp_path, final="evaluation", evaluation={"episodes": 10, "seed": 1})
    metrics = pd.DataFrame([{"run_dir": r.run_dir, "env.name": r._2, "method.name": r._3, "seed": r.seed,
                             "generation": 0, "centre_return": 0.0, "evaluation_return": r.final}
                            for r in runs.itertuples()])
    assert judged.family(judged.per_run(metrics, "evaluation"), p, "2a")["verdict"].item() == "holds"
    metrics.loc[0, "evaluation_return"] = np.nan  # one run made without evaluation.episodes
    verdict = judged.family(judged.per_run(metrics, "evaluation"), p, "2a")["verdict"].item()
    assert verdict == "not judged: 1 of 16 runs have no evaluation episodes"
