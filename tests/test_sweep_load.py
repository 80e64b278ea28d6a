"""Load (slow): 240 small lattice tasks on a 2-worker local cluster, without leaking worker memory."""

import pytest

from compare.sweep import KINDS, connect, parse_plan, read_table, run_sweep

#: Allowed growth of a worker's resident set between the end of the first round and the end
#: of the last (180 more tasks): measured +2 MB (benchmarks/bench_sweep_load.py); a leak of
#: 100 kB per task -- a few of the task's arrays -- would exceed it.
RSS_GROWTH_MB = 18.0


def _rss_mb():
    import psutil

    return psutil.Process().memory_info().rss / 2**20


@pytest.mark.slow
def test_240_tasks_without_leaking(tmp_path):
    with connect(workers=2) as client:
        rss = []
        for r in range(4):
            plan = parse_plan({"seed": r, "lattice": [{"base": "vicsek:2", "size": 27, "z_c": [1, 2, 3],
                                                        "seeds": 20}]}, KINDS)
            res = run_sweep(plan, tmp_path / f"round{r}", client=client, progress=False)
            assert len(plan) == 60 and res.failed == 0 and len(read_table(res.table)) == 60
            rss.append(client.run(_rss_mb))
    growth = {w: rss[-1][w] - rss[0][w] for w in rss[0]}
    assert all(g < RSS_GROWTH_MB for g in growth.values()), (growth, rss)
