"""Long runs keep flat memory (marked slow: `make test-slow`)."""

import resource

import pytest

from tests.helpers import smoke_config


@pytest.mark.slow
def test_rss_does_not_grow_over_many_generations(tmp_path):
    from nsbench.run.runner import run

    cfg = smoke_config(env="hopper", method="nsr_ae", generations=400, checkpoint_every=50, rerun="save")
    rss = []

    class Probe:
        def on_generation(self, record):
            if record.generation % 50 == 49:
                rss.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)

    run(cfg, tmp_path, extra_callbacks=[Probe()])
    # peak RSS after the archive and buffers are full (generation 100) may not grow by more than 5%
    assert rss[-1] <= rss[1] * 1.05, rss
