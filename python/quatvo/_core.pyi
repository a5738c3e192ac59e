"""Type stubs of ``quatvo._core``, the native module (Rust, pyo3). Use the
package's functions (``quatvo.run``, ``quatvo.avoid``, ``quatvo.campaign``);
these are their native halves."""

from typing import Any, Callable, Optional

import numpy as np
import numpy.typing as npt

#: The most intruders one ``avoid`` decision takes.
MAX_INTRUDERS: int

class ScenarioError(ValueError):
    """A scenario that cannot be flown; ``.file`` and ``.key`` name where."""

    file: Optional[str]
    key: Optional[str]

class CampaignError(ValueError):
    """A campaign file, shard or merge that is not valid (the message names
    the key)."""

class SimulationError(RuntimeError):
    """A run that could not go on (the message names the time, s, and the
    variable)."""

def run_scenario(
    kind: str, scenario: Any, policies: Optional[dict[str, Callable[[dict[str, Any]], Any]]] = None
) -> dict[str, Any]:
    """Loads (``kind``: "path", "toml" or "dict") and flies a scenario:
    ``summary_json``, ``uavs``, ``trajectories``, ``guidance``,
    ``obstacles`` and ``protected_radius_m`` (m)."""

def validate_scenario(kind: str, scenario: Any) -> dict[str, Any]:
    """The same load as run_scenario, flying nothing."""

def read_daa(path: str) -> dict[str, Any]:
    """A .daa file's states as numpy columns in the n-frame (NED, m, m/s)."""

def write_daa(path: str, columns: dict[str, Any]) -> None:
    """Columns shaped as read_daa's (name, t_s, x_n_m … vz_n_m_s) as a
    Euclidean .daa file, written atomically."""

def write_run(kind: str, scenario: Any, dir: str, plots: bool) -> str:
    """Fly a scenario into dir as `quatvo run --out dir` does."""

class Simulation:
    """A run stepped from Python."""

    def __init__(
        self,
        kind: str,
        scenario: Any,
        policies: Optional[dict[str, Callable[[dict[str, Any]], Any]]] = None,
    ) -> None: ...
    @staticmethod
    def from_campaign(
        path: str,
        encounter: int,
        arm: str,
        policies: Optional[dict[str, Callable[[dict[str, Any]], Any]]] = None,
    ) -> tuple["Simulation", dict[str, Any]]: ...
    @property
    def obstacles(self) -> dict[str, Any]: ...
    @property
    def settings(self) -> dict[str, dict[str, Any]]: ...
    def step(self, seconds: float) -> bool: ...
    def run_until(self, t_s: float) -> bool: ...
    @property
    def time_s(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    @property
    def state(self) -> dict[str, dict[str, Any]]: ...
    def set_goal(self, uav: str, goal_n_m: list[float]) -> None: ...
    def set_avoidance(self, uav: str, enabled: bool) -> None: ...
    def summary_json(self) -> str: ...

def run_native(kind: str, scenario: Any) -> str:
    """The same load and flight, returning summary.json's text only."""

def avoid(
    p_own_n: npt.NDArray[np.float64],
    v_own_n: npt.NDArray[np.float64],
    p_intruders_n: npt.NDArray[np.float64],
    v_intruders_n: npt.NDArray[np.float64],
    protected_radius_m: npt.NDArray[np.float64],
    planes_rad: Optional[list[float]],
    alpha_max_rad: float,
    refine: bool,
    s_frame_n: Optional[npt.NDArray[np.float64]] = None,
    floor_z_n_m: Optional[float] = None,
    floor_horizon_s: float = 25.0,
) -> dict[str, Any]:
    """One avoidance decision: m, m/s, NED; planes and α_max in radians."""

def mvp(
    p_own_n: npt.NDArray[np.float64],
    v_own_n: npt.NDArray[np.float64],
    p_intruders_n: npt.NDArray[np.float64],
    v_intruders_n: npt.NDArray[np.float64],
    radius_m: npt.NDArray[np.float64],
    half_height_m: npt.NDArray[np.float64],
    look_ahead_s: float,
    margin: float,
) -> dict[str, Any]:
    """One MVP resolution: m, m/s, NED; the zones as cylinders."""

def draws(path: str, n: Optional[int]) -> dict[str, Any]:
    """The first n encounters of a campaign file as numpy columns."""

def run_shard(
    path: str,
    k: int,
    n: int,
    encounters: Optional[int],
    threads: Optional[int],
    progress: Optional[Callable[[int, int, str], Any]] = None,
    policies: Optional[dict[str, Callable[[dict[str, Any]], Any]]] = None,
    policy_sha256: Optional[dict[str, str]] = None,
) -> tuple[str, bytes, str]:
    """Shard k of n: (shard.json text, runs.parquet bytes, summary.json text)."""

def write_shard(info_json: str, parquet: bytes, out: str) -> None:
    """Writes a shard's folder as one set."""

def read_shard(dir: str) -> tuple[str, bytes, str]:
    """Reads a shard's or a campaign's folder."""

def merge_shards(shards: list[tuple[str, bytes]]) -> tuple[str, bytes, str]:
    """Merges (shard.json text, runs.parquet bytes) pairs into the whole."""

def run_airspace(
    path: str,
    out: str,
    threads: Optional[int],
    shard: Optional[tuple[int, int]],
    resume: bool,
    progress: Optional[Callable[[int, int, str], Any]] = None,
) -> str:
    """Flies an airspace file (or a shard of its cells) into its folder;
    summary.json's text."""

def merge_airspace(dirs: list[str], out: str) -> str:
    """Merges an airspace run's shards' folders into one; summary.json's
    text."""
