"""Campaign shards on a Dask cluster (``dask.distributed``).

:func:`run_campaign` maps shard k of n onto the client's workers, gathers
the shards (a :class:`quatvo.campaign.Shard` pickles: text and bytes) and
merges them on the client. Every encounter depends only on the campaign's
seed and its index, so the result is the same, byte for byte, as
``quatvo campaign FILE`` on one machine, whatever the number of shards or
workers.

The workers need quatvo installed and the campaign file and its base
scenario at the same path (a shared file system, as on a Slurm cluster).
"""

from __future__ import annotations

import os
from typing import Any, Optional

from .campaign import PathLike, Shard, merge, run_shard


def _fly_to(
    path: str, k: int, n: int, encounters: Optional[int], threads: Optional[int], folder: str
) -> str:
    """Shard k of n, written to ``folder`` on the worker; its path back."""
    run_shard(path, k, n, encounters=encounters, threads=threads).write(folder)
    return folder


def run_campaign(
    client: Any,
    file: PathLike,
    shards: int,
    *,
    out: Optional[PathLike] = None,
    encounters: Optional[int] = None,
    threads_per_shard: Optional[int] = 1,
    shard_dir: Optional[PathLike] = None,
) -> Shard:
    """Flies the campaign ``file`` as ``shards`` shards on ``client`` (a
    ``dask.distributed.Client``) and returns the merged whole, written to
    ``out`` if given.

    ``threads_per_shard``: the threads each shard flies on (1 by default:
    Dask runs one task per worker thread; None: one per core of the
    worker). ``encounters`` replaces the file's count. ``shard_dir``: a
    folder on a file system the workers share with the client; each worker
    writes its shard there (``shard_dir/<k>``, as ``quatvo campaign
    --shard k/n --out`` would) and sends back only the path, so the shards'
    rows do not pass through the scheduler (for 10⁶ encounters, about
    1 GB). The merge reads them from there.
    """
    if not isinstance(shards, int) or shards < 1:
        raise ValueError(f"`shards` must be a whole number ≥ 1, got {shards!r}")
    path = os.path.abspath(os.fspath(file))
    if shard_dir is not None:
        base = os.path.abspath(os.fspath(shard_dir))
        futures = [
            client.submit(
                _fly_to,
                path,
                k,
                shards,
                encounters,
                threads_per_shard,
                os.path.join(base, str(k)),
                pure=False,
            )
            for k in range(1, shards + 1)
        ]
        return merge(client.gather(futures), out)
    futures = [
        client.submit(
            run_shard,
            path,
            k,
            shards,
            encounters=encounters,
            threads=threads_per_shard,
            pure=False,
        )
        for k in range(1, shards + 1)
    ]
    parts = client.gather(futures)
    return merge(parts, out)


def _fly_airspace(path: str, out: str, k: int, n: int, threads: Optional[int]) -> str:
    """Shard k of n of an airspace run, written to ``out`` on the worker;
    its path back."""
    from . import airspace

    airspace.run(path, out, threads, shard=(k, n))
    return out


def run_airspace(
    client: Any,
    file: PathLike,
    shards: int,
    *,
    out: PathLike,
    shard_dir: Optional[PathLike] = None,
    threads_per_shard: Optional[int] = 1,
):
    """Flies the airspace file ``file`` as ``shards`` shards of its cells
    (one density × one arm each) on ``client`` (a
    ``dask.distributed.Client``), then merges them into ``out``: the same
    folder, byte for byte, as ``quatvo airspace FILE --out OUT``.

    An airspace's rows are streamed to files, so the shards go through a
    folder the workers share with the client: ``shard_dir`` (default
    ``<out>.shards`` beside ``out``; ``shard_dir/<k>`` per shard, kept for
    inspection). More shards than cells leave some empty, which is
    harmless. Returns the merged :class:`quatvo.airspace.AirspaceResult`.
    """
    from . import airspace

    if not isinstance(shards, int) or isinstance(shards, bool) or shards < 1:
        raise ValueError(f"`shards` must be a whole number ≥ 1, got {shards!r}")
    path = os.path.abspath(os.fspath(file))
    target = os.path.abspath(os.fspath(out))
    base = os.path.abspath(os.fspath(shard_dir)) if shard_dir is not None else target + ".shards"
    futures = [
        client.submit(
            _fly_airspace,
            path,
            os.path.join(base, str(k)),
            k,
            shards,
            threads_per_shard,
            pure=False,
        )
        for k in range(1, shards + 1)
    ]
    return airspace.merge(client.gather(futures), target)


__all__ = ["run_airspace", "run_campaign"]
