"""A study's protocol (conf/protocol/<study>.yaml): what was declared before (or, for an
exploratory study, after) its runs, so that the report judges the claims by it and not by
choices made while looking at the results: tasks, methods, seeds, the claims and their
families, alpha, the test, the final-performance definition, and each task's smallest effect of
interest delta in return units, with where it came from.

A bad file is one line naming the file, the key and what is allowed (ProtocolError).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import yaml

PROTOCOL_DIR = Path(__file__).resolve().parent.parent / "conf" / "protocol"
KINDS = ("exploratory", "confirmatory")
CLAIMS = ("1", "2a", "2b")
METHODS = ("es", "ns_knn", "ns_ae", "nsr_knn", "nsr_ae")
FINALS = ("paper", "authors", "evaluation")  # results.FINAL_DEFINITIONS; evaluation: the final centre on K episodes


class ProtocolError(ValueError):
    """A protocol file that cannot be used; str() is one line."""


@dataclasses.dataclass(frozen=True)
class Comparison:
    """One row of a claim's family: a - b on one task, claimed > 0."""
    claim: str
    task: str
    a: str
    b: str


@dataclasses.dataclass(frozen=True)
class Protocol:
    path: Path
    study: str
    kind: str
    declared: str
    budget: str
    sweep: str
    tasks: tuple
    methods: tuple
    seeds: tuple
    alpha: float
    test: str
    final: str
    delta_fraction: float
    delta_from: str
    anchors: dict          # task -> {"random": x, "reference": y}
    claims: dict           # claim -> {"a": [...], "b": method, "tasks": [...]}
    sequential: dict | None  # {"looks": [n1, n2], "threshold": c}: each look judged at c, the first decisive verdict stands
    evaluation: dict | None = None  # {"episodes": K, "seed": s}: final=evaluation's episodes
    power: dict | None = None       # how n was chosen (analysis/power.py), as declared

    @property
    def looks(self) -> tuple:
        """The seed counts at which the study is judged (one look: all its seeds)."""
        return tuple(self.sequential["looks"]) if self.sequential else (len(self.seeds),)

    @property
    def threshold(self) -> float:
        """Each direction's level at each look: alpha / 2, or the sequential plan's per-look threshold."""
        return float(self.sequential["threshold"]) if self.sequential else self.alpha / 2

    def launch(self, n: int | None = None) -> list[str]:
        """The overrides that run the study's runs (python -m nsbench ...): its budget, sweep, tasks,
        methods, its first n seeds (all by default; beyond them the next whole numbers, for costing a
        plan before it is declared), and its evaluation episodes."""
        n = len(self.seeds) if n is None else n
        seeds = list(self.seeds[:n]) + list(range(max(self.seeds) + 1, max(self.seeds) + 1 + n - len(self.seeds)))
        ev = [f"evaluation.episodes={self.evaluation['episodes']}", f"evaluation.seed={self.evaluation['seed']}"] \
            if self.evaluation else []
        return [f"budget={self.budget}", f"+sweep={self.sweep}", f"env={','.join(self.tasks)}",
                f"method={','.join(self.methods)}", f"seed={','.join(map(str, seeds))}", *ev,
                f"hydra.sweep.dir=results/sweeps/{self.sweep}/{self.budget}"]

    @property
    def confirmatory(self) -> bool:
        return self.kind == "confirmatory"

    def delta(self, task: str) -> float:
        """The smallest effect of interest on a task, in its return units."""
        a = self.anchors[task]
        return self.delta_fraction * abs(float(a["reference"]) - float(a["random"]))

    def family(self, claim: str) -> list[Comparison]:
        """The claim's rows in the declared order (one per task and arm a)."""
        c = self.claims[claim]
        return [Comparison(claim, task, a, c["b"]) for task in c["tasks"] for a in c["a"]]


def _need(path: Path, doc: dict, key: str, kind, allowed: str):
    if key not in doc:
        raise ProtocolError(f"{path}: {key}: missing ({allowed})")
    value = doc[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise ProtocolError(f"{path}: {key}={value!r}: {allowed}")
    return value


def load(path) -> Protocol:
    """The protocol in `path`, checked: every key present and of its kind, every claim's tasks and
    methods among the study's, an anchor for every task."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ProtocolError(f"{path}: not a readable YAML file ({str(exc).splitlines()[0]})") from exc
    if not isinstance(doc, dict):
        raise ProtocolError(f"{path}: must be a mapping of keys (study, kind, budget, ...)")
    kind = _need(path, doc, "kind", str, f"one of {', '.join(KINDS)}")
    if kind not in KINDS:
        raise ProtocolError(f"{path}: kind={kind!r}: one of {', '.join(KINDS)}")
    tasks = tuple(_need(path, doc, "tasks", list, "a list of task names"))
    methods = tuple(_need(path, doc, "methods", list, "a list of method names"))
    bad = [m for m in methods if m not in METHODS]
    if bad:
        raise ProtocolError(f"{path}: methods: {bad[0]!r}: allowed are {', '.join(METHODS)}")
    seeds = _need(path, doc, "seeds", list, "a list of whole numbers >= 0")
    if not seeds or any(not isinstance(s, int) or isinstance(s, bool) or s < 0 for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ProtocolError(f"{path}: seeds={seeds!r}: a non-empty list of distinct whole numbers >= 0")
    alpha = _need(path, doc, "alpha", (int, float), "a number in (0, 1)")
    if not 0 < alpha < 1:
        raise ProtocolError(f"{path}: alpha={alpha!r}: a number in (0, 1)")
    final = _need(path, doc, "final", str, f"one of {', '.join(FINALS)}")
    if final not in FINALS:
        raise ProtocolError(f"{path}: final={final!r}: one of {', '.join(FINALS)}")
    delta = _need(path, doc, "delta", dict, "a mapping with fraction, from and anchors")
    fraction = _need(path, delta, "fraction", (int, float), "a number > 0 (of the task's range)")
    if not fraction > 0:
        raise ProtocolError(f"{path}: delta.fraction={fraction!r}: a number > 0 (of the task's range)")
    anchors = _need(path, delta, "anchors", dict, "a mapping task -> {random, reference}")
    for task in tasks:
        a = anchors.get(task)
        if not isinstance(a, dict) or not all(isinstance(a.get(k), (int, float)) for k in ("random", "reference")):
            raise ProtocolError(f"{path}: delta.anchors.{task}: needs numbers random and reference")
        if a["random"] == a["reference"]:
            raise ProtocolError(f"{path}: delta.anchors.{task}: random and reference are equal: no range")
    claims = _need(path, doc, "claims", dict, f"a mapping of claims ({', '.join(CLAIMS)})")
    for name, c in claims.items():
        where = f"{path}: claims.{name}"
        if str(name) not in CLAIMS:
            raise ProtocolError(f"{where}: allowed claims are {', '.join(CLAIMS)}")
        if not isinstance(c, dict) or not isinstance(c.get("a"), list) or not isinstance(c.get("b"), str) \
                or not isinstance(c.get("tasks"), list):
            raise ProtocolError(f"{where}: needs a (a list of methods), b (a method) and tasks (a list)")
        for m in [*c["a"], c["b"]]:
            if m not in methods:
                raise ProtocolError(f"{where}: method {m!r} is not one of the study's ({', '.join(methods)})")
        for t in c["tasks"]:
            if t not in tasks:
                raise ProtocolError(f"{where}: task {t!r} is not one of the study's ({', '.join(tasks)})")
    evaluation = doc.get("evaluation")
    if final == "evaluation" or evaluation is not None:
        ev = _need(path, doc, "evaluation", dict, "a mapping with episodes (K >= 1) and seed (final=evaluation)")
        if not all(isinstance(ev.get(k), int) and not isinstance(ev.get(k), bool) for k in ("episodes", "seed")) \
                or ev["episodes"] < 1 or ev["seed"] < 0:
            raise ProtocolError(f"{path}: evaluation={ev!r}: needs whole numbers episodes >= 1 and seed >= 0")
    sequential = doc.get("sequential")
    if sequential is not None:
        looks = sequential.get("looks") if isinstance(sequential, dict) else None
        c = sequential.get("threshold") if isinstance(sequential, dict) else None
        if not isinstance(looks, list) or len(looks) < 2 or any(not isinstance(k, int) for k in looks) \
                or looks != sorted(set(looks)) or looks[-1] != len(seeds) or not isinstance(c, float) \
                or not 0 < c <= alpha / 2:
            raise ProtocolError(f"{path}: sequential={sequential!r}: needs looks (increasing seed counts, the last "
                                f"all {len(seeds)} seeds) and a per-look threshold in (0, alpha/2]")
    return Protocol(path=path, study=_need(path, doc, "study", str, "the study's name"), kind=kind,
                    declared=str(_need(path, doc, "declared", str, "when, and whether before or after the runs")),
                    budget=_need(path, doc, "budget", str, "the budget its runs use"),
                    sweep=_need(path, doc, "sweep", str, "the sweep its runs are in"), tasks=tasks,
                    methods=methods, seeds=tuple(seeds), alpha=float(alpha),
                    test=_need(path, doc, "test", str, "the test, in words"), final=final,
                    delta_fraction=float(fraction), delta_from=str(delta.get("from", "")), anchors=anchors,
                    claims={str(k): v for k, v in claims.items()}, sequential=sequential, evaluation=evaluation,
                    power=doc.get("power"))


def for_budget(budget: str, folder: Path = PROTOCOL_DIR) -> Protocol | None:
    """The protocol of the study run at a budget (None where none was declared); two is an error."""
    found = [p for p in (load(f) for f in sorted(Path(folder).glob("*.yaml"))) if p.budget == budget]
    if len(found) > 1:
        raise ProtocolError(f"budget={budget}: two protocols declare it ({found[0].path}, {found[1].path})")
    return found[0] if found else None
