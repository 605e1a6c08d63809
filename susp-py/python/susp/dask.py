"""Sweeps on a dask.distributed cluster: the same call on a ``LocalCluster``, an SSH cluster or
Slurm through dask-jobqueue, and the same bits as the sweep run in one process.

Each task runs the Rust core on one thread (the cluster gives the parallelism; set
``threads_per_worker=1``). What a task computes depends only on its index range, never on the
worker or the order the tasks finish in:

- :func:`robust_sweep` splits the draws ``0..N`` of one Monte Carlo sweep into ranges of
  ``chunk``. The draws are one serial random stream of the seed; the task of the range
  ``a..b`` generates the stream up to ``b`` and keeps ``a..b``, so the joined ranges are the
  draws of ``susp.robust(N, seed=...)``, run by run.
- :func:`tune_many` tunes design ``i`` with the search seed ``seed + i``.
- :func:`compare_sweep` runs :func:`susp.compare` once per random-road seed, on the quarter,
  half or full car.

Configuration files are read here, on the client, and sent as text, so workers need no shared
file system.

>>> from distributed import Client, LocalCluster
>>> import susp.dask
>>> with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
...     sweep = susp.dask.robust_sweep(client, draws=10_000, chunk=500, spread=0.2, seed=1)
...     sweep.cell("bump", "fstsmc").summary["metrics"]["rms_body_accel_m_s2"]  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from typing import Any

import distributed

from . import _native
from ._api import (
    _SWEEP_KEYS,
    ConfigLike,
    GainsLike,
    RobustResult,
    TuneResult,
    _config_source,
    _gains_source,
    _overrides,
    _robust_args,
    _robust_result,
    _tune_args,
    _tune_native,
)
from ._api import compare as _compare

__all__ = ["compare_sweep", "robust_sweep", "tune_many"]


def _worker_address() -> str:
    try:
        return distributed.get_worker().address
    except ValueError:  # run outside a worker (e.g. a synchronous scheduler)
        return "local"


def _robust_task(args: dict[str, Any], start: int, stop: int) -> tuple[int, int, str, Any]:
    chunk = _native.robust_chunk(**args, start=start, stop=stop, threads=1)
    return start, stop, _worker_address(), chunk


def robust_sweep(
    client: distributed.Client,
    draws: int,
    chunk: int = 1000,
    spread: float = 0.2,
    seed: int = 1,
    roads: str | Iterable[str] | None = None,
    controllers: str | Iterable[str] | None = None,
    config: ConfigLike = None,
    gains: GainsLike = None,
    **overrides: Any,
) -> RobustResult:
    """The robustness sweep of :func:`susp.robust` in ranges of ``chunk`` draws over the
    workers of ``client``; the same result, bit for bit. ``result.chunks`` tells which worker
    ran which range."""
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ValueError(f"chunk must be an int >= 1, not {chunk!r}")
    args = _robust_args(
        draws, spread, seed, roads, controllers, config, gains, overrides, "robust_sweep"
    )
    # The empty range checks every input here, once, rather than in every task.
    empty = _native.robust_chunk(**args, start=0, stop=0, threads=1)
    starts = list(range(0, draws, chunk))
    stops = [min(a + chunk, draws) for a in starts]
    if not starts:
        return _robust_result([empty], 0, float(spread), seed)
    futures = client.map(_robust_task, [args] * len(starts), starts, stops, pure=False)
    done = sorted(client.gather(futures), key=lambda r: r[0])
    result = _robust_result([r[3] for r in done], draws, float(spread), seed)
    return dataclasses.replace(result, chunks=tuple((a, b, w) for a, b, w, _ in done))


def _tune_task(args: dict[str, Any]) -> TuneResult:
    result, _ = _tune_native(**args, threads=1)
    return dataclasses.replace(result, worker=_worker_address())


def tune_many(
    client: distributed.Client,
    designs: Sequence[ConfigLike],
    seed: int = 1,
    roads: str | Iterable[str] | None = None,
    gains: GainsLike = None,
    **overrides: Any,
) -> list[TuneResult]:
    """Tunes the FSTSMC gains of every design (a config each, e.g. a vehicle of its own) over
    the workers of ``client``, design ``i`` with the search seed ``seed + i`` (mod 2^64): the
    same results, in design order, as ``[susp.tune(roads, design, gains, seed=seed + i, ...)
    for i, design in enumerate(designs)]``. ``result.worker`` names the worker of each.

    ``overrides`` are those of :func:`susp.tune` but ``seed``.
    """
    if "seed" in overrides:
        raise TypeError("tune_many() takes the base seed as `seed`; design i uses seed + i")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
        raise ValueError(f"seed must be an int in [0, 2^64), not {seed!r}")
    # Every design's config is read and its arguments checked here, before any task starts.
    tasks = [
        _tune_args(
            roads, design, gains, {**overrides, "seed": (seed + i) % 2**64}, "tune_many"
        )
        for i, design in enumerate(designs)
    ]
    for args in tasks:
        _native.check(**args)
    futures = client.map(_tune_task, tasks, pure=False)
    return client.gather(futures)


def _compare_task(args: dict[str, Any], seed: int) -> tuple[int, str, Any]:
    rows = _compare_native(args, seed, threads=1)
    return seed, _worker_address(), rows


def _compare_native(args: dict[str, Any], seed: int, threads: int) -> list[dict[str, Any]]:
    return _compare(**args, road_seed=seed, threads=threads, as_frame=False)


def compare_sweep(
    client: distributed.Client,
    seeds: Sequence[int],
    roads: str | Iterable[str] | None = None,
    controllers: str | Iterable[str] | None = None,
    config: ConfigLike = None,
    gains: GainsLike = None,
    **overrides: Any,
) -> dict[int, list[dict[str, Any]]]:
    """:func:`susp.compare` once per random-road seed of ``seeds``, one task per seed over the
    workers of ``client``, on the quarter, half or full car of ``config``: ``{seed: rows}``,
    each the same rows, bit for bit, as ``susp.compare(roads, controllers, config, gains,
    road_seed=seed, as_frame=False, **overrides)`` (each task on one thread; the results do
    not depend on it). ``rows.worker`` names the worker that ran them.

    The configuration is read here (a path becomes its text) and checked before any task
    starts, so a bad key raises ``susp.ConfigError`` on the client.
    """
    if "road_seed" in overrides:
        raise TypeError("compare_sweep() takes the random road's seeds as `seeds`")
    seeds = list(seeds)
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
            raise ValueError(f"every seed must be an int in [0, 2^64), not {seed!r}")
    # the file's text travels to the workers (no shared file system needed)
    text, path = _config_source(config)
    _native.check(text, path, _overrides("compare_sweep", _SWEEP_KEYS, overrides), _gains_source(gains))
    args = {
        "roads": roads,
        "controllers": controllers,
        "config": text,
        "gains": gains,
        **overrides,
    }
    futures = client.map(_compare_task, [args] * len(seeds), seeds, pure=False)
    out: dict[int, list[dict[str, Any]]] = {}
    for seed, worker, rows in client.gather(futures):
        rows.worker = worker
        out[seed] = rows
    return out
