"""make mutation's own steps (tests/mutation/): the score it prints and the re-check it starts from."""

import json

import pytest

from tests.mutation import fresh, score


def _meta(root, name, codes):
    path = root / "nsbench" / f"{name}.py.meta"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"exit_code_by_key": codes}))
    return path


def test_a_fresh_start_keeps_the_kills_and_checks_every_survivor_again(tmp_path):
    (tmp_path / "mutmut-stats.json").write_text("{}")
    meta = _meta(tmp_path, "es", {"a__mutmut_1": 1, "a__mutmut_2": 0, "a__mutmut_3": 33, "a__mutmut_4": None,
                                  "a__mutmut_5": 36})
    assert fresh.main(tmp_path) == 0
    assert not (tmp_path / "mutmut-stats.json").exists()  # every test is traced again
    assert json.loads(meta.read_text())["exit_code_by_key"] == {
        "a__mutmut_1": 1, "a__mutmut_2": None, "a__mutmut_3": None, "a__mutmut_4": None, "a__mutmut_5": 36}


def test_the_score_counts_kills_over_every_mutant_checked(tmp_path, capsys):
    pytest.importorskip("mutmut", reason="the score reads mutmut's exit codes: pip install -e '.[mutation]'")
    _meta(tmp_path, "es", {"a__mutmut_1": 1, "a__mutmut_2": 1, "a__mutmut_3": 0, "a__mutmut_4": None, "a__mutmut_5": 33})
    assert score.main(tmp_path, listed={}) == 1  # below 90%, and a mutant not checked yet
    out = capsys.readouterr().out
    line = next(r for r in out.splitlines() if r.startswith("nsbench/method/es.py"))
    assert line.split() == ["nsbench/method/es.py", "5", "2", "0", "1", "1", "50%"]  # 2 killed of 4 checked
    assert "  survived  a__mutmut_3" in out and "  no tests  a__mutmut_5" in out and "a__mutmut_1" not in out


DIFF = """--- nsbench/method/es.py
+++ nsbench/method/es.py
@@ -1,3 +1,3 @@
 def a(x):
-    y = np.asarray(x, dtype=np.float64)  # a comment
+    y = np.asarray(x, dtype=None)  # a comment
     return y"""


def test_a_listed_equivalent_survivor_leaves_the_score_and_an_unmatched_entry_fails(tmp_path, capsys):
    pytest.importorskip("mutmut", reason="the score reads mutmut's exit codes: pip install -e '.[mutation]'")
    assert score.change(DIFF) == ("y = np.asarray(x, dtype=np.float64)", "y = np.asarray(x, dtype=None)")
    _meta(tmp_path, "es", {"x_a__mutmut_1": 1, "x_a__mutmut_2": 0})
    key = ("nsbench/method/es.py", "a", "y = np.asarray(x, dtype=np.float64)", "y = np.asarray(x, dtype=None)")
    assert score.main(tmp_path, listed={key: "the same dtype"}, diff=lambda name, path: DIFF) == 0
    out = capsys.readouterr().out
    line = next(r for r in out.splitlines() if r.startswith("nsbench/method/es.py"))
    assert line.split() == ["nsbench/method/es.py", "2", "1", "1", "0", "0", "100%"]  # the equivalent one is not checked
    # listed under another function: no survivor matches, so the mutant survives and the entry is reported
    other = ("nsbench/method/es.py", "b", *key[2:])
    assert score.main(tmp_path, listed={other: "wrong"}, diff=lambda name, path: DIFF) == 1
    out = capsys.readouterr().out
    assert "  survived  x_a__mutmut_2" in out and "no survivor matches" in out


def test_every_listed_equivalent_names_code_that_is_in_its_function_and_no_mark_hides_mutants():
    """A stale entry (its code gone) would be caught by make mutation only; this catches it in
    every test run. And no `# pragma: no mutate` in the mutated modules: a mark drops every mutant
    of its line, the ones the tests kill too, so equivalents are listed one by one instead."""
    import ast
    import re
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    cfg = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["mutmut"]
    files = sorted({p for pattern in cfg["only_mutate"] for p in root.glob(pattern)})
    assert [str(p.relative_to(root)) for p in files if "pragma: no mutate" in p.read_text()] == []
    for (file, function, original, _), why in score.equivalents().items():
        tree = ast.parse((root / file).read_text())
        names = {f"{c.name}.{m.name}" if c else m.name: m for c, m in
                 [(None, n) for n in tree.body if isinstance(n, ast.FunctionDef)]
                 + [(n, m) for n in tree.body if isinstance(n, ast.ClassDef) for m in n.body
                    if isinstance(m, ast.FunctionDef)]}
        assert function in names, f"{file}: no function {function}"
        body = "\n".join(score.COMMENT.sub("", ln).strip() for ln in
                         ast.get_source_segment((root / file).read_text(), names[function]).splitlines())
        assert original in body, f"{file} {function}: {original!r} is not in it"
        assert why.strip() and not re.fullmatch(r"\W*", why)
