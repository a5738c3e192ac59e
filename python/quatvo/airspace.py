"""Airspaces, as ``quatvo airspace`` flies them: traffic spawned into a
sector by flows (or listed one by one), every arm on the same spawns, and
the field's counts: losses of separation and conflicts per flight hour,
the domino effect, the cost in path and time (docs/airspace.md).

:func:`run` writes the same folder, byte for byte, as the command line,
and returns an :class:`AirspaceResult` whose tables load as pyarrow tables
(``.flights(arm)``, ``.los(arm)``), with real nulls where a value does not
apply (``extra_path_m`` of a flight that did not arrive).
"""

from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass
from typing import Any, Optional, Union

from . import _core

PathLike = Union[str, "os.PathLike[str]"]


@dataclass(frozen=True)
class AirspaceResult:
    """A flown airspace: its folder and its summary."""

    out: pathlib.Path
    summary: dict[str, Any]

    def _dir(self, arm: str, rate_per_hour: Optional[float]) -> pathlib.Path:
        if rate_per_hour is None:
            if len(self.summary["densities"]) > 1:
                raise ValueError("a sweep: give rate_per_hour, one of "
                                 f"{[d['rate_per_hour'] for d in self.summary['densities']]}")
            return self.out / arm.replace(":", "-")
        return self.out / f"rate-{rate_per_hour:g}" / arm.replace(":", "-")

    def flights(self, arm: str, rate_per_hour: Optional[float] = None):
        """flights.parquet of ``arm`` (at ``rate_per_hour`` in a sweep), as
        a pyarrow table."""
        import pyarrow.parquet as pq

        return pq.read_table(self._dir(arm, rate_per_hour) / "flights.parquet")

    def los(self, arm: str, rate_per_hour: Optional[float] = None):
        """los.parquet: one row per loss of separation."""
        import pyarrow.parquet as pq

        return pq.read_table(self._dir(arm, rate_per_hour) / "los.parquet")


def run(path: PathLike, out: PathLike, threads: Optional[int] = None) -> AirspaceResult:
    """Flies the airspace file ``path`` into the folder ``out`` (replaced
    as one set) on ``threads`` threads (default one per core; the result is
    the same for any). Ctrl-C stops it and writes nothing.

    Raises :class:`quatvo.CampaignError` naming the file, the key and the
    problem for bad input."""
    text = _core.run_airspace(os.fspath(path), os.fspath(out), threads)
    return AirspaceResult(pathlib.Path(out), json.loads(text))
