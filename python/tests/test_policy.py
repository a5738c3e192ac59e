"""Avoidance written in Python: a callable as the decision, in runs,
stepped simulations and campaign arms; and Ctrl-C in long single runs.

The oracle for the policy plumbing is the built-in ``fixed:45`` arm: a
Python reimplementation of its choice from the method's description
(``fixed_plane_policy.py``, whose one quatvo call is the geometry's
``quatvo.avoid``) must fly the same flight, bit for bit."""

from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.compute as pc
import pytest

import quatvo
from conftest import SCENARIOS, interrupt_after, run_cli

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import fixed_plane_policy  # noqa: E402

BASE = SCENARIOS / "campaigns" / "base-head-on.toml"
#: The columns that say which plane the VO chose: a policy's decision
#: records none.
PLANE_COLUMNS = {"plane_delta_deg", "plane_alpha_deg", "fig5_case", "selection_source"}


def _encounter() -> dict:
    """The campaign base with an offset, climbing intruder (an avoidance
    with a banked turn, so the s-frame is not the wings-level one)."""
    s = tomllib.loads(BASE.read_text())
    s["obstacles"][0]["position_n_m"] = [1800.0, 30.0, -80.0]
    s["obstacles"][0]["velocity_n_m_s"] = [-20.0, 3.0, 1.0]
    return s


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.ma.getdata(a), np.ma.getdata(b)) and np.array_equal(
            np.ma.getmaskarray(a), np.ma.getmaskarray(b)
        )
    return list(a) == list(b)


def test_a_python_fixed_45_policy_flies_the_built_in_fixed_plane_bit_for_bit(monkeypatch):
    monkeypatch.chdir(BASE.parent)
    s = _encounter()
    fixed = copy.deepcopy(s)
    fixed["avoidance"]["plane_mode"] = "fixed"
    fixed["avoidance"]["fixed_plane_deg"] = 45.0
    calls = []

    def policy(ctx):
        calls.append(ctx)
        return fixed_plane_policy.fixed_45(ctx)

    built_in = quatvo.run(fixed)
    ours = quatvo.run(s, policy=policy)
    assert len(calls) > 10, "the policy decided while the mode was on"
    # In a bank the body's s-frame is not the wings-level one (y_s leaves
    # the horizontal): the frame a policy is given is the one that flew.
    assert max(abs(c["s_frame_n"][1][2]) for c in calls) > 0.05, "some decisions were made in a bank"
    assert built_in.summary == ours.summary
    for k, v in built_in.trajectory.items():
        if k not in PLANE_COLUMNS:
            assert _same(v, ours.trajectory[k]), k
    c = calls[0]
    assert c["s_frame_n"].shape == (3, 3) and c["p_intruders_n"].shape[1] == 3
    assert np.allclose(c["s_frame_n"] @ c["s_frame_n"].T, np.eye(3), atol=1e-12)


def test_a_stepped_simulation_with_a_policy_ends_as_the_whole_run(monkeypatch):
    monkeypatch.chdir(BASE.parent)
    s = _encounter()
    whole = quatvo.run(s, policy=fixed_plane_policy.fixed_45)
    sim = quatvo.Simulation(s, policy={"uav1": fixed_plane_policy.fixed_45})
    while not sim.step(0.37):
        pass
    assert sim.summary() == whole.summary


def test_a_python_policy_arm_gives_the_built_in_fixed_45_rows(tmp_path, monkeypatch):
    """40 encounters of the example campaign's geometry: every column of
    the Python arm's rows equals the built-in fixed:45 arm's."""
    (tmp_path / BASE.name).write_text(BASE.read_text())
    text = (SCENARIOS / "campaigns" / "example.toml").read_text()
    text = text.replace("encounters = 200", "encounters = 40")
    arms = '["none", "fixed:45", "python:fixed_plane_policy:fixed_45"]'
    text = "\n".join(f"arms = {arms}" if l.startswith("arms =") else l for l in text.splitlines())
    (tmp_path / "c.toml").write_text(text)
    shard = quatvo.campaign.run(tmp_path / "c.toml", threads=2)
    t = shard.rows()
    a = t.filter(pc.equal(t["arm"], "fixed:45")).drop_columns(["arm"])
    b = t.filter(pc.equal(t["arm"], "python:fixed_plane_policy:fixed_45")).drop_columns(["arm"])
    assert a.num_rows == 40 and a.equals(b)
    assert shard.summary["arms"]["python:fixed_plane_policy:fixed_45"]["los"] == (
        shard.summary["arms"]["fixed:45"]["los"]
    )
    roles = [(f["role"], f["path"]) for f in shard.info["inputs"]]
    assert ("policy", "python:fixed_plane_policy:fixed_45") in roles, "the code is in the digest"


def test_the_command_line_refuses_a_python_arm_naming_it(tmp_path, quatvo_bin):
    (tmp_path / BASE.name).write_text(BASE.read_text())
    text = (SCENARIOS / "campaigns" / "example.toml").read_text()
    text = "\n".join('arms = ["none", "python:m:f"]' if l.startswith("arms =") else l for l in text.splitlines())
    (tmp_path / "c.toml").write_text(text)
    with pytest.raises(subprocess.CalledProcessError) as e:
        run_cli(quatvo_bin, "campaign", str(tmp_path / "c.toml"), "--out", str(tmp_path / "out"))
    assert "`arms`" in e.value.stderr and "python:m:f" in e.value.stderr
    assert not (tmp_path / "out").exists()


def test_a_policy_that_fails_or_returns_nonsense_is_raised(monkeypatch):
    monkeypatch.chdir(BASE.parent)
    s = _encounter()

    def boom(ctx):
        raise RuntimeError("policy broke")

    with pytest.raises(RuntimeError, match="policy broke"):
        quatvo.run(s, policy=boom)
    with pytest.raises(ValueError, match="3 finite numbers"):
        quatvo.run(s, policy=lambda ctx: [1.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="`policy`"):
        quatvo.run(s, policy={"nobody": boom})
    printed = copy.deepcopy(s)
    printed["avoidance"]["decision"] = "most-urgent"
    with pytest.raises(ValueError, match="most-urgent"):
        quatvo.run(printed, policy=boom)


def test_a_campaign_whose_policy_fails_stops_and_raises(tmp_path):
    (tmp_path / BASE.name).write_text(BASE.read_text())
    (tmp_path / "broken.py").write_text("def policy(ctx):\n    raise RuntimeError('arm broke')\n")
    text = (SCENARIOS / "campaigns" / "example.toml").read_text()
    text = "\n".join('arms = ["none", "python:broken:policy"]' if l.startswith("arms =") else l for l in text.splitlines())
    (tmp_path / "c.toml").write_text(text)
    sys.path.insert(0, str(tmp_path))
    try:
        with pytest.raises(RuntimeError, match="arm broke"):
            quatvo.campaign.run(tmp_path / "c.toml", encounters=50, threads=2)
        with pytest.raises(quatvo.CampaignError, match="python:nowhere:f"):
            bad = text.replace("python:broken:policy", "python:nowhere:f")
            (tmp_path / "d.toml").write_text(bad)
            quatvo.campaign.run(tmp_path / "d.toml", encounters=2)
    finally:
        sys.path.remove(str(tmp_path))


LONG = """
import quatvo, sys, tomllib
s = tomllib.load(open({base!r}, "rb"))
s["time"]["duration_s"] = 20000.0
s["time"]["record_interval_s"] = 50.0
s["goal"]["position_n_m"] = [1.0e6, 0.0, -100.0]
s["obstacles"] = []
print("started", flush=True)
{call}
"""


@pytest.mark.parametrize(
    "call",
    ["quatvo.run(s)", "quatvo.Simulation(s).run_until(20000.0)"],
    ids=["run", "Simulation.run_until"],
)
def test_ctrl_c_stops_a_long_run_within_a_second(tmp_path, call):
    """A single 20,000 s flight (about 5 s here) gets SIGINT 1.5 s in and
    raises KeyboardInterrupt within a second."""
    script = LONG.format(base=str(BASE), call=call)
    err, waited = interrupt_after(script, BASE.parent, 1.5)
    assert "KeyboardInterrupt" in err, err[-2000:]
    assert waited < 1.0, f"{waited:.2f} s"


def _arc_encounter(horizontal: bool) -> dict:
    """The campaign base with a head-on intruder (40 m/s, due south, level)
    that at t = 15 s turns through 20° by a fly-by arc at 6°/s: to the
    right (west) if ``horizontal``, else up into a 20° climb."""
    s = tomllib.loads(BASE.read_text())
    g, leg_s = np.radians(20.0), 65.0
    sideways = 40.0 * np.sin(g) * leg_s
    east, up = (-sideways, 0.0) if horizontal else (0.0, sideways)
    end = [1800.0 - 40.0 * np.cos(g) * leg_s, east, -100.0 - up]
    s["obstacles"][0] = {
        "waypoints_s_m": [
            [0.0, 2400.0, 0.0, -100.0],
            [15.0, 1800.0, 0.0, -100.0],
            [15.0 + leg_s, *end],
        ],
        "turn_rate_deg_s": 6.0,
    }
    return s


@pytest.mark.parametrize("horizontal", [True, False])
def test_a_policy_is_given_the_track_turn_rate_and_climb_change_of_a_constant_rate_arc(monkeypatch, horizontal):
    """Oracle: the intruder's own script, a fly-by arc at ω = 6°/s at 40 m/s
    between two straight legs. Over any baseline inside the arc the heading
    turns at exactly ω; the climb rate V·sin γ changes, by the mean value
    theorem, at V·ω·cos γ* for some γ* in [0°, 20°]. Off the arc both are 0."""
    monkeypatch.chdir(BASE.parent)
    seen = []

    def policy(ctx):
        seen.append((ctx["turn_rate_rad_s"].copy(), ctx["climb_accel_m_s2"].copy()))
        return fixed_plane_policy.fixed_45(ctx)

    quatvo.run(_arc_encounter(horizontal), policy=policy)
    turns = np.concatenate([t for t, _ in seen])
    climbs = np.concatenate([c for _, c in seen])
    assert len(seen) > 20 and all(len(t) == len(c) for t, c in seen)
    omega, v = np.radians(6.0), 40.0
    if horizontal:
        assert abs(turns.max() - omega) < 1e-6 * omega and turns.min() >= 0.0
        assert turns.max() <= omega * (1 + 1e-9) and np.all(climbs == 0.0)
        assert np.count_nonzero(turns == 0.0) > 10, "straight before and after the arc"
    else:
        top = climbs.max()
        assert v * omega * np.cos(np.radians(20.0)) <= top <= v * omega * (1 + 1e-9), top
        assert climbs.min() >= 0.0 and np.all(np.abs(turns) < 1e-9)
        assert np.count_nonzero(climbs == 0.0) > 10, "level before the arc, steady after it"
