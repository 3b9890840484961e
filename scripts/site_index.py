"""The site's home page (docs/index.md) is the README, its links made the site's: docs/X becomes X,
and a link to a file outside docs/ (a config, LICENSE) becomes its text, since the site has no
such page. `make docs` writes it before the build; tests/test_docs.py checks the committed one is
what this writes, so the README and the site never disagree."""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEADER = "<!-- written from README.md by scripts/site_index.py (make docs): edit the README -->\n"


def site_index(readme: str) -> str:
    def link(m: re.Match) -> str:
        bang, text, target = m.group(1), m.group(2), m.group(3)
        if target.startswith(("http://", "https://", "#")):
            return m.group(0)
        if target.startswith("docs/"):
            return f"{bang}[{text}]({target[len('docs/'):]})"
        return text  # a file the site does not hold
    return HEADER + re.sub(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)", link, readme)


if __name__ == "__main__":
    text = site_index((ROOT / "README.md").read_text(encoding="utf-8"))
    if sys.argv[1:] == ["--check"]:
        sys.exit(0 if (ROOT / "docs" / "index.md").read_text(encoding="utf-8") == text else 1)
    (ROOT / "docs" / "index.md").write_text(text, encoding="utf-8")
