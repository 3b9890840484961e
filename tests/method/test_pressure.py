import pytest

from nsbench.method.pressure import RewardPressure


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


def test_a_tie_with_the_best_is_stagnation_and_the_defaults_are_the_papers():
    p = RewardPressure(adapt=True)
    assert (p.initial, p.delta, p.patience, p.w, p.best, p.stagnation) == (1.0, 0.05, 50, 1.0, float("-inf"), 0)
    p.update(10.0)
    p.update(10.0)
    assert (p.best, p.stagnation) == (10.0, 1)  # only a strictly better return counts as progress


def test_the_state_resumes_the_rule_exactly():
    p = RewardPressure(initial=1.0, adapt=True, delta=0.25, patience=2)
    for r in [3.0, 1.0, 1.0, 2.0]:
        p.update(r)
    state = p.state_dict()
    assert state == {"w": 0.75, "best": 3.0, "stagnation": 1}
    q = RewardPressure(initial=1.0, adapt=True, delta=0.25, patience=2)
    q.load_state_dict(state)
    assert (q.w, q.best, q.stagnation) == (0.75, 3.0, 1)
    assert [q.update(r) for r in (0.0, 0.0, 0.0, 4.0)] == [p.update(r) for r in (0.0, 0.0, 0.0, 4.0)] == \
        [0.5, 0.5, 0.25, 0.5]
