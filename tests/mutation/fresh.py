"""`make mutation`'s first step: a survivor is reported only if it survives every test that reaches
its function. mutmut records which tests reach which function from a traced run of the tests and
re-traces only tests in changed files, so a function added or moved since (a method moved to a base
class, say) is mapped to the changed tests alone, and its mutants can survive tests that were
never run on them. This drops the trace, so `mutmut run` traces every test again, and clears the
verdicts of every survivor and every mutant no test reached, so each is checked again against the
fresh map. Kills are kept: more tests cannot revive a killed mutant."""

from __future__ import annotations

import json
import sys
from pathlib import Path

RECHECK = (0, 5, 33)  # mutmut's exit codes for survived and no tests (mutmut.stats.status_by_exit_code)


def main(mutants: Path = Path("mutants")) -> int:
    (mutants / "mutmut-stats.json").unlink(missing_ok=True)
    cleared = 0
    for meta in sorted(mutants.rglob("*.py.meta")):
        data = json.loads(meta.read_text())
        codes = data["exit_code_by_key"]
        again = [k for k, c in codes.items() if c in RECHECK]
        for k in again:
            codes[k] = None
        if again:
            meta.write_text(json.dumps(data, indent=4))
        cleared += len(again)
    print(f"mutation: every test traced again; {cleared} survivors and untested mutants to check again")
    return 0


if __name__ == "__main__":
    sys.exit(main(*(Path(a) for a in sys.argv[1:])))
