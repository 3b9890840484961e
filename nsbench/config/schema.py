"""The config schema: every key's default, allowed values, meaning, and whether it is part of a
run's identity, in one place. Hydra composes the tree (conf/, and the groups that store.py
registers from these dataclasses); validate.py walks it; config_hash() reads identity from it.

A section is a dataclass; each field is declared with `key(default, check, meaning)` (fields.py);
the novelty sections, one per kind, are in novelty.py. Groups
whose options are files in conf/ (env, method, budget) have no defaults here, only their keys.

Keys added after the first release carry `added=`: they may be absent from a config (older run
folders) and count in a run's identity only when set away from their default, so adding an
option never changes the identity of runs that do not use it. Every option that reproduces a
behaviour of the authors' code (rajcscw/novelty-guided-rl at 612a1c7) says so, and says
"defect" where that behaviour is one; none is a default.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

from nsbench.config.checks import (
    Anything,
    AutoOrInt,
    Bool,
    Choice,
    GymId,
    Int,
    Layers,
    Num,
    Optional,
    Subset,
    Table,
    Text,
)
from nsbench.config.fields import key
from nsbench.config.novelty import NOVELTY_KINDS  # the novelty sections, one per kind
from nsbench.config.sweep_grid import PAPER_SWEEPS
from nsbench.core.kernels import POLICIES as KERNEL_POLICIES
from nsbench.envs.backends import BACKENDS
from nsbench.envs.behaviors import BC_FUNCTIONS, TRACE_FUNCTIONS
from nsbench.method.es import UPDATES
from nsbench.method.optim import OPTIMIZERS
from nsbench.viz import RERUN_MODES

MISSING = "???"  # Hydra's marker: a group (budget, env) must set it


@dataclass
class Behavior:
    length: int = key(50, Int(2), "L: points sampled over the episode (at most env.max_episode_steps)")
    characteristic: str = key("paper", Choice(("paper", "authors")),
                              "paper: env.bc; authors: their BC (locomotion: squared offset of the centre of mass; "
                              "pendulums: x, y of body origins, so InvertedPendulum's is the cart's x)", added="0.2")
    sampling: str = key("horizon", Choice(("horizon", "episode")),
                        "horizon: L points over the full horizon, an early end holds its last point; episode: the "
                        "authors' stride ceil(T/L) over the episode as it ran, last step dropped, front-padded",
                        added="0.2")


@dataclass
class Policy:
    hidden: list = key([64, 64], Layers(), "hidden layers of the tanh MLP")
    stochastic: bool = key(False, Bool(), "Gaussian head with softplus std (the authors' runs)")
    centre_action: str = key("mean", Choice(("mean", "sample")),
                             "the centre's episode: mean action, or one sampled episode as the authors logged it "
                             "(needs policy.stochastic=true)", added="0.2")


@dataclass
class ES:
    population: int = key(50, Int(2), "n: perturbed members per generation (even when mirrored)")
    sigma: float = key(0.1, Num(0, lo_open=True), "perturbation scale")
    lr: float = key(0.01, Num(0, lo_open=True), "alpha: the optimiser's step size")
    mirrored: bool = key(True, Bool(), "antithetic pairs +eps/-eps")
    optimizer: str = key("sgd", Choice(tuple(OPTIMIZERS)), "sgd (the paper) or adam")
    weight_decay: float = key(0.0, Num(0), "L2 pull of theta towards 0, per generation")
    obs_norm: bool = key(False, Bool(), "normalise observations by running mean/std")
    update: str = key("full", Choice(UPDATES),
                      "full: all of theta (the paper); one_layer: one random layer perturbed and updated; authors: "
                      "one layer perturbed, every layer drawn so far stepped again with its last gradient (their "
                      "SGD never zeroes .grad: a defect)", added="0.2")
    ranks: str = key("average", Choice(("average", "authors")),
                     "ties share their average rank; authors: every tied value takes the rank of its last "
                     "occurrence, +eps members first (a dict overwrite in their code: a defect)", added="0.2")
    layerwise: bool = key(None, Optional(Bool()), "renamed: es.update=one_layer (true) or full (false)", added="0.2")
    centre_eval: str = key("with_population", Choice(("with_population", "after_update")),
                           "with_population: theta_g runs beside its members, its return logged for generation g; "
                           "after_update: theta_{g+1} runs after the update, its return is generation g's score, sets w "
                           "and enters the archive before the next generation is scored (the authors' order)",
                           added="0.4")


@dataclass
class Env:  # options: conf/env/*.yaml
    name: str = key(MISSING, Text(), "task name used in folders and figures")
    gym_id: str = key(MISSING, GymId(), "registered gymnasium id, e.g. Hopper-v5")
    max_episode_steps: int = key(MISSING, Int(1), "episode horizon (control steps)")
    bc: str = key(MISSING, Choice(tuple(sorted(BC_FUNCTIONS))), "behaviour characteristic (envs/behaviors.py)")
    trace: str = key(None, Optional(Choice(tuple(sorted(TRACE_FUNCTIONS)))), "display path for Rerun, or null")
    trace_args: dict = key({}, Table(), "arguments of the trace function")
    kwargs: dict = key({}, Table(), "gymnasium.make keyword arguments")
    paper_generations: int = key(None, Optional(Int(1)), "generations at budget=paper (the authors' runs); "
                                 "tasks the paper did not run may leave it out (budget=paper then needs generations=N)")
    early_stop_return: float = key(None, Optional(Num()), "end an episode once its return reaches this "
                                   "(the authors' InvertedPendulum: 5000)", added="0.2")


@dataclass
class Method:  # options: conf/method/*.yaml (and a user's --config-dir), each a novelty kind and a pressure rule
    name: str = key(MISSING, Text(), "the method's name (its yaml's method.name; figures and folders show it)")


@dataclass
class Pressure:  # groups pressure=reward | novelty | adaptive
    initial: float = key(1.0, Num(0, 1), "w at generation 0")
    adapt: bool = key(False, Bool(), "adapt w to the centre's progress (NSR methods)")
    delta: float = key(0.05, Num(0, 1), "delta_w: the change of w per adaptation")
    patience: int = key(50, Int(1), "k_max: stagnant generations before w is lowered")


PRESSURE_RULES = {"reward": Pressure(initial=1.0, adapt=False),      # ES: w = 1 fixed
                  "novelty": Pressure(initial=0.0, adapt=False),     # NS: w = 0 fixed
                  "adaptive": Pressure(initial=1.0, adapt=True)}     # NSR: from 1, adapted


@dataclass
class Rerun:  # groups rerun=off | save | spawn | connect | serve
    mode: str = key("off", Choice(RERUN_MODES), "off, save (recording.rrd), spawn, connect or serve")
    every: object = key("auto", AutoOrInt(1, "must be auto (about 100 logged generations per run) or an integer >= 1"),
                        "draw the paths and behaviours of every k-th generation (the scalars: every generation)")
    max_paths: int = key(30, Int(0), "at most this many population paths per logged generation")
    archive_points: int = key(100, Int(0), "at most this many archived behaviours drawn (the most recent)")
    address: str = key(None, Optional(Text()), "connect: address of a running viewer (default: the local one)")
    web_port: int = key(9090, Int(1, 65535), "serve: the web viewer's port")
    grpc_port: int = key(9876, Int(1, 65535), "the viewer's gRPC port")
    bind: str = key("127.0.0.1", Text(), "serve: the address the servers listen on")
    bodies: int = key(8, Int(0), "generations whose centre and best member are replayed in 3-D, spread over the "
                      "run, first and last included (0: none)", added="0.3")
    bodies_stride: int = key(2, Int(1), "control steps between the 3-D poses of a replayed episode", added="0.3")
    flush_seconds: float = key(60.0, Num(0, lo_open=True), "the longest a finished run waits for its recording to "
                               "reach the disk; past it (a full disk) the recording is marked incomplete in run.json "
                               "and the run's results are kept", added="0.9")


@dataclass
class TensorBoardTracker:  # tracker=[tensorboard]
    dir: str = key("tb", Text(), "the event files' folder, inside the run folder (tensorboard --logdir results)")


@dataclass
class MLflowTracker:  # tracker=[mlflow]
    tracking_uri: str = key(None, Optional(Text()), "where the runs go: any MLflow tracking URI (sqlite:///..., "
                            "http://host:5000); default: sqlite:///<results>/mlflow.db beside the sweeps")
    experiment: str = key(None, Optional(Text()), "the experiment; default: one per sweep (its folder, as the "
                          "recordings' application id), 'runs' for single runs")
    artifacts: bool = key(True, Bool(), "at the end, log the learning curve, metrics.csv and the recording (when saved)")


@dataclass
class WandBTracker:  # tracker=[wandb]
    mode: str = key("offline", Choice(("offline", "online", "disabled")),
                    "offline: no account, no network (wandb sync uploads it later); online needs wandb login")
    project: str = key("nsbench", Text(), "the W&B project")
    entity: str = key(None, Optional(Text()), "the W&B entity (team or user); default: your default entity")
    group: str = key(None, Optional(Text()), "the run group; default: the sweep (as MLflow's experiment)")


TRACKERS = {"tensorboard": TensorBoardTracker, "mlflow": MLflowTracker, "wandb": WandBTracker}


@dataclass
class Variant:  # options: conf/variant/*.yaml
    name: str = key("paper", Choice(("paper", "authors")),
                    "paper: the paper's text; authors: every behaviour of the authors' code at once")


@dataclass
class Evaluation:
    """The final centre on K fixed episodes after training (a confirmatory study's final performance,
    conf/protocol): one noisy episode per generation is a poor estimate of where a run ended."""
    episodes: int = key(0, Int(0), "K: episodes the final centre runs after the last generation, its actions "
                        "the mean (0: none)", added="0.8")
    seed: int = key(1_000_000, Int(0), "the evaluation episodes' seed: the same K starting states for every run, "
                    "whatever its seed or method (paired across arms)", added="0.8")


@dataclass
class Budget:  # options: conf/budget/*.yaml
    name: str = key(MISSING, Text(), "budget name (smoke, quick, paper): the sweeps' folder")
    sweep_seeds: str = key(MISSING, Anything(), "the seeds a sweep runs, e.g. 0,1,2")
    method_seeds: str = key("${budget.sweep_seeds}", Anything(), "the seeds the methods sweep (Figs 1-2, claims 1-2) "
                            "runs: more than the grid sweeps, where a per-method verdict needs >= 5 seeds",
                            identity=False, added="0.4")
    sweep_envs: str = key(MISSING, Anything(), "the tasks a sweep runs")
    extra_envs: str = key("", Anything(), "tasks the methods sweep adds to sweep_envs, ones the paper did not show "
                          "(quick, paper: walker2d; drawn and judged apart)", identity=False, added="0.5")
    sweeps: str = key(",".join(PAPER_SWEEPS), Subset(PAPER_SWEEPS),
                      "the paper's sweeps this budget defines (long: methods only): `make report` runs these, and the "
                      "report judges the claims drawn from them", identity=False, added="0.6")


@dataclass
class Run:
    """The root: plain keys here, sections below (None: the section comes from a group)."""
    seed: int = key(0, Int(0), "seed of every random stream")
    generations: int = key(MISSING, Int(1, allowed="must be an integer >= 1 (the number of generations to run; "
                                         "budget=paper takes it from env.paper_generations)"),
                           "generations to run (set by the budget)")
    quiet: bool = key(False, Bool(), "no progress lines", identity=False)
    plot: bool = key(True, Bool(), "write learning_curve.png at the end", identity=False)
    progress_every: int = key(10, Int(1), "a progress line every N generations", identity=False)
    workers: object = key("auto", AutoOrInt(1, "must be auto (every CPU this process may use) or an integer >= 1"),
                          "evaluation processes (results identical for any count)", identity=False)
    backend: str = key("auto", Choice(BACKENDS), "auto (fast MuJoCo where supported), mujoco, gym or mjx (JAX, the gpu "
                       "extra)")
    kernels: str = key("pinned", Choice(KERNEL_POLICIES), "floating-point kernels: pinned (one kernel set per CPU "
                       "family, so the same numbers on every x86-64 machine with AVX2 and FMA) or native (the machine's "
                       "fastest; numbers may differ on another CPU). Chosen before numpy loads: set it on the command "
                       "line, one per launch (nsbench/core/kernels.py)", identity=False, added="0.7")
    checkpoint_every: int = key(10, Int(0), "generations between checkpoints (0: never)", identity=False)
    save_behaviors: bool = key(False, Bool(), "write behaviors.npz: where each member's episode ended (its last BC "
                               "point) and its return, every generation (the maze figure)", identity=False, added="0.3")
    evaluation: Evaluation = key(Evaluation(), None, "the final centre's evaluation episodes", added="0.8")
    behavior: Behavior = key(Behavior(), None, "the behaviour characteristic")
    policy: Policy = key(Policy(), None, "the policy network")
    es: ES = key(ES(), None, "the searcher")
    env: Env = key(None, None, "the task (group env)")
    method: Method = key(None, None, "the method (group method)")
    novelty: object = key(None, None, "novelty scorer (from the method; null for ES)")
    pressure: Pressure = key(None, None, "reward pressure rule (from the method)")
    budget: Budget = key(None, None, "the budget (group budget)")
    rerun: Rerun = key(None, None, "Rerun recording (group rerun)", identity=False)
    variant: Variant = key(Variant(), None, "paper text or the authors' code (group variant)", added="0.2")
    tracker: object = key(None, None, "experiment trackers the metrics also go to (group tracker, a list: "
                          "tracker=[tensorboard,mlflow,wandb]; default none)", identity=False, added="0.5")


SECTIONS = {"evaluation": Evaluation, "behavior": Behavior, "policy": Policy, "es": ES, "env": Env, "method": Method, "pressure": Pressure,
            "budget": Budget, "rerun": Rerun, "variant": Variant}  # novelty: NOVELTY_KINDS, by the method's kind
PRESENTATION_KEYS = tuple(f.name for f in fields(Run) if not f.metadata["identity"])


def default_of(f):
    return f.default if f.default is not dataclasses.MISSING else f.default_factory()


def sections_of(cfg: dict) -> dict:
    """Section name -> its dataclass, novelty by its kind (None where the config has none)."""
    nov = cfg.get("novelty")
    return {**SECTIONS, "novelty": NOVELTY_KINDS.get(nov.get("kind")) if isinstance(nov, dict) else None}


def defaults(section) -> dict:
    """A section's defaults as plain data (what Hydra merges)."""
    return dataclasses.asdict(section() if isinstance(section, type) else section)


def root_defaults() -> dict:
    """The root's plain keys and the sections that have defaults here (not the groups)."""
    out = {}
    for f in fields(Run):
        value = default_of(f)
        if dataclasses.is_dataclass(value):
            out[f.name] = defaults(value)
        elif f.metadata["check"] is not None:
            out[f.name] = value
    return out
