"""`make mutation`'s summary, after `mutmut run`: the mutation score of each core module and of
all of them, and every mutant that survived or that no test reaches, from mutmut's results
(mutants/**/*.meta). Killed: a test failed, timed out or crashed on the mutant. The score is
killed / (every mutant checked), so a mutant no test reaches counts against it.

Equivalent mutants (a change no behaviour can tell apart) are made and run like every other, and
listed one by one in tests/mutation/equivalent.toml with why: a survivor whose change is listed
for its function counts as equivalent, outside the score. An entry that no survivor matches (a
test kills it, so it was not equivalent, or the code no longer makes it) fails the run, so the
list cannot hide a mutant the tests can tell apart. (A `# pragma: no mutate` mark would drop every
mutant of its line, the killable ones too.)"""

from __future__ import annotations

import json
import re
import sys
import time
import tomllib
from collections import Counter
from pathlib import Path

KILLED = {"killed", "timeout", "segfault", "caught by type check"}
TARGET = 0.90
EQUIVALENT = Path(__file__).with_name("equivalent.toml")
COMMENT = re.compile(r"\s+#.*$")  # an inline comment (the core modules keep no '#' inside strings)


def change(diff: str) -> tuple[str, str]:
    """(removed code, added code) of a mutant's unified diff: comments and indentation dropped,
    so a listed change still matches after the code around it moves."""
    def code(sign):
        return "\n".join(COMMENT.sub("", ln[1:]).strip() for ln in diff.splitlines()
                         if ln.startswith(sign) and not ln.startswith(sign * 3))
    return code("-"), code("+")


def equivalents(path: Path = EQUIVALENT) -> dict[tuple[str, str, str, str], str]:
    """{(file, function, removed, added): why} from the list of equivalent mutants."""
    def code(text):
        return "\n".join(ln.strip() for ln in text.strip().splitlines())
    entries = tomllib.loads(path.read_text())["equivalent"]
    return {(e["file"], e["function"], code(e["original"]), code(e["mutated"])): e["why"] for e in entries}


def function_of(name: str) -> str:
    """'Class.method' or 'function' of a mutant's name (mutmut's mangling undone)."""
    from mutmut.utils.format_utils import orig_function_and_class_names_from_key

    function, cls = orig_function_and_class_names_from_key(name)
    return f"{cls}.{function}" if cls else function


def mutmut_diff(name: str, path: str) -> str:
    from mutmut.mutation.diff_apply import get_diff_for_mutant

    return get_diff_for_mutant(name, path=path)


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


def sort_equivalents(found: dict, listed: dict, diff=mutmut_diff) -> tuple[dict, set]:
    """Move each survivor whose change is listed from 'survived' to 'equivalent' in `found`;
    return {mutant: why} and the listed entries no survivor matched."""
    from mutmut.stats import status_by_exit_code

    matched, used = {}, set()
    if not listed:
        return matched, used
    for path, (counts, codes) in found.items():
        for name, code in codes.items():
            if status_by_exit_code[code] != "survived":
                continue
            key = (path, function_of(name), *change(diff(name, path)))
            if key in listed:
                matched[name] = listed[key]
                used.add(key)
                counts["survived"] -= 1
                counts["equivalent"] += 1
    return matched, set(listed) - used


def main(mutants: Path = Path("mutants"), listed: dict | None = None, diff=mutmut_diff) -> int:
    from mutmut.stats import status_by_exit_code

    found = statuses(mutants)
    if not found:
        print("mutation: no results under mutants/: run `mutmut run` first (make mutation does)", file=sys.stderr)
        return 2
    equivalent, unmatched = sort_equivalents(found, equivalents() if listed is None else listed, diff)
    print(f"{'module':<34}{'mutants':>8}{'killed':>8}{'equivalent':>11}{'survived':>10}{'no test':>9}{'score':>8}")
    total = Counter()
    for path, (counts, _) in found.items():
        checked = sum(n for s, n in counts.items() if s not in ("not checked", "skipped", "equivalent"))
        killed = sum(counts[s] for s in KILLED)
        total.update(counts)
        score = f"{killed / checked:.0%}" if checked else "-"
        print(f"{path:<34}{sum(counts.values()):>8}{killed:>8}{counts['equivalent']:>11}{counts['survived']:>10}"
              f"{counts['no tests']:>9}{score:>8}")
    checked = sum(n for s, n in total.items() if s not in ("not checked", "skipped", "equivalent"))
    killed = sum(total[s] for s in KILLED)
    score = killed / checked if checked else 0.0
    left = total["not checked"]
    print(f"{'all':<34}{sum(total.values()):>8}{killed:>8}{total['equivalent']:>11}{total['survived']:>10}"
          f"{total['no tests']:>9}{score:>8.1%}"
          + (f"  ({left} not checked yet: make mutation resumes)" if left else ""))
    print("\nsurvivors and mutants no test reaches (mutmut show NAME shows the change):")
    for path, (_, codes) in found.items():
        for name, code in codes.items():
            if status_by_exit_code[code] in ("survived", "no tests", "suspicious") and name not in equivalent:
                print(f"  {status_by_exit_code[code]:<9} {name}")
    print(f"\n{len(equivalent)} equivalent mutants, outside the score (tests/mutation/equivalent.toml says why)")
    for file, function, original, mutated in sorted(unmatched):
        print(f"  listed, but no survivor matches (a test kills it, or it is no longer made): {file} {function}: "
              f"{original!r} -> {mutated!r}")
    print(f"\nmutation score {score:.1%} of the mutants that are not equivalent (target {TARGET:.0%})")
    return 0 if score >= TARGET and not left and not unmatched else 1


if __name__ == "__main__":
    sys.exit(main())
