"""`make mutation`'s summary, after `mutmut run`: the mutation score of each core module and of
all of them, and every mutant that survived or that no test reaches, from mutmut's results
(mutants/**/*.meta). Killed: a test failed, timed out or crashed on the mutant. The score is
killed / (every mutant checked), so a mutant no test reaches counts against it.

Equivalent mutants (a change no behaviour can tell apart) are not left to survive: their line
carries `# pragma: no mutate (why)` in the source, so they are never made."""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from pathlib import Path

KILLED = {"killed", "timeout", "segfault", "caught by type check"}
TARGET = 0.90


def statuses(mutants: Path) -> dict[str, Counter]:
    """{source file: Counter of mutmut statuses} for every file mutmut mutated."""
    from mutmut.stats import status_by_exit_code

    out = {}
    for meta in sorted(mutants.rglob("*.py.meta")):
        try:
            codes = json.loads(meta.read_text())["exit_code_by_key"]
        except json.JSONDecodeError:  # mutmut is rewriting it this instant
            time.sleep(0.5)
            codes = json.loads(meta.read_text())["exit_code_by_key"]
        out[str(meta.relative_to(mutants)).removesuffix(".meta")] = (
            Counter(status_by_exit_code[c] for c in codes.values()), codes)
    return out


def main(mutants: Path = Path("mutants")) -> int:
    from mutmut.stats import status_by_exit_code

    found = statuses(mutants)
    if not found:
        print("mutation: no results under mutants/: run `mutmut run` first (make mutation does)", file=sys.stderr)
        return 2
    print(f"{'module':<34}{'mutants':>8}{'killed':>8}{'survived':>10}{'no test':>9}{'score':>8}")
    total = Counter()
    for path, (counts, _) in found.items():
        checked = sum(n for s, n in counts.items() if s not in ("not checked", "skipped"))
        killed = sum(counts[s] for s in KILLED)
        total.update(counts)
        score = f"{killed / checked:.0%}" if checked else "-"
        print(f"{path:<34}{sum(counts.values()):>8}{killed:>8}{counts['survived']:>10}{counts['no tests']:>9}{score:>8}")
    checked = sum(n for s, n in total.items() if s not in ("not checked", "skipped"))
    killed = sum(total[s] for s in KILLED)
    score = killed / checked if checked else 0.0
    left = total["not checked"]
    print(f"{'all':<34}{sum(total.values()):>8}{killed:>8}{total['survived']:>10}{total['no tests']:>9}{score:>8.1%}"
          + (f"  ({left} not checked yet: make mutation resumes)" if left else ""))
    print("\nsurvivors and mutants no test reaches (mutmut show NAME shows the change):")
    for path, (_, codes) in found.items():
        for name, code in codes.items():
            if status_by_exit_code[code] in ("survived", "no tests", "suspicious"):
                print(f"  {status_by_exit_code[code]:<9} {name}")
    print(f"\nmutation score {score:.1%} (target {TARGET:.0%})")
    return 0 if score >= TARGET and not left else 1


if __name__ == "__main__":
    sys.exit(main())
