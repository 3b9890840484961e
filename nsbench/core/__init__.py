"""Layer 1: what every other layer shares (rollout records, the metrics columns, final performance,
seeds, the floating-point kernels, atomic writes). numpy and the standard library only."""
