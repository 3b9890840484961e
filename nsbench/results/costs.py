"""What a sweep will cost, before and while it runs: each grid point's environment steps at most
(generations x (population + 1) x episode cap), and a time estimate that weighs what is left by
its steps and each task's measured speed, instead of a mean over the points done.

A task's speed is env steps per run-second of its complete runs: first those of this sweep
folder, then those of other sweeps under the same results root, then those of the published
results bundle (measured on another machine), each marked as such. The ETA divides the
remaining points' expected run-seconds by the run-seconds this launch has completed per wall
second, so it needs no knowledge of the launcher (one core, all cores, a fleet or SLURM nodes).
Runs are plain dicts, not a DataFrame: `--plan` and every sweep's start load no pandas.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass
from pathlib import Path

from nsbench.config.compose import GroupedComposer
from nsbench.results import integrity, run_folder

PUBLISHED = Path(__file__).resolve().parents[2] / "docs" / "results" / "quick.parquet"
PUBLISHED_COLUMNS = ["run_dir", "run.status", "run.env_steps", "run.wall_seconds", "wall_time", "cfg.env.name",
                     "cfg.generations", "cfg.es.population", "cfg.env.max_episode_steps"]


@dataclass
class Point:
    name: str
    task: str
    backend: str
    group: str          # the point without its seed: runs of one group cost alike
    steps_cap: int      # generations x (population + 1) x episode cap


def _group(name: str) -> str:
    return ",".join(t for t in name.split(",") if not t.startswith("seed="))


def point_costs(config, compose) -> list[Point]:
    """Every grid point of a sweep config with its most steps; `compose(overrides)` -> the plain
    config of one point (one composition per group: seeds do not change the cost)."""
    from nsbench.config.sweep_grid import grid_points, point_names

    out, by_group = [], {}
    for point, name in zip(grid_points(config), point_names(config)):
        group = _group(name)
        if group not in by_group:
            cfg = compose([o for o in point if not o.startswith("seed=")])
            cap = int(cfg["generations"]) * (int(cfg["es"]["population"]) + 1) * int(cfg["env"]["max_episode_steps"])
            by_group[group] = (cfg["env"]["name"], str(cfg.get("backend", "auto")), cap)
        task, backend, cap = by_group[group]
        out.append(Point(name, task, backend, group, cap))
    return out


def startup_of(info: dict) -> float | None:
    """A run's start-up over its pieces (each job's start to its first generation: run.json's
    pieces), None where none was measured (older runs, a fleet's)."""
    known = [p["startup_seconds"] for p in run_folder.pieces(info) if p.get("startup_seconds") is not None]
    return float(sum(known)) if known else None


def _complete_runs(folders) -> list[dict]:
    """Complete runs of other folders, with their task from their config."""
    rows = []
    for folder in folders:
        for d in run_folder.run_dirs(folder) if Path(folder).exists() else []:
            try:
                info = run_folder.read_run_json(d)
            except ValueError:
                continue
            if not info or info.get("status") != "complete" or not info.get("wall_seconds"):
                continue
            try:
                cfg = run_folder.read_config(d)
            except ValueError:
                continue
            try:
                cap = int(cfg["generations"]) * (int(cfg["es"]["population"]) + 1) * int(cfg["env"]["max_episode_steps"])
            except (KeyError, TypeError, ValueError):
                cap = None
            rows.append({"run_dir": str(d), "name": Path(d).name, "task": (cfg.get("env") or {}).get("name"),
                         "env_steps": info["env_steps"], "wall_seconds": info["wall_seconds"],
                         "fill": info["env_steps"] / cap if cap else None, "startup": startup_of(info)})
    return rows


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _published_runs(bundle_path: Path = PUBLISHED) -> list[dict]:
    """The published bundle's complete runs of known wall seconds: task, env steps, seconds, fill."""
    if not bundle_path.exists():
        return []
    from nsbench.results import bundle

    # the few columns a speed needs, not every run's rows re-checked (bundle.tidy): every sweep's plan
    # line reads this, and the whole bundle took ~10 s; an estimate, never a reported number
    columns = bundle.read_columns(bundle_path, PUBLISHED_COLUMNS)
    runs = {}
    for i, run_dir in enumerate(columns["run_dir"]):
        if columns["run.status"][i] != "complete":
            continue
        run = runs.setdefault(run_dir, {c: columns[c][i] for c in PUBLISHED_COLUMNS} | {"unknown": False})
        run["unknown"] |= _missing(columns["wall_time"][i])
    out = []
    for run_dir in sorted(runs):
        run = runs[run_dir]
        # unknown for runs resumed before wall_time was checkpointed: their steps without their seconds
        if _missing(run["run.wall_seconds"]) or run["unknown"]:
            continue
        cap = run["cfg.generations"] * (run["cfg.es.population"] + 1) * run["cfg.env.max_episode_steps"]
        out.append({"task": run["cfg.env.name"], "env_steps": run["run.env_steps"],
                    "wall_seconds": run["run.wall_seconds"], "fill": run["run.env_steps"] / cap})
    return out


def _by_task(runs: list[dict]) -> dict[str, list[dict]]:
    """Runs by task, in the tasks' order (runs of no known task left out)."""
    out = {}
    for r in (r for r in runs if r["task"] is not None):
        out.setdefault(r["task"], []).append(r)
    return dict(sorted(out.items()))


def _rate(runs: list[dict]) -> float:
    return float(sum(r["env_steps"] for r in runs) / sum(r["wall_seconds"] for r in runs))


def _known(runs: list[dict], key: str) -> list[float]:
    return [float(r[key]) for r in runs if not _missing(r.get(key))]


class Speeds:
    """Per task: env steps per run-second, where that figure comes from, what share of its step
    cap a run of the task (or of one group) really takes (episodes end early), and a run's
    start-up (imports, Hydra, building the run: seconds before its first generation)."""

    def __init__(self, here: list[dict], before: dict, points: list[Point]):
        """here: this sweep's complete runs (dicts of name, task, env_steps, wall_seconds and
        startup where measured); before: a task's {rate, source} measured elsewhere (other
        sweeps, the published bundle)."""
        caps = {p.name: p.steps_cap for p in points}
        self.rate = {t: v["rate"] for t, v in before.items()}
        self.source = {t: v["source"] for t, v in before.items()}
        self.fill_before = {t: v.get("fill", 1.0) for t, v in before.items()}
        self.startup = {t: v["startup"] for t, v in before.items() if v.get("startup") is not None}
        for task, runs in _by_task(here).items():
            if up := _known(runs, "startup"):
                self.startup[task] = float(statistics.median(up))
            self.rate[task] = _rate(runs)
            self.source[task] = f"this sweep ({len(runs)} runs)"
        self.group_rate = {}  # a group's own speed where one of its runs is done (an AE run's steps cost more)
        self.fill, self.group_fill = {}, {}
        for r in here:
            steps, secs = self.group_rate.get(_group(r["name"]), (0.0, 0.0))
            self.group_rate[_group(r["name"])] = (steps + r["env_steps"], secs + r["wall_seconds"])
            cap = caps.get(r["name"])
            if cap:
                self.group_fill.setdefault(_group(r["name"]), []).append(r["env_steps"] / cap)
                self.fill.setdefault(r["task"], []).append(r["env_steps"] / cap)

    def expected_steps(self, p: Point) -> float:
        """A point's steps: its cap times the share its group's (or task's) complete runs took."""
        share = self.group_fill.get(p.group) or self.fill.get(p.task)
        return p.steps_cap * (statistics.median(share) if share else self.fill_before.get(p.task, 1.0))

    def seconds(self, p: Point) -> float | None:
        steps, secs = self.group_rate.get(p.group, (0.0, 0.0))
        rate = steps / secs if secs > 0 else self.rate.get(p.task)
        return None if not rate else self.expected_steps(p) / rate + self.startup.get(p.task, 0.0)


def rates_before(sweep_dir: Path) -> dict:
    """Per task, {rate, fill, source} from the complete runs of other sweeps under the same
    results/sweeps folder (where the sweep lies in that layout), else from the published bundle
    (measured on the machine that made it)."""
    sweep_dir = Path(sweep_dir).absolute()
    root = sweep_dir.parent.parent  # results/sweeps/<sweep>/<budget> -> results/sweeps
    # only within nsbench's own layout (results/sweeps/..., the tuned evaluations' sweeps/tuned/<budget>/
    # <env>/<method> too): a hydra.sweep.dir of one's own (/tmp/x, a test's folder) has no known
    # neighbours, and its grandparent searched to the bottom was the file system's root
    inside = any(p.name == "sweeps" for p in (root, *root.parents))
    others = [p for p in root.glob("*/*") if p.is_dir() and p.resolve() != sweep_dir.resolve()] \
        if inside and root.exists() else []
    out = {}
    for label, runs in (("published bundle, another machine", _published_runs()),
                        ("other sweeps here", _complete_runs(others))):
        for task, g in _by_task(runs).items():
            fill, up = _known(g, "fill"), _known(g, "startup")
            out[task] = {"rate": _rate(g), "fill": float(statistics.median(fill)) if fill else 1.0,
                         "source": f"{label} ({len(g)} runs)",
                         **({"startup": float(statistics.median(up))} if up else {})}
    return out


def this_sweep(sweep_dir: Path, points: list[Point], running=lambda d: False) -> tuple[list[dict], dict]:
    """This sweep's complete runs (from run.json alone) and every point's state: complete, running
    (`running(folder)`: the launch layer hands in the run lock's test) or left."""
    rows, state = [], {}
    for p in points:
        d = Path(sweep_dir) / p.name
        try:
            info = run_folder.read_run_json(d)
        except ValueError:
            info = None
        if (info or {}).get("status") == "complete" and not integrity.damage(d):
            state[p.name] = "complete"
            if info.get("wall_seconds"):
                rows.append({"name": p.name, "task": p.task, "env_steps": info["env_steps"],
                             "wall_seconds": info["wall_seconds"], "finished": info.get("finished"),
                             "startup": startup_of(info)})
        else:
            state[p.name] = "running" if running(d) else "left"
    return rows, state


def duration(seconds: float | None) -> str:
    if seconds is None:
        return "unknown"
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def eta_seconds(points: list[Point], sp: Speeds, state: dict, parallel: float) -> float | None:
    """Remaining wall time: the points not complete, each by its expected steps and its task's
    speed (where a task has none yet, the median speed of those measured), over the jobs running
    at a time, and never less than the longest point left (256 slots do not make a 39-minute run
    take 6)."""
    fallback = statistics.median(sp.rate.values()) if sp.rate else None
    left = longest = 0.0
    for p in points:
        if state.get(p.name) == "complete":
            continue
        s = sp.seconds(p)
        if s is None:
            if fallback is None:
                return None
            s = sp.expected_steps(p) / fallback
        left += s
        longest = max(longest, s)
    return max(left / max(parallel, 1.0), longest)


def compose_sweep(overrides, config_dir: str | None = None):
    """A sweep's composed config (Hydra's node included) and its grid points with their step caps;
    config_dir: a folder of the user's own searched beside conf/ (the command line's --config-dir)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from omegaconf import open_dict

    from nsbench.config.store import CONF_DIR
    from nsbench.config.validate import check_seeds

    # compose() takes one value per key: a command line's sweeps (env=a,b seed=range(5)) are put back
    # among the overrides the grid reads (sweep_grid.grid_points), after the one-value ones are composed
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    # Hydra's --config-dir is a search path entry: given with every composition, each point's too
    searched = [f"hydra.searchpath=[file://{Path(config_dir).resolve()}]"] if config_dir else []
    single = searched + [o.input_line for o in parsed if not o.is_sweep_override()]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        config = compose(config_name="config", overrides=single, return_hydra_config=True)
        with open_dict(config):
            config.hydra.overrides.task = [o.input_line for o in parsed if not o.get_key_element().startswith("hydra.")]
        HydraConfig.instance().set_config(config)  # ${hydra:...} in a launcher's keys (slurm: workers) resolves
        check_seeds(config)  # point_costs composes a group once, without its seed
        composer = GroupedComposer()
        return config, point_costs(config, lambda point: _validated(composer, searched + list(point)))


def _validated(compose, overrides) -> dict:
    """A point's plain config, refused as its run would refuse it (config/validate.py): a plan of a
    command that cannot launch must not say it would."""
    from nsbench.config.validate import validate

    cfg = compose(overrides)
    validate(cfg)
    return cfg


def run_seconds(overrides) -> dict:
    """Per task: the run-seconds a sweep's points not yet complete will take (as plan_table counts
    them, one run at a time), and how many points that is; for a study's cost (analysis/power.py)."""
    config, points = compose_sweep(overrides)
    sweep_dir = Path(config.hydra.sweep.dir)
    here, state = this_sweep(sweep_dir, points)
    sp = Speeds(here, rates_before(sweep_dir), points)
    out = {}
    for p in points:
        if state[p.name] != "complete":
            runs, secs = out.get(p.task, (0, 0.0))
            out[p.task] = (runs + 1, secs + (sp.seconds(p) or float("nan")))
    return out
