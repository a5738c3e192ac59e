"""quatvo.campaign: shards flown from Python give the command line's
folders, byte for byte (the command line is the reference), and a merge
in any order gives the whole."""

from __future__ import annotations

import pickle
import random

import pytest

import quatvo
from conftest import SCENARIOS, run_cli

CAMPAIGN = SCENARIOS / "campaigns" / "example.toml"
N = 12


@pytest.fixture(scope="module")
def cli_folder(quatvo_bin, tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign") / "cli"
    run_cli(quatvo_bin, "campaign", str(CAMPAIGN), "--out", str(out), "--encounters", str(N))
    return out


@pytest.fixture(scope="module")
def whole():
    return quatvo.campaign.run_shard(CAMPAIGN, 1, 1, encounters=N)


def test_one_shard_writes_the_command_lines_folder(whole, cli_folder, tmp_path):
    whole.write(tmp_path / "py")
    for name in ("summary.json", "runs.parquet", "shard.json", "summary.md"):
        assert (tmp_path / "py" / name).read_bytes() == (cli_folder / name).read_bytes(), name
    assert whole.summary_json.encode() == (cli_folder / "summary.json").read_bytes()


def test_shards_merged_in_any_order_are_the_whole(whole, tmp_path):
    parts = [quatvo.campaign.run_shard(CAMPAIGN, k, 3, encounters=N, threads=1) for k in (1, 2, 3)]
    assert [p.info["range"] for p in parts] == [[0, 4], [4, 8], [8, 12]]
    random.Random(3).shuffle(parts)
    merged = quatvo.campaign.merge(parts, tmp_path / "merged")
    assert merged.summary_json == whole.summary_json
    assert merged.parquet == whole.parquet
    # Folders merge too, and a shard survives pickling (as Dask sends it).
    for i, p in enumerate(parts):
        pickle.loads(pickle.dumps(p)).write(tmp_path / f"s{i}")
    again = quatvo.campaign.merge([tmp_path / f"s{i}" for i in range(3)])
    assert again.summary_json == whole.summary_json


def test_the_rows_load_in_pyarrow(whole):
    t = whole.rows()
    assert t.num_rows == N * len(whole.summary["arms"])
    assert set(t.column("arm").to_pylist()) == set(whole.summary["arms"])


def test_the_rows_as_dataframes_are_the_command_lines_file_with_its_nulls(whole, cli_folder):
    import pyarrow.parquet as pq

    cli = pq.read_table(cli_folder / "runs.parquet")
    pol = whole.to_polars()
    assert pol.columns == cli.column_names
    for name in cli.column_names:
        assert pol[name].to_list() == cli[name].to_pylist(), name
    nulls = {n: cli[n].null_count for n in cli.column_names if cli[n].null_count}
    assert nulls, "some values do not apply (the none arm's first alert)"
    import polars

    assert polars.DataFrame(whole).equals(pol), "through the PyCapsule interface"
    pdf = whole.to_pandas()
    for n, k in nulls.items():
        assert int(pdf[n].isna().sum()) == k == pol[n].null_count(), n


def test_the_rows_carry_the_digest_of_every_input(cli_folder):
    """runs.parquet's key-value metadata holds summary.json's digest, and
    the campaign file's own SHA-256 in it is hashlib's (the oracle)."""
    import hashlib
    import json

    import pyarrow.parquet as pq

    summary = json.loads((cli_folder / "summary.json").read_text())
    meta = pq.read_metadata(cli_folder / "runs.parquet").metadata
    assert meta[b"quatvo.digest"].decode() == summary["digest"]
    files = {f["role"]: f for f in summary["inputs"]}
    assert files["campaign"]["sha256"] == hashlib.sha256(CAMPAIGN.read_bytes()).hexdigest()
    base = CAMPAIGN.parent / files["base"]["path"]
    assert files["base"]["sha256"] == hashlib.sha256(base.read_bytes()).hexdigest()


def test_a_merge_that_misses_encounters_names_the_gap():
    first = quatvo.campaign.run_shard(CAMPAIGN, 1, 3, encounters=N)
    with pytest.raises(quatvo.CampaignError, match="0..4 of 12"):
        quatvo.campaign.merge([first])


def test_bad_files_and_arguments_are_campaign_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(CAMPAIGN.read_text().replace("encounters = 200", "encounters = 0"))
    with pytest.raises(quatvo.CampaignError, match="`encounters`"):
        quatvo.campaign.run_shard(bad)
    with pytest.raises(quatvo.CampaignError, match="K must be from 1 to N"):
        quatvo.campaign.run_shard(CAMPAIGN, 4, 3)
    with pytest.raises(quatvo.CampaignError, match="nowhere"):
        quatvo.campaign.run_shard(tmp_path / "nowhere.toml")
    with pytest.raises(ValueError, match="threads"):
        quatvo.campaign.run_shard(CAMPAIGN, threads=0)
    with pytest.raises(quatvo.CampaignError, match="`k` must be a whole number"):
        quatvo.campaign.run_shard(CAMPAIGN, -1, 3)
    with pytest.raises(quatvo.CampaignError, match="`encounters` must be"):
        quatvo.campaign.run_shard(CAMPAIGN, encounters=-5)
    with pytest.raises(quatvo.CampaignError, match="encounters"):
        quatvo.campaign.run_shard(CAMPAIGN, encounters=0)
    with pytest.raises(TypeError):
        quatvo.campaign.run_shard(CAMPAIGN, 1.5, 3)


def test_a_count_beyond_64_bits_is_a_campaign_error_not_an_overflow():
    # Before: encounters=10**20 raised OverflowError from the conversion.
    with pytest.raises(quatvo.CampaignError, match="`encounters` is out of range"):
        quatvo.campaign.run_shard(CAMPAIGN, encounters=10**20)
    with pytest.raises(quatvo.CampaignError, match="`n` is out of range"):
        quatvo.campaign.run_shard(CAMPAIGN, 1, -(10**30))


def test_draws_are_the_encounters_the_command_line_flew(quatvo_bin, tmp_path):
    """``quatvo.campaign.draws`` against the CLI's runs.parquet: for every
    encounter the CLI did not draw again, the same quantities (the angle
    through degrees within 1e-12 rad) and noise seed."""
    import numpy as np
    import pyarrow.parquet as pq

    n = 12
    run_cli(quatvo_bin, "campaign", str(CAMPAIGN), "--out", str(tmp_path / "cli"), "--encounters", str(n))
    rows = pq.read_table(tmp_path / "cli" / "runs.parquet").to_pydict()
    d = quatvo.campaign.draws(CAMPAIGN, n)
    assert list(d["id"]) == list(range(n))
    none = [i for i, a in enumerate(rows["arm"]) if a == "none"]
    kept = [i for i in none if rows["redraws"][i] == 0]
    assert 0 < len(kept) < n, "some were drawn again, some not"
    for i in kept:
        k = rows["id"][i]
        for col in ("time_to_cpa_s", "horizontal_miss_m", "side", "vertical_miss_m", "intruder_speed_m_s", "intruder_climb_m_s"):
            assert d[col][k] == rows["drawn_" + col][i], (k, col)
        assert abs(np.radians(d["approach_angle_deg"][k]) - rows["drawn_approach_angle_rad"][i]) < 1e-12
        assert d["noise_seed"][k] == rows["noise_seed"][i]
    with pytest.raises(quatvo.CampaignError, match="`n`"):
        quatvo.campaign.draws(CAMPAIGN, -1)
    with pytest.raises(quatvo.CampaignError, match="`n`"):
        quatvo.campaign.draws(CAMPAIGN, 10**8)
    table = SCENARIOS / "campaigns" / "from-table.toml"
    t = quatvo.campaign.draws(table)
    assert list(t["id"]) == list(range(1, 13)), "the table's own ids"
    with pytest.raises(quatvo.CampaignError, match="at most 12"):
        quatvo.campaign.draws(table, 13)


def test_ctrl_c_stops_a_long_campaign_with_keyboard_interrupt(tmp_path):
    """SIGINT to a Python process flying 5,000 encounters (about 2.5 min
    here) raises KeyboardInterrupt within a few seconds, and no folder is
    written. Before, the flight ran on with the signal pending."""
    from conftest import interrupt_after

    out = tmp_path / "never"
    script = (
        "import quatvo, sys\n"
        "print('started', flush=True)\n"
        f"quatvo.campaign.run({str(CAMPAIGN)!r}, {str(out)!r}, encounters=5000)\n"
    )
    err, waited = interrupt_after(script, tmp_path, 2.0)
    assert "KeyboardInterrupt" in err, err[-2000:]
    assert waited < 10.0, f"{waited:.1f} s"
    assert not out.exists()


def test_progress_counts_every_encounter_and_its_exception_stops_the_flight(whole):
    """The oracle is the encounter count: the calls rise to (N, N), and the
    rows are those of a flight without a callback. A callback that raises
    stops the flight with its own exception."""
    calls = []
    s = quatvo.campaign.run_shard(CAMPAIGN, 1, 1, encounters=N, progress=lambda *a: calls.append(a))
    assert calls[-1] == (N, N, "encounters")
    done = [c[0] for c in calls]
    assert done == sorted(done) and all(c[1] == N for c in calls)
    assert s.parquet == whole.parquet

    class Stop(Exception):
        pass

    def stop(done, total, what):
        if done > 0:
            raise Stop(done)

    with pytest.raises(Stop):
        quatvo.campaign.run_shard(CAMPAIGN, 1, 1, encounters=400, progress=stop)
    with pytest.raises(TypeError, match="progress"):
        quatvo.campaign.run_shard(CAMPAIGN, 1, 1, encounters=N, progress=5)


def test_draws_give_the_manoeuvre_within_the_files_spans_and_fly_as_a_table(tmp_path):
    """The oracle is the campaign file's own spans: manoeuvring.toml's
    turns are 1.5-6 deg/s either way, its climb changes within +-4 m/s,
    its starts 5-20 s before the CPA; both senses occur. The draws,
    written as CSV, are a table a campaign can fly (its manoeuvre columns
    are table columns), and its rows carry the same manoeuvre."""
    import shutil

    import numpy as np

    src = SCENARIOS / "campaigns"
    d = quatvo.campaign.draws(src / "manoeuvring.toml", 40)
    rate = np.asarray(d["intruder_turn_rate_deg_s"])
    assert np.all((np.abs(rate) >= 1.5) & (np.abs(rate) <= 6.0))
    assert (rate > 0).any() and (rate < 0).any()
    assert np.all(np.abs(d["intruder_climb_change_m_s"]) <= 4.0)
    assert np.all((np.asarray(d["manoeuvre_before_cpa_s"]) >= 5.0) & (np.asarray(d["manoeuvre_before_cpa_s"]) <= 20.0))
    for f in src.glob("*.toml"):
        shutil.copy(f, tmp_path / f.name)
    cols = [k for k in d if k not in ("noise_seed",)]
    lines = [",".join(cols)] + [",".join(repr(float(d[c][i])) for c in cols) for i in range(5)]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "t.toml").write_text(
        'name = "t"\nbase = "base-head-on.toml"\nencounters = "t.csv"\nseed = 1\narms = ["none", "quatvo"]\n'
    )
    t = quatvo.campaign.draws(tmp_path / "t.toml")
    for c in ("intruder_turn_rate_deg_s", "intruder_climb_change_m_s", "manoeuvre_before_cpa_s"):
        assert np.allclose(t[c], np.asarray(d[c][:5]), rtol=0, atol=1e-9), c


def test_intruders_that_avoid_too_fly_from_python_in_any_split(tmp_path):
    """Set (e) (`geometry.intruders_avoid`, D52) from Python: two shards
    merged are the whole, bit for bit; no row carries an error; and the
    unequipped arm meets the drawn horizontal miss within 1 m (the
    primer's check of the generator, with the intruder a UAV)."""
    src = SCENARIOS / "campaigns" / "well-clear-avoiding-reciprocal.toml"
    whole = quatvo.campaign.run_shard(src, 1, 1, encounters=4)
    parts = [quatvo.campaign.run_shard(src, k, 2, encounters=4, threads=1) for k in (2, 1)]
    assert quatvo.campaign.merge(parts, tmp_path / "m").parquet == whole.parquet
    rows = whole.rows().to_pylist()
    assert len(rows) == 4 * 5 and not any(r["error"] for r in rows)
    for r in (r for r in rows if r["arm"] == "none"):
        assert abs(r["min_horizontal_separation_m"] - r["drawn_horizontal_miss_m"]) < 1.0, r
