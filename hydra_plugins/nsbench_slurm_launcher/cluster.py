"""What the SLURM cluster this machine submits to has, from `sinfo`: the nodes of a partition
(CPUs and memory each), so that a sweep is refused resources no node has before it is submitted,
and its ETA counts the jobs the partition runs at a time. None wherever no SLURM answers."""

from __future__ import annotations

import subprocess


def nodes(partition: str | None = None) -> list[tuple[int, int]] | None:
    """(CPUs, memory in MB) of each node of `partition` (None: the default partition, sinfo's `*`)."""
    try:
        out = subprocess.run(["sinfo", "-h", "-N", "-o", "%P %c %m"], capture_output=True, text=True,
                             timeout=30, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    found = []
    for line in out.splitlines():
        name, cpus, mem = line.split()
        if (name.rstrip("*") == partition) if partition else name.endswith("*"):
            found.append((int(cpus.rstrip("+")), int(mem.rstrip("+"))))
    return found or None


def misfit(cpus_per_task: int, mem_gb: float | None, partition: str | None) -> str | None:
    """Why a task of these resources can run on no node of the partition (one line), or None."""
    found = nodes(partition)
    if found is None:
        return None  # no SLURM answers here: sbatch will say what it says
    where = f"partition {partition}" if partition else "the default partition"
    most_cpus, most_mem = max(c for c, _ in found), max(m for _, m in found)
    if cpus_per_task > most_cpus:
        return (f"hydra.launcher.cpus_per_task={cpus_per_task}: no node of {where} has that many CPUs "
                f"(allowed: 1 to {most_cpus}); the job would wait PENDING for ever")
    if mem_gb is not None and not any(c >= cpus_per_task and m >= mem_gb * 1024 for c, m in found):
        fit = max(m for c, m in found if c >= cpus_per_task) // 1024
        return (f"hydra.launcher.mem_gb={mem_gb}: no node of {where} with {cpus_per_task} CPUs has that much memory "
                f"(allowed: at most {fit}); the job would wait PENDING for ever")
    return None


def tasks_at_a_time(cpus_per_task: int, partition: str | None) -> int | None:
    """How many tasks of `cpus_per_task` CPUs the partition's nodes hold at once, or None."""
    found = nodes(partition)
    return None if found is None else sum(c // max(1, cpus_per_task) for c, _ in found)
