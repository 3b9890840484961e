"""python -m nsbench.analysis power --protocol conf/protocol/S.yaml --pilot A.parquet [--pilot B.parquet ...]
                                  [--looks 11,22] [--target 0.8] [--most 40]
       python -m nsbench.analysis study --protocol conf/protocol/S.yaml [--look K] [-- nsbench overrides, --plan]

power: before a study's runs, the seeds each claim row needs for the target power at its delta (from
the pilots' spread, analysis/power.py), the per-look threshold of a two-look plan with its family-wise
error checked by simulation, and what the plan costs (run-hours, from the plan's measured speeds).
study: the runs the protocol declares, and nothing else (its tasks, methods, seeds up to a look,
evaluation episodes), through `python -m nsbench`; refused while the protocol has uncommitted changes,
since the report judges runs by the commit they were made from (analysis/audit.py).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

import pandas as pd

from nsbench.analysis import audit, data, power, protocol


def _error(message: str):
    print(f"nsbench.analysis: error: {message}", file=sys.stderr)
    sys.exit(2)


def _pilots(paths) -> dict:
    out = {}
    for path in paths:
        if not os.path.exists(path):
            _error(f"--pilot {path}: no such file")
        src = data.Results("results", path)
        budget = next((b for b in ("quick", "long", "paper", "smoke") if src.has("methods", b)), None)
        if budget is None:
            _error(f"--pilot {path}: holds no methods sweep (the claims' runs)")
        m = src.runs("methods", budget)
        out[f"{os.path.basename(path)}"] = m[data.variant_of(m) == "paper"]
    return out


def power_main(args) -> None:
    p = protocol.load(args.protocol)
    looks = tuple(int(k) for k in args.looks.split(",")) if args.looks else p.looks
    if list(looks) != sorted(set(looks)) or looks[0] < 1:
        _error(f"--looks {args.looks}: increasing seed counts, e.g. 11,22")
    rows = power.pilot_rows(p, _pilots(args.pilot))
    threshold = power.pocock_threshold(looks, p.alpha) if len(looks) > 1 else p.alpha / 2
    need = power.seeds_for(rows, args.target, p.alpha, args.most)
    pd.set_option("display.width", 250)
    print(f"power for {p.path} (target {args.target:g}; a true difference delta beyond the verdict's bound: "
          f"2 delta for holds, 0 for negligible; pilots' spread):")
    print(power.table(rows, need, looks, threshold, p.alpha).to_string(index=False, float_format=lambda x: f"{x:.3g}"))
    sizes = sorted({len(p.family(c)) for c in p.claims})
    errors = ", ".join(f"{m} rows: {power.false_rate(looks, threshold, m, 20_000):.4f}" for m in sizes)
    print(f"plan: looks at {' and '.join(map(str, looks))} seeds, each judged at {threshold:.4g} per direction "
          f"({'Pocock: one threshold for every look' if len(looks) > 1 else 'alpha/2'}); family-wise error of one "
          f"direction by simulation (alpha/2 = {p.alpha / 2:g}): {errors}")
    from nsbench.results.costs import run_seconds

    for i, n in enumerate(looks, 1):
        costs = run_seconds(p.launch(n))
        hours = sum(s for _, s in costs.values()) / 3600
        by_task = "; ".join(f"{t}: {r} runs, {s / 3600:.1f} h" for t, (r, s) in costs.items())
        print(f"cost to look {i} ({n} seeds): {sum(r for r, _ in costs.values())} runs not yet complete, "
              f"{hours:.1f} run-hours ({by_task}; each run on the cores it had where its speed was measured)")


def study_main(args, rest) -> None:
    p = protocol.load(args.protocol)
    if args.look is not None and not 1 <= args.look <= len(p.looks):
        _error(f"--look {args.look}: the protocol's looks are 1 to {len(p.looks)} (at {p.looks} seeds)")
    changed = audit.uncommitted(p.path)
    if changed and "--plan" not in rest:
        _error(f"{p.path}: {changed}; commit the protocol before its runs (the report judges runs by their commit)")
    cmd = [sys.executable, "-m", "nsbench", *p.launch(p.looks[args.look - 1] if args.look else None), *rest]
    print("study:", " ".join(cmd[1:]), flush=True)
    sys.exit(subprocess.call(cmd))


def main(argv) -> None:
    ap = argparse.ArgumentParser(prog="python -m nsbench.analysis")
    sub = ap.add_subparsers(dest="command", required=True)
    pw = sub.add_parser("power", help="the seeds each claim row needs, the two-look threshold, the cost")
    pw.add_argument("--protocol", required=True)
    pw.add_argument("--pilot", action="append", required=True, help="a bundle of pilot runs (repeatable)")
    pw.add_argument("--looks", default=None, help="seed counts of the looks, e.g. 11,22 (default: the protocol's)")
    pw.add_argument("--target", type=float, default=0.8)
    pw.add_argument("--most", type=int, default=40, help="search seeds up to this many")
    st = sub.add_parser("study", help="run the protocol's runs (arguments after -- go to python -m nsbench)")
    st.add_argument("--protocol", required=True)
    st.add_argument("--look", type=int, default=None, help="only the seeds up to this look")
    argv = list(argv)
    rest = argv[argv.index("--") + 1:] if "--" in argv else []
    args = ap.parse_args(argv[: argv.index("--")] if "--" in argv else argv)
    try:
        if args.command == "power":
            power_main(args)
        else:
            study_main(args, rest)
    except protocol.ProtocolError as exc:
        _error(str(exc))
