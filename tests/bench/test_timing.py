"""A run's memory, as the bench measures it, includes its worker processes."""

import subprocess
import sys
import time

from nsbench.bench.timing import tree_rss_mib


def test_run_memory_counts_the_worker_processes():
    before = tree_rss_mib()
    child = subprocess.Popen([sys.executable, "-c", "import time; x = bytearray(300 * 2**20); x[::4096] = b'1' * "
                              "len(x[::4096]); print('ready', flush=True); time.sleep(30)"], stdout=subprocess.PIPE,
                             text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(0.1)
        assert tree_rss_mib() - before > 250
    finally:
        child.kill()
        child.wait()
