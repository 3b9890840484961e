import pytest

from nsbench.pressure import RewardPressure


def test_adaptive_rule_step_by_step():
    p = RewardPressure(initial=1.0, adapt=True, delta=0.25, patience=3)
    assert p.w == 1.0
    assert p.update(10.0) == 1.0          # new best: w capped at 1
    assert p.update(5.0) == 1.0 and p.stagnation == 1
    assert p.update(5.0) == 1.0 and p.stagnation == 2
    assert p.update(5.0) == 0.75 and p.stagnation == 0   # 3 stagnant generations: lowered
    for _ in range(3):
        p.update(1.0)
    assert p.w == 0.5
    assert p.update(11.0) == 0.75 and p.stagnation == 0  # new best raises w
    for _ in range(9):
        p.update(0.0)
    assert p.w == 0.0
    for _ in range(3):
        p.update(0.0)
    assert p.w == 0.0                                    # floored at 0


@pytest.mark.parametrize("initial", [0.0, 1.0])
def test_fixed_pressure_never_moves(initial):
    p = RewardPressure(initial=initial, adapt=False, patience=2)
    for r in [1, 0, 0, 0, 5, 0, 0]:
        p.update(r)
    assert p.w == initial
