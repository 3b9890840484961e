"""`python -m nsbench.bench`: its parts named on the command line."""

import subprocess
import sys


def test_a_bad_part_is_one_line_naming_it():
    proc = subprocess.run([sys.executable, "-m", "nsbench.bench", "--parts", "speed"], capture_output=True, text=True)
    assert proc.returncode == 2 and "'speed'" in proc.stderr and "generation, kernels, evaluation, novelty" in proc.stderr
