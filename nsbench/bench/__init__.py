"""`make bench` (`python -m nsbench.bench`): evaluation speed against the naive loop and the
physics floor, novelty cost, the share of a generation spent outside evaluation, and peak memory. Ratios are measured side
by side in this one run; medians over repeats.

  (a) naive:  one gymnasium env per member (with its usual wrappers), a torch forward per
              member per step, members one after another in one process;
  (b) floor:  the very controls (c) applied, replayed open-loop through mujoco.rollout on all
              cores from the same initial states (no policy, no Python per step);
  (c) nsbench: the evaluator a run uses (fast MuJoCo backend, `workers` processes).
Episodes are 1000 steps for every member (Hopper with terminate_when_unhealthy=False), so
all three do the same number of member-steps on the same trajectories.

Parts, one module each: evaluation.py (a, b, c), generation.py (whole generations of a real
run), novelty.py (scoring cost per archive size), peers.py (EvoTorch). Each part's rows are
printed and written as JSON to results/bench/<part>.json (the claims report reads novelty.json).
"""
