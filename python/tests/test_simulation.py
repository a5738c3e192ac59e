"""quatvo.Simulation against the whole run: stepped in any chunks, a run
ends with the command line's summary.json, bit for bit; the state it
shows is the trajectory the run records."""

from __future__ import annotations

import json

import numpy as np
import pytest

import quatvo
from conftest import SCENARIOS, run_cli

SIM1 = SCENARIOS / "paper" / "sim1.toml"


def test_a_run_stepped_in_chunks_ends_with_the_command_lines_summary(quatvo_bin, tmp_path):
    run_cli(quatvo_bin, "run", str(SIM1), "--out", str(tmp_path / "cli"), "--no-plots")
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for chunk in (0.37, 5.0, 1000.0):
        s = quatvo.Simulation(SIM1)
        while not s.step(chunk):
            pass
        assert s.finished
        assert s.summary() == want, chunk
    two = quatvo.Simulation(SIM1)
    assert not two.run_until(10.0) and 10.0 <= two.time_s < 10.0 + 1e-3
    assert not two.run_until(5.0), "an earlier time is no step"
    assert two.time_s < 10.0 + 1e-3
    two.run_until(1e6)
    assert two.summary() == want


def test_state_is_the_recorded_trajectory_at_that_time():
    r = quatvo.run(SIM1)
    s = quatvo.Simulation(SIM1)
    s.run_until(12.0)
    (name,) = s.state
    st = s.state[name]
    t = r.trajectory["t_s"]
    k = int(np.argmin(np.abs(t - s.time_s)))
    assert abs(t[k] - s.time_s) < 1e-9, "a recorded sample at this time"
    assert np.allclose(st["p_n_m"], [r.trajectory[c][k] for c in ("x_n_m", "y_n_m", "z_n_m")], atol=1e-9)
    assert abs(np.linalg.norm(st["q_nb"]) - 1.0) < 1e-12


def test_bad_steps_name_the_argument():
    s = quatvo.Simulation(SIM1)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="`seconds`"):
            s.step(bad)
    with pytest.raises(ValueError, match="`t_s`"):
        s.run_until(float("nan"))
