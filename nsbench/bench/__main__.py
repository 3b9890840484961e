"""`python -m nsbench.bench [--parts ...]`: run the bench's parts, print their tables, and write
each part's rows to <out>/<part>.json (with the date, the machine and the arguments)."""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import time
from pathlib import Path

import nsbench.bench as bench
from nsbench.bench.evaluation import bench_evaluation
from nsbench.bench.fleet import bench_fleet
from nsbench.bench.generation import bench_generation
from nsbench.bench.novelty import bench_novelty, bench_novelty_fleet, bench_seq_fleet
from nsbench.bench.peers import evotorch, stop_ray

TASKS = {"half_cheetah": ("HalfCheetah-v5", {}), "hopper": ("Hopper-v5", {"terminate_when_unhealthy": False})}
PARTS = ("generation", "kernels", "evaluation", "novelty", "fleet", "trackers", "startup", "mjx")
DEFAULT_PARTS = ("generation", "kernels", "evaluation", "novelty", "fleet", "trackers", "startup")  # mjx: make bench-gpu (the gpu extra)


def write_json(out: Path, part: str, rows, args) -> Path:
    """<out>/<part>.json: the rows with how and where they were measured."""
    out.mkdir(parents=True, exist_ok=True)
    doc = {"part": part, "measured": time.strftime("%Y-%m-%dT%H:%M:%S"), "host": platform.node(),
           "cpus": os.cpu_count(), "arguments": vars(args), "rows": rows}
    path = out / f"{part}.json"
    path.write_text(json.dumps(doc, indent=1))
    return path


def print_generation(g):
    print(f"# whole generation (with its logging), HalfCheetah NSR-AE at the paper's settings: "
          f"{g['generation_s']:.2f}s, evaluation {g['evaluation_s']:.2f}s, everything else "
          f"{100 * g['non_evaluation_share']:.1f}% (medians)")
    print("# resident memory of the run (process + workers) after generation "
          + ", ".join(f"{k.removeprefix('rss_mib_gen')}: {v:.0f} MiB" for k, v in g.items() if k.startswith("rss_")))
    print(json.dumps(g))


def run_startup(args) -> list[dict]:
    from nsbench.bench.startup import bench_startup

    rows = bench_startup()
    print("\n# start-up: python -m nsbench from the process's start to its first generation's start (run.json's "
          "pieces; the trainer, recorder and trackers built), medians of 3 launches (targets: a run 2 s, --help 1 s)")
    for r in rows:
        print(f"{r['case']:<32} start-up {r['startup_s']:.2f}s of {r['process_s']:.2f}s in all "
              f"({100 * r['startup_share']:.0f}%)")
        print(json.dumps(r))
    return rows


def run_kernels(args) -> list[dict]:
    from nsbench.bench.kernels import bench_kernels

    rows = bench_kernels(workers=args.workers)
    r0 = rows[0]
    print(f"\n# kernels=pinned vs kernels=native: whole HalfCheetah generations at the paper's settings, "
          f"{r0['rounds']} runs of {r0['generations']} generations per policy, alternated, medians (target: pinned "
          "at most 5% slower)")
    for r in rows:
        print(f"{r['method']:<8} pinned {r['pinned_s']:.3f}s, native {r['native_s']:.3f}s: "
              f"pinned/native {r['pinned_over_native']:.3f}")
    native, pinned = r0["native_kernels"], r0["pinned_kernels"]
    given_up = [f"{k} {native.get(k)} -> {pinned.get(k)}" for k in ("blas", "numpy_simd", "torch_cpu", "mkl_cbwr")
                if native.get(k) != pinned.get(k)]
    print(f"# what pinning changes on this CPU ({native.get('cpu')}): {'; '.join(given_up) or 'nothing'}"
          + ("" if "AVX512" in str(native) else " (no AVX-512 here: what it would give up is not measured)"))
    for r in rows:
        print(json.dumps(r))
    return rows


def run_evaluation(args) -> list[dict]:
    print(f"\n# evaluation: n=50, 1000-step episodes, {os.cpu_count()} cores, workers={args.workers}, "
          f"median of {args.repeats}")
    print(f"{'task':<14}{'naive (a)':>11}{'floor (b)':>11}{'nsbench (c)':>13}{'(c)/(b)':>9}{'(a)/(c)':>9}")
    names, rows = args.tasks.split(","), []
    for name in names:
        row = bench_evaluation(name, *TASKS[name], workers=args.workers, repeats=args.repeats)
        print(f"{name:<14}{row['naive_s_per_gen']:>10.2f}s{row['floor_s_per_gen']:>10.2f}s"
              f"{row['nsbench_s_per_gen']:>12.2f}s{row['nsbench_over_floor']:>9.2f}{row['naive_over_nsbench']:>9.2f}")
        rows.append(row)
    # the peer last: its Ray processes would otherwise share the cores with the timings above
    for name, row in zip(names, rows):
        row.update(evotorch(*TASKS[name], 50, args.workers, row["nsbench_s_per_gen"]))
        if "speedup_over_evotorch" in row:
            runs = ", ".join(f"{k.split('_')[1]} Ray actors {v:.2f}s" for k, v in row.items()
                             if k.startswith("evotorch_") and k.endswith("_actors_s_per_gen"))
            print(f"{name:<14}EvoTorch GymNE+PGPE ({runs}): nsbench {row['speedup_over_evotorch']:.2f}x "
                  "faster than its best")
    stop_ray()
    for row in rows:
        print(json.dumps(row))
    return rows


def run_novelty(args) -> list[dict]:
    sizes = tuple(int(s) for s in args.novelty_sizes.split(","))
    print("\n# novelty cost: BC dim 100, 50 queries (ms, median)")
    print(f"{'archive/buffer':>15}{'kNN score':>12}{'AE score':>11}{'AE update':>11}{'seq AE score':>14}"
          f"{'seq AE update':>15}")
    rows = bench_novelty(sizes)
    for r in rows:
        print(f"{r['archive_size']:>15,}{r['knn_score_ms']:>12.2f}{r['ae_score_ms']:>11.2f}{r['ae_update_ms']:>11.2f}"
              f"{r['seq_ae_score_ms']:>14.2f}{r['seq_ae_update_ms']:>15.2f}")
        print(json.dumps(r))
    return rows


def run_novelty_fleet(args) -> list[dict]:
    r = bench_novelty_fleet(runs=args.novelty_fleet)
    print(f"\n# a fleet's AE novelty per generation: {r['runs']} runs, BC dim 100, buffer 1000, 50 queries, AE (100,) "
          "with 5 Adam steps; one run at a time vs stacked (novelty/together.py), alternated, medians")
    print(f"one at a time {1e3 * r['alone_s']:.0f} ms, together {1e3 * r['together_s']:.0f} ms: "
          f"together/alone {r['together_over_alone']:.2f}")
    print(json.dumps(r))
    seq = bench_seq_fleet(runs=min(args.novelty_fleet, 10))  # 10: ~0.7 s per run's update on 2 cores
    print(f"\n# would stacking pay for the sequence AE? {seq['runs']} runs' update (5 Adam steps, batch 100, "
          f"{seq['points']} points) one at a time vs one model on all their rows at once (a stacked update's arithmetic)")
    print(f"one at a time {1e3 * seq['alone_s']:.0f} ms, one batch {1e3 * seq['one_batch_s']:.0f} ms: "
          f"one batch/alone {seq['one_batch_over_alone']:.2f} (near 1: stacking saves nothing, the fleet runs each alone)")
    print(json.dumps(seq))
    return [r, seq]


def run_fleet_part(args) -> list[dict]:
    row = bench_fleet(workers=args.workers)
    print(f"\n# launcher=fleet vs launcher=basic, backend=mujoco: {row['runs']} HalfCheetah runs x "
          f"{row['generations']} generations, workers={row['workers']}, median of 3 alternated")
    print(f"basic {row['basic_s']:.1f}s, fleet {row['fleet_s']:.1f}s: fleet/basic {row['fleet_over_basic']:.3f} "
          "(target <= 1.05)")
    print(json.dumps(row))
    return [row]


def run_trackers(args) -> list[dict]:
    from nsbench.bench.trackers import bench_trackers

    r = bench_trackers(workers=args.workers)
    print(f"\n# tracker cost per generation beside a HalfCheetah NSR-AE generation at the paper's settings "
          f"({r['generation_s']:.2f}s, median): logging one metrics row, medians (target <= 2% for all three)")
    for name in ("tensorboard", "mlflow", "wandb"):
        print(f"{name:<12} {1e3 * r[f'{name}_log_s']:7.2f} ms = {100 * r[f'{name}_share']:.2f}% of a generation "
              f"(start, once per run: {r[f'{name}_start_s']:.1f}s)")
    print(f"all three   {100 * r['all_share']:.2f}%")
    print(json.dumps(r))
    return [r]


def run_mjx(args) -> list[dict]:
    from nsbench.bench import mjx
    from nsbench.envs.vec_mjx import device_info

    info = device_info()
    on_cpu = info["jax_backend"] == "cpu"
    fleets = [int(k) for k in args.fleets.split(",")] if args.fleets else ([1, 2] if on_cpu else list(mjx.GPU_FLEETS))
    horizon = args.horizon or (100 if on_cpu else 1000)
    print(f"\n# backend=mjx on {info['device']} (JAX {info['jax']}, {info['jax_backend']}): n={mjx.POPULATION}, "
          f"{horizon}-step episodes, k runs = k x {mjx.POPULATION + 1} worlds, median of {args.repeats}"
          + ("; JAX on the CPU: sizes for a 2-core machine, nothing here measures a GPU" if on_cpu else ""))
    print(f"{'task':<14}{'runs':>6}{'worlds':>8}{'s/gen':>9}{'member steps/s':>16}{'compile':>9}{'peak dev MiB':>14}")
    rows, lines = [], Path(args.out) / "mjx.jsonl"  # each row the moment it is measured (a bench cut off keeps them)
    lines.parent.mkdir(parents=True, exist_ok=True)
    lines.write_text("")

    def keep(row):
        with open(lines, "a") as f:
            f.write(json.dumps(row, default=str) + "\n")

    for name in args.tasks.split(","):
        for k in fleets:
            r = mjx.bench_worlds(name, *TASKS[name], [k], horizon, args.repeats)[0]
            r.update(info)
            keep(r)
            peak = "-" if r["peak_device_mib"] is None else f"{r['peak_device_mib']:.0f}"
            print(f"{name:<14}{r['runs']:>6}{r['worlds']:>8}{r['s_per_gen']:>8.2f}s{r['member_steps_per_s']:>16,.0f}"
                  f"{r['compile_s']:>8.0f}s{peak:>14}")
            rows.append(r)
    share = mjx.fleet_share("hopper", fleets[-1], horizon, fixed_length=True)  # on a GPU: Fig 5's 60-run fleet
    keep({"fleet_share": share})
    print(f"# a real fleet of {share['runs']} Hopper NSR-AE runs: {share['fleet_generation_s']:.2f}s per generation, "
          f"{100 * share['outside_physics_share']:.1f}% outside the physics (ES, novelty, AE, logging; target <= 20%)")
    proj = mjx.project(rows, share["outside_physics_share"])
    hours = {k: "n/a (needs --tasks with hopper and half_cheetah)" if v is None else f"{v:.1f} h"
             for k, v in proj.items()}
    print(f"# projected at the paper's budget on this device: make fig5 {hours['fig5_paper_h']}, Figs 1-2 "
          f"{hours['figs1_2_paper_h']} (1000-step episodes throughout: an upper bound; the pendulums and "
          "Walker2d at Hopper's cost, for Walker2d an estimate)")
    target = mjx.fig5_target()
    measured = share["runs"] * (mjx.POPULATION + 1) * horizon / share["fleet_generation_s"]
    print(f"# target: make fig5 BUDGET=paper in <= 2 h needs >= {target / 1e6:.2f}M member control-steps/s end to "
          f"end; this device's {share['runs']}-run fleet: {measured / 1e6:.4f}M/s")
    summary = {"fleet_share": share, "projection_h": proj, "fig5_target_steps_per_s": target,
               "fleet_member_steps_per_s": measured, **info}
    for r in rows + [summary]:
        print(json.dumps(r))
    return rows + [summary]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m nsbench.bench", description=bench.__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7, help="floor/nsbench pairs per task (the naive loop: half)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--tasks", default="half_cheetah,hopper")
    ap.add_argument("--parts", default=",".join(DEFAULT_PARTS), help=f"comma-separated subset of: {', '.join(PARTS)}")
    ap.add_argument("--fleets", help="mjx: runs per fleet, e.g. 1,20,60 (default: one run and Fig 5's fleets; "
                    "1,2 on JAX's CPU backend)")
    ap.add_argument("--horizon", type=int, help="mjx: episode steps (default 1000; 100 on JAX's CPU backend)")
    ap.add_argument("--novelty-sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--novelty-fleet", type=int, default=100, help="runs in the fleet novelty part")
    ap.add_argument("--profile", metavar="PATH", help="write a pyinstrument profile of the whole-generation run")
    ap.add_argument("--out", default="results/bench", help="folder for <part>.json (default: results/bench)")
    args = ap.parse_args(argv)
    parts = args.parts.split(",")
    bad = [p for p in parts if p not in PARTS] + [t for t in args.tasks.split(",") if t not in TASKS]
    if bad:
        ap.error(f"{bad[0]!r}: --parts allows {', '.join(PARTS)}; --tasks allows {', '.join(TASKS)}")
    out = Path(args.out)
    if "generation" in parts:  # first, so the run's memory is not the other parts' leftovers
        g = bench_generation(workers=args.workers, profile=args.profile)
        print_generation(g)
        write_json(out, "generation", [g], args)
    if "startup" in parts:
        write_json(out, "startup", run_startup(args), args)
    if "kernels" in parts:
        write_json(out, "kernels", run_kernels(args), args)
    if "evaluation" in parts:
        write_json(out, "evaluation", run_evaluation(args), args)
    if "novelty" in parts:
        print(f"# written to {write_json(out, 'novelty', run_novelty(args), args)}")
        print(f"# written to {write_json(out, 'novelty_fleet', run_novelty_fleet(args), args)}")
    if "fleet" in parts:
        write_json(out, "fleet", run_fleet_part(args), args)
    if "trackers" in parts:
        write_json(out, "trackers", run_trackers(args), args)
    if "mjx" in parts:
        print(f"# written to {write_json(out, 'mjx', run_mjx(args), args)}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\n# peak RSS of the bench process: {rss:.0f} MiB")


if __name__ == "__main__":
    main()
