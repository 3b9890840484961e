"""What the `# pragma: no mutate` lines hide: mutmut drops every mutant of a marked line (and of
the first line of a statement the mark ends), not only the equivalent one the comment names. This
lists, per marked line of the core modules, the mutants mutmut would make there without the mark,
so each can be judged: equivalent (keep the mark), killed by a test (split the line so the mark
covers less), or a gap (write the test). Uses mutmut 3.10's own mutation and pragma code.

  python -m tests.mutation.hidden            # every marked line and what it hides
  python -m tests.mutation.hidden --count    # how many per marked line"""

from __future__ import annotations

import re
import sys
from collections import defaultdict
from pathlib import Path

import libcst as cst

MARK = re.compile(r"#\s*pragma: no mutate[^\n]*")


def hidden(path: Path) -> dict[int, list[tuple[str, str]]]:
    """{line: [(original, mutated), ...]} for the mutants the marks of one file hide."""
    from libcst.metadata import MetadataWrapper
    from mutmut.mutation.file_mutation import create_mutations
    from mutmut.mutation.pragma_handling import get_ignored_lines

    source = path.read_text()
    ignored = get_ignored_lines(str(path), source, MetadataWrapper(cst.parse_module(source)))
    lines = ignored.no_mutate_lines | ignored.ignore_node_lines
    _, mutants, _, _ = create_mutations(str(path), MARK.sub("", source))  # the same lines, unmarked
    out = defaultdict(list)
    code = cst.Module([]).code_for_node
    for m in mutants:
        line = m.source_span.start_line if hasattr(m.source_span, "start_line") else m.source_span[0]
        if line in lines:
            out[line].append((code(m.original_node), code(m.mutated_node)))
    return dict(out)


def main(argv: list[str]) -> int:
    import tomllib

    cfg = tomllib.loads(Path("pyproject.toml").read_text())["tool"]["mutmut"]
    files = sorted({p for pattern in cfg["only_mutate"] for p in Path(".").glob(pattern)})
    total = 0
    for path in files:
        for line, found in sorted(hidden(path).items()):
            total += len(found)
            if "--count" in argv:
                print(f"{path}:{line}: {len(found)}")
            else:
                for original, mutated in found:
                    print(f"{path}:{line}: {original[:100]!r} -> {mutated[:100]!r}")
    print(f"hidden: {total} mutants on marked lines", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
