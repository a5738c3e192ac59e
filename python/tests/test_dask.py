"""quatvo.dask on a LocalCluster of 2 worker processes: the same
summary.json bytes as `quatvo campaign` on one machine."""

from __future__ import annotations

import pytest

import quatvo
from conftest import SCENARIOS, run_cli

distributed = pytest.importorskip("distributed")
import quatvo.dask  # noqa: E402

CAMPAIGN = SCENARIOS / "campaigns" / "example.toml"
N = 12


def test_dask_local_cluster_gives_the_command_lines_bytes(quatvo_bin, tmp_path):
    run_cli(quatvo_bin, "campaign", str(CAMPAIGN), "--out", str(tmp_path / "cli"), "--encounters", str(N))
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        with distributed.get_task_stream(client) as tasks:
            whole = quatvo.dask.run_campaign(client, CAMPAIGN, 4, out=tmp_path / "dask", encounters=N)
        # Four shard tasks ran, spread over both worker processes.
        shard_tasks = [t for t in tasks.data if "run_shard" in str(t["key"])]
        assert len(shard_tasks) == 4
        assert len({t["worker"] for t in shard_tasks}) == 2
    for name in ("summary.json", "runs.parquet"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert whole.summary["encounters"] == N


def test_dask_shards_written_by_the_workers_give_the_command_lines_bytes(quatvo_bin, tmp_path):
    """``shard_dir``: each worker writes its shard folder and returns only
    the path; the merge of those folders is the command line's bytes, and
    each folder is a shard as ``quatvo campaign --shard k/n`` writes it."""
    run_cli(quatvo_bin, "campaign", str(CAMPAIGN), "--out", str(tmp_path / "cli"), "--encounters", str(N))
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        quatvo.dask.run_campaign(
            client, CAMPAIGN, 3, out=tmp_path / "dask", encounters=N, shard_dir=tmp_path / "shards"
        )
    for name in ("summary.json", "runs.parquet"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    run_cli(
        quatvo_bin, "campaign", str(CAMPAIGN), "--out", str(tmp_path / "cli-2"), "--encounters", str(N),
        "--shard", "2/3",
    )
    for name in ("summary.json", "runs.parquet"):
        assert (tmp_path / "shards" / "2" / name).read_bytes() == (tmp_path / "cli-2" / name).read_bytes()


def test_dask_airspace_gives_the_command_lines_folder(quatvo_bin, tmp_path):
    """The oracle is ``quatvo airspace`` on one machine: the small sweep
    (two densities, 300 s) flown as 3 shards of its cells on two worker
    processes and merged gives every file of its folder, byte for byte."""
    import shutil

    shutil.copy(SCENARIOS / "airspace" / "base.toml", tmp_path / "base.toml")
    text = (SCENARIOS / "airspace" / "small-sweep.toml").read_text()
    (tmp_path / "a.toml").write_text(text.replace("duration_s = 600.0", "duration_s = 300.0").replace(
        "[100.0, 200.0, 400.0, 800.0]", "[200.0, 800.0]"))
    run_cli(quatvo_bin, "airspace", str(tmp_path / "a.toml"), "--out", str(tmp_path / "cli"))
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        r = quatvo.dask.run_airspace(client, tmp_path / "a.toml", 3, out=tmp_path / "dask")
    tree = lambda d: {p.relative_to(d): p.read_bytes() for p in d.rglob("*") if p.is_file()}  # noqa: E731
    assert tree(tmp_path / "dask") == tree(tmp_path / "cli")
    assert sorted(p.name for p in (tmp_path / "dask.shards").iterdir()) == ["1", "2", "3"]
    assert r.summary["densities"][1]["rate_per_hour"] == 800.0
