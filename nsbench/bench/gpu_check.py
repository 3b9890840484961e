"""The steps of scripts/gpu_check.sh, each writing its result as one JSON line the moment it has
one (OUT/gpu_check.jsonl), so a step cut off by its time limit still leaves every earlier line:

  python -m nsbench.bench.gpu_check versions OUT   one world, one jitted MJX step: a mismatch fails here
  python -m nsbench.bench.gpu_check imports OUT    every module the later steps import, nothing run
  python -m nsbench.bench.gpu_check worlds OUT     Hopper and HalfCheetah at fleet sizes, 1000-step episodes
  python -m nsbench.bench.gpu_check fleet OUT      a real launcher=fleet backend=mjx fleet (Fig 5's 60 Hopper runs)

GPU_CHECK_TINY=1 picks sizes a 2-core CPU runs in seconds (the rehearsal in the test suite).
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import time
from pathlib import Path

TINY = os.environ.get("GPU_CHECK_TINY") == "1"
# 1020 worlds (a 20-run fleet: Fig 5's seq_length fleets) first, both tasks, then the smaller sizes:
# every size compiles anew, so a step cut off by its limit keeps the rows that matter most
WORLDS = (1,) if TINY else (1020, 1, 100, 10)
HORIZON = 20 if TINY else 1000
FLEET_RUNS, FLEET_GENERATIONS = (2, 2) if TINY else (60, 3)
# what steps b-d import (the parity tests, the bench, a fleet of backend=mjx runs)
STEP_MODULES = ("pytest", "hypothesis", "tests.envs.test_vec_mjx", "nsbench.bench.mjx", "nsbench.bench.__main__",
                "nsbench.run.fleet", "nsbench.envs.eval_mjx")
PACKAGES = ("jax", "jaxlib", "mujoco", "mujoco-mjx", "gymnasium", "hydra-core", "numpy", "torch")


def emit(out: Path, record: dict) -> None:
    """Append one JSON line and flush it to disk at once."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "gpu_check.jsonl", "a") as f:
        f.write(json.dumps(record, default=str) + "\n")
        f.flush()
        os.fsync(f.fileno())
    print(json.dumps(record, default=str), flush=True)


def versions(out: Path) -> None:
    """Versions, the device, and one world stepped once through a jitted MJX call."""
    from nsbench.run.provenance import versions as installed

    record = {"step": "versions", **installed(PACKAGES)}
    try:
        import jax
        import mujoco
        from mujoco import mjx

        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><joint type='slide'/><geom size='.1'/>"
                                               "</body></worldbody></mujoco>")
        t0 = time.perf_counter()
        m = mjx.put_model(model)
        d = jax.jit(mjx.step)(m, mjx.make_data(m))
        jax.block_until_ready(d.qpos)
        record.update(ok=True, device=str(jax.devices()[0]), backend=jax.default_backend(),
                      one_step_s=time.perf_counter() - t0)
    except Exception as exc:  # noqa: BLE001 -- a version mismatch of any kind: named in one line
        record.update(ok=False, error=f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
    emit(out, record)
    if not record["ok"]:
        print(f"gpu_check: versions: {record['error']} (jax {record['jax']}, mujoco {record['mujoco']}, "
              f"mujoco-mjx {record['mujoco-mjx']})", file=sys.stderr)
        sys.exit(3)


def imports(out: Path) -> None:
    """Every module the later steps import, and a backend=mjx NSR-AE run's evaluator and trainer
    built (which import the rest), before minutes go to compiling: a package that neither the
    carried wheels nor the machine has fails here, in one line that names it."""
    record = {"step": "imports", "modules": list(STEP_MODULES)}
    os.environ["NSBENCH_REQUIRE_MJX"] = "1"  # the parity tests: a missing package is an ImportError, never a skip
    try:
        for name in STEP_MODULES:
            importlib.import_module(name)
        from nsbench.config import complete
        from nsbench.config.store import compose_config
        from nsbench.run import build

        cfg = complete(compose_config(["env=hopper", "method=nsr_ae", "budget=paper", "backend=mjx", "rerun=off",
                                       "quiet=true", "plot=false"]))
        evaluator = build.make_evaluator(cfg)
        build.make_trainer(cfg, evaluator)
        evaluator.close()
        record["ok"] = True
    except ImportError as exc:
        record.update(ok=False, missing=exc.name, error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 -- anything else that stops the build: named in one line
        record.update(ok=False, missing=None, error=f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
    emit(out, record)
    if not record["ok"]:
        why = " (neither scripts/gpu_wheels.txt nor the machine has it)" if record["missing"] else ""
        print(f"gpu_check: imports: {record['error']}{why}", file=sys.stderr)
        sys.exit(3)


def worlds(out: Path) -> None:
    """Member control-steps per second of one generation's episodes, compile apart, per size."""
    from nsbench.bench import mjx
    from nsbench.bench.__main__ import TASKS

    for w in WORLDS:
        for name in ("hopper", "half_cheetah"):
            row = mjx.bench_worlds(name, *TASKS[name], [w], HORIZON, repeats=1, worlds=True)[0]
            emit(out, {"step": "worlds", **row})


def fleet(out: Path) -> None:
    """End to end: a fleet of Hopper NSR-AE runs, fixed-length episodes; steps/s and the share of a
    generation outside the physics."""
    from nsbench.bench import mjx

    steps = FLEET_RUNS * (mjx.POPULATION + 1) * HORIZON

    class EachGeneration(list):  # run_fleet appends (runs, generation s, evaluator s) as each one ends
        def append(self, timing):
            super().append(timing)
            runs, seconds, evaluating = timing
            emit(out, {"step": "fleet_generation", "generation": len(self), "runs": runs, "generation_s": seconds,
                       "evaluator_s": evaluating, "outside_physics_share": (seconds - evaluating) / seconds,
                       "member_steps_per_s": steps / seconds, "includes_compile": len(self) == 1})

    share = mjx.fleet_share("hopper", FLEET_RUNS, HORIZON, generations=FLEET_GENERATIONS, fixed_length=True,
                            timings=EachGeneration())
    emit(out, {"step": "fleet", **share, "member_steps_per_s": steps / share["fleet_generation_s"]})


STEPS = {"versions": versions, "imports": imports, "worlds": worlds, "fleet": fleet}


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in STEPS:
        print(f"usage: python -m nsbench.bench.gpu_check {{{','.join(STEPS)}}} OUT_DIR", file=sys.stderr)
        sys.exit(2)
    STEPS[argv[0]](Path(argv[1]))


if __name__ == "__main__":
    main()
