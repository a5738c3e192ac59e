"""``quatvo.Simulation``: a run stepped from Python, as BlueSky's users
step theirs (``bs.sim.step()``). The same stepper and metrics as
:func:`quatvo.run`, so a run stepped in any chunks ends with the same
summary, bit for bit."""

from __future__ import annotations

import json
from typing import Any

from . import _core
from ._run import Scenario, _source


class Simulation:
    """A scenario's simulation at t = 0, stepped on demand.

    ``scenario`` is what :func:`quatvo.run` takes: a path, TOML text or a
    dict. :meth:`step` and :meth:`run_until` advance it by whole plant
    steps; :attr:`state` is every UAV's true state now; :meth:`summary` is
    summary.json's keys for the run so far. Raises
    :class:`quatvo.ScenarioError` naming the key for a scenario that cannot
    be flown.
    """

    def __init__(self, scenario: Scenario) -> None:
        kind, text = _source(scenario)
        self._sim = _core.Simulation(kind, text)

    def step(self, seconds: float) -> bool:
        """Fly ``seconds`` more (at least; whole plant steps), or to the
        run's end. Returns whether the run has ended."""
        return self._sim.step(float(seconds))

    def run_until(self, t_s: float) -> bool:
        """Fly until the time is at least ``t_s`` s, or to the run's end.
        Returns whether the run has ended."""
        return self._sim.run_until(float(t_s))

    @property
    def time_s(self) -> float:
        """The simulated time, s."""
        return self._sim.time_s

    @property
    def finished(self) -> bool:
        """Whether every UAV arrived or the duration ran out."""
        return self._sim.finished

    @property
    def state(self) -> dict[str, dict[str, Any]]:
        """Every flying UAV's true state, by name: ``p_n_m``, ``v_n_m_s``
        (NED) and ``q_nb`` (scalar first), numpy arrays."""
        return dict(self._sim.state)

    def summary(self) -> dict[str, Any]:
        """summary.json's keys for the run so far."""
        return json.loads(self._sim.summary_json())

    def __repr__(self) -> str:
        return f"Simulation(time_s={self.time_s:.3f}, finished={self.finished})"


__all__ = ["Simulation"]
