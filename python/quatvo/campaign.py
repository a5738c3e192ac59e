"""Encounter campaigns and their shards, as ``quatvo campaign`` flies them.

A :class:`Shard` is a campaign's encounters ``[start, end)`` flown in
memory: its ``shard.json`` text, its ``runs.parquet`` bytes and its
``summary.json`` text. It pickles, so it can come back from another
process or a cluster worker, and :func:`merge` joins shards of one
campaign, in any order, into the whole. Folders are written by the same
code as the command line's, so ``run_shard(f, 1, 1).write(d)`` holds the
same bytes as ``quatvo campaign f --out d``.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import json
import operator
import os
import pathlib
import tomllib
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Optional, Union

from . import _core, _frames

PathLike = Union[str, "os.PathLike[str]"]


@dataclass(frozen=True)
class Shard:
    """A flown shard (or a whole campaign: shard 1 of 1, or a merge).

    It pickles, so it can come back from another process or a cluster worker.

    Attributes
    ----------
    info_json : str
        shard.json's text: the campaign file, the provenance, the range.
    parquet : bytes
        runs.parquet's bytes.
    summary_json : str
        summary.json's text.
    """

    info_json: str
    parquet: bytes
    summary_json: str

    @property
    def summary(self) -> dict[str, Any]:
        """summary.json: per arm the losses of separation, their rate with
        its Wilson 95 % interval, the risk ratio against ``none`` with its
        exact conditional interval, and the extra flight time (s)."""
        return json.loads(self.summary_json)

    @property
    def info(self) -> dict[str, Any]:
        """shard.json: the campaign file's text, the provenance (``digest``:
        SHA-256 of every input, ``quatvo_version``, ``inputs``), the
        encounter count and this shard's ``range`` ([start, end))."""
        return json.loads(self.info_json)

    def write(self, out: PathLike) -> None:
        """Write the folder as one set.

        Parameters
        ----------
        out : str or os.PathLike
            runs.parquet, summary.json, summary.md with its plots, and shard.json.
        """
        _core.write_shard(self.info_json, self.parquet, os.fspath(out))

    def rows(self) -> Any:
        """The rows, one per encounter and arm.

        Returns
        -------
        pyarrow.Table
            Nulls where a value does not apply (needs pyarrow).
        """
        import io

        import pyarrow.parquet as pq

        return pq.read_table(io.BytesIO(self.parquet))

    def to_arrow(self) -> Any:
        """The rows as a ``pyarrow.Table`` (:meth:`rows`).

        Returns
        -------
        pyarrow.Table
            Nulls where a value does not apply (a failed encounter's outcomes, an
            unavoidable encounter's margin).
        """
        return self.rows()

    def __arrow_c_stream__(self, requested_schema: Any = None) -> Any:
        """The Arrow PyCapsule interface: the rows as an Arrow C stream, so
        ``polars.DataFrame(shard)`` or ``duckdb`` takes them without a copy.

        Parameters
        ----------
        requested_schema : PyCapsule, optional
            As the interface defines it.

        Returns
        -------
        PyCapsule
        """
        return self.rows().__arrow_c_stream__(requested_schema)

    def to_pandas(self) -> Any:
        """The rows as a pandas DataFrame that keeps the nulls.

        Returns
        -------
        pandas.DataFrame
        """
        return _frames.to_pandas(self.rows())

    def to_polars(self) -> Any:
        """The rows as a polars DataFrame.

        Returns
        -------
        polars.DataFrame
        """
        return _frames.to_polars(self.rows())


def _check_progress(progress: Any) -> None:
    """A progress argument is None or callable."""
    if progress is not None and not callable(progress):
        raise TypeError(f"`progress` must be callable as progress(done, total, what), got {progress!r}")


def _count(name: str, v: Any) -> int:
    """``v`` as a whole number (operator.index: never a float silently
    truncated) that fits the native side's 64 bits; the ranges themselves
    are checked where they are defined."""
    i = operator.index(v)
    if not -(2**63) <= i < 2**63:
        raise _core.CampaignError(f"`{name}` is out of range, got {i}")
    return i


PREFIX = "python:"


def _policy_of(arm: str) -> tuple[Callable[..., Any], str]:
    """The callable an arm ``python:<module>:<function>`` names, and the
    SHA-256 of its module's source file (of its own source if the module
    has no file): what the campaign's digest records of the code."""
    _, module, function = arm.split(":", 2)
    try:
        f = getattr(importlib.import_module(module), function)
    except (ImportError, AttributeError) as e:
        raise _core.CampaignError(f"`arms`: `{arm}` names no importable function: {e}") from e
    if not callable(f):
        raise _core.CampaignError(f"`arms`: `{arm}` is not callable")
    try:
        source = pathlib.Path(inspect.getsourcefile(f) or "").read_bytes()
    except (TypeError, OSError):
        try:
            source = inspect.getsource(f).encode()
        except (TypeError, OSError):
            source = repr(f).encode()
    return f, hashlib.sha256(source).hexdigest()


def _policies(file: PathLike) -> tuple[Optional[dict[str, Any]], Optional[dict[str, str]]]:
    """The Python policies of the campaign file's ``python:`` arms (None if
    it has none, or if the file cannot be read here: the native side then
    names the problem)."""
    try:
        with open(os.fspath(file), "rb") as fh:
            arms = tomllib.load(fh).get("arms", [])
    except (OSError, tomllib.TOMLDecodeError):
        return None, None
    named = [a for a in arms if isinstance(a, str) and a.startswith(PREFIX) and a.count(":") == 2]
    if not named:
        return None, None
    found = {a: _policy_of(a) for a in named}
    return {a: f for a, (f, _) in found.items()}, {a: h for a, (_, h) in found.items()}


def run_shard(
    file: PathLike,
    k: int = 1,
    n: int = 1,
    *,
    encounters: Optional[int] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int, str], Any]] = None,
) -> Shard:
    """Fly shard ``k`` of ``n`` of a campaign file, in memory.

    The shard is encounters ``[(k−1)·N/n, k·N/n)`` of the campaign's N. An
    arm ``python:<module>:<function>`` flies the base's ``all-threats``
    decision with the velocity ``module.function(ctx)`` returns while the mode
    is on (the policy of :func:`quatvo.run`), with the same statistics as
    every arm; the module is imported here (it must be on ``sys.path``), and
    the SHA-256 of its source file joins the campaign's digest.

    Parameters
    ----------
    file : str or os.PathLike
        The campaign file.
    k, n : int
        The shard, 1 ≤ k ≤ n.
    encounters : int, optional
        Replaces the file's count.
    threads : int, optional
        Worker threads, 1 to 1024; default one per core. The result is the
        same for any.
    progress : callable, optional
        ``progress(done, total, what)``, called about every 50 ms and once at
        the end, from the calling thread; an exception it raises stops the
        flight and is raised here. With tqdm: ``bar = tqdm(total=n);
        progress=lambda d, t, _: bar.update(d - bar.n)``.

    Returns
    -------
    Shard

    Raises
    ------
    CampaignError
        Naming the key for a bad file or argument, or a ``python:`` arm that
        names no importable function.
    KeyboardInterrupt
        On Ctrl-C (no further encounter starts). An exception raised by a
        Python policy stops the campaign and is raised as it is.
    """
    _check_progress(progress)
    policies, sha = _policies(file)
    info, parquet, summary = _core.run_shard(
        os.fspath(file),
        _count("k", k),
        _count("n", n),
        None if encounters is None else _count("encounters", encounters),
        None if threads is None else _count("threads", threads),
        progress,
        policies,
        sha,
    )
    return Shard(info, bytes(parquet), summary)


def draws(file: PathLike, n: Optional[int] = None) -> dict[str, Any]:
    """The first encounters of a campaign file, without flying them.

    Drawn, or from its table. Written as CSV (without ``noise_seed``), the
    columns are a table a campaign can fly (``encounters = "table.csv"``).
    These are first draws: one whose intruder would start within d_safe is
    drawn again when it is flown (runs.parquet's ``redraws``).

    Parameters
    ----------
    file : str or os.PathLike
        The campaign file.
    n : int, optional
        How many; all by default.

    Returns
    -------
    dict of numpy.ndarray
        ``id``, ``time_to_cpa_s``, ``horizontal_miss_m``, ``side``,
        ``vertical_miss_m``, ``approach_angle_deg``, ``intruder_speed_m_s``,
        ``intruder_climb_m_s``, the first intruder's manoeuvre
        (``intruder_turn_rate_deg_s``, signed, positive to the right;
        ``intruder_climb_change_m_s``; ``manoeuvre_before_cpa_s``, 0 for
        none) and ``noise_seed``; ``pandas.DataFrame(draws(f, 100))`` is a
        dataframe. A campaign of several intruders gives the first one's.

    Raises
    ------
    CampaignError
        Naming the key for a bad file or ``n``.
    """
    return _core.draws(os.fspath(file), None if n is None else _count("n", n))


def read(folder: PathLike) -> Shard:
    """Read a shard's or a campaign's folder.

    Parameters
    ----------
    folder : str or os.PathLike
        As ``quatvo campaign`` or :meth:`Shard.write` wrote it.

    Returns
    -------
    Shard

    Raises
    ------
    CampaignError
        For a folder that is not a shard's, naming the file.
    """
    info, parquet, summary = _core.read_shard(os.fspath(folder))
    return Shard(info, bytes(parquet), summary)


def merge(shards: Iterable[Union[Shard, PathLike]], out: Optional[PathLike] = None) -> Shard:
    """Merge shards of one campaign, in any order, into the whole.

    Parameters
    ----------
    shards : iterable of Shard or path
        ``Shard`` objects or their folders.
    out : str or os.PathLike, optional
        Where to write the whole.

    Returns
    -------
    Shard
        The same bytes as the campaign flown whole.

    Raises
    ------
    CampaignError
        When they are of different campaigns or do not cover the encounters
        once each.
    """
    parts = [s if isinstance(s, Shard) else read(s) for s in shards]
    info, parquet, summary = _core.merge_shards([(s.info_json, s.parquet) for s in parts])
    whole = Shard(info, bytes(parquet), summary)
    if out is not None:
        whole.write(out)
    return whole


def run(
    file: PathLike,
    out: Optional[PathLike] = None,
    *,
    encounters: Optional[int] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int, str], Any]] = None,
) -> Shard:
    """Fly a whole campaign on this machine.

    Parameters
    ----------
    file : str or os.PathLike
        The campaign file.
    out : str or os.PathLike, optional
        The folder to write (runs.parquet, summary.json, summary.md and its
        plots, shard.json), as ``quatvo campaign FILE --out OUT`` writes it.
    encounters : int, optional
        Replaces the file's count.
    threads : int, optional
        As in :func:`run_shard`.
    progress : callable, optional
        ``progress(done, total, what)``, called about every 50 ms and once at
        the end, from the calling thread; an exception it raises stops the
        flight and is raised here. With tqdm: ``bar = tqdm(total=n);
        progress=lambda d, t, _: bar.update(d - bar.n)``.

    Returns
    -------
    Shard

    Raises
    ------
    CampaignError, KeyboardInterrupt
        As :func:`run_shard`.
    """
    whole = run_shard(file, 1, 1, encounters=encounters, threads=threads, progress=progress)
    if out is not None:
        whole.write(out)
    return whole


__all__ = ["Shard", "draws", "merge", "read", "run", "run_shard"]
