"""Loaded by pytest before any test module: nsbench first, so its kernel policy (nsbench/core/kernels.py)
is set before numpy and torch load, and runs made inside the test process are pinned as a user's are."""

import nsbench  # noqa: F401
