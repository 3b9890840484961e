"""The bench's kernels part: pinned and native timed side by side, each in processes of its own."""



def test_kernels_part_times_each_policy_in_processes_of_its_own():
    """pinned and native are chosen when numpy loads, so each is timed in its own processes, and
    each row says which kernels its two sides ran."""
    from nsbench.bench.kernels import bench_kernels

    (row,) = bench_kernels(methods=("es",), workers=1, generations=3, rounds=1,
                           overrides=("es.population=6", "env.max_episode_steps=50"))
    assert row["pinned_kernels"]["policy"] == "pinned" and row["native_kernels"]["policy"] == "native"
    assert row["pinned_over_native"] == row["pinned_s"] / row["native_s"] and row["native_s"] > 0
