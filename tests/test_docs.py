"""A newcomer's first hour: the README and the manual (docs/) hold no broken link, the config
reference is what the schema generates, `python -m nsbench --help` lists the groups, the site
builds, and loading a model prints no upstream deprecation notice.

No network: every relative link and image in README.md and docs/**/*.md must name a file that
exists, and an anchor (#...) a heading of that file, by GitHub's slugs; http(s) links are left out.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from nsbench.config import reference, schema
from tests.helpers import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^ *(```|~~~).*?^ *\1", re.S | re.M)
CODE = re.compile(r"`+[^`\n]*`+")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$", re.M)


def _prose(text: str) -> str:
    """The text without fenced code blocks, inline code or HTML comments (links there are not links)."""
    text = FENCE.sub("", text)
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    return CODE.sub("", text)


def github_slug(heading: str) -> str:
    """GitHub's anchor for a heading (github-slugger): its text, lower case, punctuation removed,
    each space a hyphen."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link in a heading: its text
    text = re.sub(r"<[^>]+>", "", text).replace("`", "").lower()
    return "".join("-" if c == " " else c for c in text if c.isalnum() or c in "-_ ")


def anchors(path: Path) -> set[str]:
    """Every heading's anchor in a Markdown file, duplicates numbered as GitHub numbers them."""
    seen, out = {}, set()
    for _, title in HEADING.findall(FENCE.sub("", path.read_text(encoding="utf-8"))):
        slug = github_slug(title)
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def broken_links(page: Path) -> list[str]:
    """'target: why' for each relative link or image of a page that does not resolve."""
    bad = []
    for target in LINK.findall(_prose(page.read_text(encoding="utf-8"))):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http(s):, mailto: ...: not checked here
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{target}: no heading with that anchor")
    return bad


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_and_image_resolves(page):
    assert broken_links(page) == []


def test_the_link_checker_catches_a_missing_file_or_anchor_and_skips_code(tmp_path):
    (tmp_path / "other.md").write_text("# Other page\n\n## A section: with `code`, too\n")
    (tmp_path / "fig.png").write_bytes(b"")
    page = tmp_path / "page.md"
    page.write_text("# Page\n\n![a figure](fig.png) [ok](other.md#a-section-with-code-too) [self](#page)\n"
                    "[gone](missing.md) ![gone](img/missing.png) [no anchor](other.md#nowhere) [web](https://x.y/z)\n"
                    "`[in code](nothing.md)`\n\n```\n[in a block](nothing.md)\n```\n")
    assert broken_links(page) == ["missing.md: no such file", "img/missing.png: no such file",
                                  "other.md#nowhere: no heading with that anchor"]


def test_github_slugs():
    assert github_slug("Published results: the bundle") == "published-results-the-bundle"
    assert github_slug("launcher=fleet: a sweep's runs stepped together") == \
        "launcherfleet-a-sweeps-runs-stepped-together"
    assert github_slug("The paper's text and the authors' code") == "the-papers-text-and-the-authors-code"
    assert github_slug("`es.centre_eval` — new") == "escentre_eval--new"


def test_the_readme_is_a_front_page_of_at_most_250_lines():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    assert "make run     # creates .venv if missing, then the default job: a small real run that learns" in text
    assert "make test    # creates .venv if missing, then the test suite (about " in text
    assert "docs/REPORT_quick.md" in text and "docs/default_run_learning_curve.png" in text


# --- the config reference -------------------------------------------------------------------

def keys_on_page(text: str) -> set[tuple[str, str]]:
    """(section heading, key) for every table row of the reference page."""
    found, heading = set(), None
    for line in text.splitlines():
        if line.startswith("## "):
            heading = line[3:].strip()
        m = re.match(r"^\| `([^`]+)` \|", line)
        if m and heading:
            found.add((heading, m.group(1)))
    return found


def missing_keys(text: str) -> list[str]:
    on_page = keys_on_page(text)
    return [f"{key} (under '## {heading}')" for heading, key in reference.schema_keys()
            if (heading, key) not in on_page]


def test_the_config_reference_names_every_schema_key():
    assert missing_keys((ROOT / reference.PAGE).read_text(encoding="utf-8")) == [], \
        "run: python -m nsbench.config.reference > docs/manual/config.md"


def test_the_committed_config_reference_is_what_the_schema_generates():
    assert (ROOT / reference.PAGE).read_text(encoding="utf-8") == reference.render(), \
        "the schema changed: python -m nsbench.config.reference > docs/manual/config.md"


def test_a_key_missing_from_the_reference_is_named():
    page = reference.render()
    without = "\n".join(line for line in page.splitlines() if not line.startswith("| `es.centre_eval` |"))
    assert missing_keys(page) == []
    assert missing_keys(without) == ["es.centre_eval (under '## es')"]


def test_the_reference_says_default_allowed_values_and_identity():
    rows = {}
    for line in reference.render().splitlines():
        m = re.match(r"^\| `([^`]+)` \|", line)
        if m:
            rows[m.group(1)] = line
    assert rows["novelty.sparsity"].startswith("| `novelty.sparsity` | `0.25` | a number in (0, 1] | yes |")
    assert rows["quiet"].startswith("| `quiet` | `false` | true or false | no |")
    assert "`with_population`, `after_update` | when not at its default (added in 0.4) |" in rows["es.centre_eval"]
    assert "| no |" in rows["rerun.bodies"]  # the rerun section is presentation as a whole


# --- the site, the help, a quiet model load -------------------------------------------------------

def _nav_pages(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, dict):
        return [p for v in node.values() for p in _nav_pages(v)]
    return [p for v in node for p in _nav_pages(v)]


def test_every_page_under_docs_is_in_the_sites_nav():
    nav = set(_nav_pages(yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]))
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    assert pages - nav == set() and nav - pages == set()


def test_the_site_builds_without_a_warning(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("material")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr, proc.stderr[-3000:]


def test_help_lists_the_config_groups_and_points_to_the_manual():
    proc = subprocess.run([sys.executable, "-m", "nsbench", "--help"], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    groups = {g: sorted(p.stem for p in (ROOT / "conf" / g).glob("*.yaml"))
              for g in ("env", "method", "budget", "variant", "launcher", "sweep")}
    groups["rerun"] = sorted(schema.RERUN_MODES)  # registered from the schema (config/store.py)
    for group, options in groups.items():
        assert f"{group}: {', '.join(options)}" in lines, (group, proc.stdout)
    assert "docs/manual/config.md" in proc.stdout and "docs/" in proc.stdout
    # nsbench renders --help itself (nsbench/launch/usage.py: Hydra's listing takes seconds); Hydra's own
    # rendering of the same template must be the same text
    hydras = subprocess.run([sys.executable, "-c", "import sys; sys.argv = ['nsbench', '--help']\n"
                             "from nsbench.launch import cli; cli.main()"], cwd=ROOT, capture_output=True, text=True,
                            timeout=120)
    assert hydras.returncode == 0, hydras.stderr
    assert proc.stdout == hydras.stdout


def test_loading_half_cheetah_prints_no_settotalmass_notice_but_other_mujoco_warnings_show():
    code = ("import mujoco\n"
            "from nsbench.envs import tasks\n"
            "tasks.TaskSpec('half_cheetah', 'HalfCheetah-v5', 1000, 'forward_offset_xz').make()\n"
            "assert mujoco.get_mju_user_warning() is None\n"
            "with tasks._without_settotalmass_warning():\n"
            "    mujoco.get_mju_user_warning()('another MuJoCo warning')\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "settotalmass" not in proc.stderr + proc.stdout
    assert "WARNING: another MuJoCo warning" in proc.stderr


def test_help_with_a_config_folder_of_ones_own_lists_its_groups_too(tmp_path):
    """--help is rendered by nsbench from conf/; with --config-dir Hydra renders it, so a user's own
    groups are listed beside the package's."""
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "first.yaml").write_text("x: 1\n")
    proc = subprocess.run([sys.executable, "-m", "nsbench", "--config-dir", str(tmp_path), "--help"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "mine: first" in proc.stdout.splitlines() and "docs/manual/config.md" in proc.stdout


def test_the_sites_home_page_is_the_readme():
    """docs/index.md is written from README.md (scripts/site_index.py, make docs): the two never
    disagree (they did: 15 min against 35, another figure caption, pages left out)."""
    out = subprocess.run([sys.executable, "scripts/site_index.py", "--check"], cwd=ROOT)
    assert out.returncode == 0, "docs/index.md is not the README's: run python scripts/site_index.py and commit it"
    readme, index = (ROOT / "README.md").read_text(), (ROOT / "docs" / "index.md").read_text()
    outside = len(re.findall(r"\]\((?!https?://|#|docs/)[^)\s]+\)", readme))  # conf/, LICENSE: text on the site
    assert "](docs/" not in index and index.count("](") == readme.count("](") - outside
