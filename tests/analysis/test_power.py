"""Power before a study's runs: the simulated verdicts are judged.py's, the two-look threshold keeps
each direction's family-wise error at alpha / 2 where alpha / 2 at both looks would not, and more
seeds or less spread never lower the power."""

import numpy as np

from nsbench.analysis import judged, power, protocol, verdicts
from tests.analysis.test_judged import _protocol, _runs


def _rows(sd, delta=100.0, m=1):
    return [power.Row("2a", "hopper", f"a{i}", "es", delta, sd, "pilot", 0.0) for i in range(m)]


def test_the_vectorised_holm_is_the_reports():
    p = np.random.default_rng(0).random((50, 6))
    assert np.allclose(power.holm(p), np.array([verdicts.holm(row) for row in p]))


def test_a_simulated_family_gets_the_verdicts_the_report_would_give(tmp_path):
    rng = np.random.default_rng(3)
    p = _protocol(tmp_path)  # hopper, delta 124, 8 seeds, 2a: one row
    for d in (300 + rng.normal(0, 20, 8), -300 + rng.normal(0, 20, 8), rng.normal(0, 2, 8), rng.normal(124, 60, 8)):
        signs, exact = power._signs(8, rng)
        code = power.verdicts(d[None, None, :], np.array([p.delta("hopper")]), 0.025, signs, exact)[0, 0]
        assert power.VERDICTS[code] == judged.family(_runs(d), p, "2a")["verdict"].item()


def test_pococks_threshold_holds_the_error_that_alpha_over_two_at_each_look_exceeds():
    looks = (11, 22)
    c = power.pocock_threshold(looks, 0.05)
    assert 0.01 < c < 0.025
    assert power.false_rate(looks, c, 1, 40_000) <= 0.025 + 0.002  # within simulation noise
    assert power.false_rate(looks, 0.025, 1, 40_000) > 0.03        # two looks at alpha/2 each: too many


def test_power_grows_with_seeds_and_falls_with_spread():
    small, large = power.power(_rows(50.0), (10,), 0.025, 0.05), power.power(_rows(50.0), (20,), 0.025, 0.05)
    assert large[0] >= small[0] and power.power(_rows(200.0), (20,), 0.025, 0.05)[0] < large[0]
    need = power.seeds_for(_rows(100.0), 0.8, 0.05, 40)
    (n,) = need.values()
    assert power.power(_rows(100.0), (n,), 0.025, 0.05)[0] >= 0.8 > power.power(_rows(100.0), (n - 1,), 0.025, 0.05)[0]


def test_the_paper_studys_declared_plan_is_what_the_power_command_gives():
    p = protocol.for_budget("paper")
    c = power.pocock_threshold(p.looks, p.alpha)
    assert p.threshold <= c < p.threshold + 0.0005  # declared rounded down from the simulated value
