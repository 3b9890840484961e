"""`make bench-gpu`'s projections: from measured seconds per generation, never a guess."""

import pytest


def test_mjx_projection_adds_up_the_paper_sweeps_from_seconds_per_generation():
    """make bench-gpu's projection: seconds per 1000-step generation against worlds, interpolated
    (and extended past the largest fleet measured), times each sweep's fleets and generations."""
    from nsbench.bench import mjx

    per_world = 1e-3  # a machine whose generation costs 1 ms per world, at any size
    rows = [{"task": t, "worlds": k * 51, "horizon": 500, "s_per_gen": per_world * k * 51 / 2}
            for t in ("hopper", "half_cheetah") for k in (1, 10)]
    proj = mjx.project(rows, share=0.5)
    fig5 = (3 * 3000 * 20 * 51 + 3000 * 60 * 51) * per_world / 0.5 / 3600  # 60 runs: past the measured 10
    figs12 = (1000 + 2000 + 2000 + 3000 + 2000) * 25 * 51 * per_world / 0.5 / 3600  # Walker2d too
    assert proj["fig5_paper_h"] == pytest.approx(fig5)
    assert proj["figs1_2_paper_h"] == pytest.approx(figs12)


def test_mjx_projection_without_a_task_measured_is_none_not_a_guess():
    from nsbench.bench import mjx

    rows = [{"task": "half_cheetah", "worlds": 51, "horizon": 100, "s_per_gen": 1.0}]
    proj = mjx.project(rows, share=0.0)
    assert proj["fig5_paper_h"] is None and proj["figs1_2_paper_h"] is None  # Hopper was not measured


def test_the_fig5_target_is_its_steps_over_two_hours():
    """120 Hopper runs x 3000 generations x 51 episodes x 1000 steps = 1.836e10 in 7200 s."""
    from nsbench.bench import mjx

    assert mjx.fig5_target() == pytest.approx(1.836e10 / 7200) == pytest.approx(2.55e6)
    assert mjx.fig5_target(hours=4) == pytest.approx(1.275e6)
