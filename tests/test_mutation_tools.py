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
    assert score.main(tmp_path) == 1  # below 90%, and a mutant not checked yet
    out = capsys.readouterr().out
    line = next(r for r in out.splitlines() if r.startswith("nsbench/es.py"))
    assert line.split() == ["nsbench/es.py", "5", "2", "1", "1", "50%"]  # 2 killed of 4 checked
    assert "  survived  a__mutmut_3" in out and "  no tests  a__mutmut_5" in out and "a__mutmut_1" not in out


def test_the_hidden_listing_shows_every_mutant_a_mark_drops(tmp_path):
    pytest.importorskip("mutmut", reason="the listing uses mutmut's own mutation code: pip install -e '.[mutation]'")
    from tests.mutation import hidden

    src = tmp_path / "m.py"
    src.write_text("def f(x):\n    y = x + 1  # pragma: no mutate (why)\n    return y * 2\n")
    found = hidden.hidden(src)
    assert list(found) == [2] and ("x + 1", "x - 1") in found[2]  # line 3 is not marked: not listed
