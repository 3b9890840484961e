"""The peer: EvoTorch's GymNE + PGPE on the same task, network and population (the bench extra)."""

from __future__ import annotations

from nsbench.bench.timing import median_time


def evotorch(gym_id, kwargs, population, workers, t_nsbench):
    """EvoTorch's GymNE + PGPE on the same task, network and population: in one process, and
    with `workers` Ray actors (its own way to use the cores). Medians of 2 generations after one
    warm-up generation (which starts the actors)."""
    try:
        import evotorch  # noqa: F401
    except ImportError:
        return {"evotorch": "not installed (pip install -e '.[bench]')"}
    import logging

    from evotorch.algorithms import PGPE
    from evotorch.neuroevolution import GymNE

    logging.getLogger("evotorch").setLevel(logging.WARNING)
    row = {}
    for actors in (0, workers) if workers > 1 else (0,):
        if actors:
            import ray

            if not ray.is_initialized():  # quietly: its banner and actor logs would break up the table
                ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
        prob = GymNE(env=gym_id, env_config=dict(kwargs), network="Linear(obs_length, 64) >> Tanh() >> "
                     "Linear(64, 64) >> Tanh() >> Linear(64, act_length)", episode_length=1000, num_actors=actors)
        algo = PGPE(prob, popsize=population, center_learning_rate=0.01, stdev_learning_rate=0.0, stdev_init=0.1)
        algo.step()
        row[f"evotorch_{actors}_actors_s_per_gen"] = median_time(algo.step, 2)
        if actors:
            prob.kill_actors()
    best = min(row.values())
    return {**row, "evotorch_s_per_gen": best, "speedup_over_evotorch": best / t_nsbench}


def stop_ray():
    try:
        import ray
    except ImportError:
        return
    if ray.is_initialized():
        ray.shutdown()
