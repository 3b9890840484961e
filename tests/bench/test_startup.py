"""The bench's start-up part: what run.json says of a launch's first seconds, beside --help."""



def test_startup_part_times_a_launch_to_its_first_generation_and_help(monkeypatch):
    """make bench's start-up: what run.json says of the process's first seconds, within its whole time."""
    from nsbench.bench import startup

    monkeypatch.setattr(startup, "CASES", {"smoke run": ["budget=smoke", "rerun=off"]})
    run, helped = startup.bench_startup(repeats=1)
    assert run["case"] == "smoke run" and 0.3 < run["startup_s"] < run["process_s"]
    assert helped["case"] == "--help" and 0 < helped["process_s"] < run["process_s"]
