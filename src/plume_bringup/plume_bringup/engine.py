"""The sweep engine: runs of a sweep as Dask tasks, on this machine or on any Dask cluster.

:func:`dask_engine` maps jobs (one run of a cell each, see :func:`plume_bringup.sweep.execute`)
to rows, yielding each row as its run finishes:

- ``scheduler=None`` and ``workers > 1``: a ``distributed.LocalCluster`` of ``workers``
  single-threaded worker processes on 127.0.0.1 (no dashboard), started for the sweep and
  closed after it;
- ``scheduler='tcp://HOST:PORT'`` (or the environment variable :data:`SCHEDULER_ENV`): the
  same tasks on an existing cluster (``dask scheduler`` and ``dask worker`` on the machines
  of a pool, or dask-jobqueue on SLURM/PBS; docs/sweeps.md). Every worker needs this
  workspace installed (the same commit): a task is a call of ``execute`` by reference;
- ``workers <= 1`` and no scheduler: in this process, one run after the other (debugging,
  and the reference the tests compare the engines with).

A task's key carries its run id. The seed of a run comes from the run id only, so a row does
not depend on the engine, the number of workers or which worker ran it. When a worker dies
mid-run the scheduler runs the task again elsewhere (up to ``distributed``'s
``allowed-failures``); a run that still fails, or whose ``execute`` raised, comes back as a
failed row with its error and traceback, never dropped. Workers run headless missions only:
``execute`` never imports rclpy, so no DDS participant exists on a worker.
"""

from __future__ import annotations

import logging
import os
import traceback
import uuid
from typing import Any, Callable, Dict, Iterator, Mapping, Optional, Sequence

from distributed.diagnostics.plugin import WorkerPlugin

#: environment variable naming a Dask scheduler (``tcp://HOST:PORT``) for every sweep
SCHEDULER_ENV = 'PLUME_DASK_SCHEDULER'

Job = Mapping[str, Any]
Row = Dict[str, Any]


def scheduler_address(scheduler: Optional[str] = None) -> Optional[str]:
    """Return ``scheduler``, else :data:`SCHEDULER_ENV` from the environment, else None."""
    return scheduler or os.environ.get(SCHEDULER_ENV) or None


def failed_row(job: Job, error: BaseException) -> Row:
    """Return the row of a run whose task failed outside ``execute`` (e.g. a killed worker)."""
    from plume_bringup.sweep import seed_of
    row: Row = {'run_id': job['run_id'], 'cell': job['cell'], 'mission': job['mission'],
                'error': f'{type(error).__name__}: {error}'.replace('\n', ' ')[:400],
                'traceback': ''.join(traceback.format_exception(error))}
    try:
        row['seed'] = seed_of(job['run_id'])
    except ValueError:
        pass
    row.update(job.get('labels') or {})
    return row


class NiceWorker(WorkerPlugin):
    """Worker plugin: lower the priority of every worker process by ``increment``.

    A sweep shares the machine with its user; on a dedicated cluster pass ``nice=0``.
    """

    name = 'plume-nice'

    def __init__(self, increment: int) -> None:
        self.increment = int(increment)

    def setup(self, worker: Any) -> None:
        """Renice the worker's process (once per process; failures are harmless)."""
        if self.increment <= 0 or os.environ.get('PLUME_WORKER_NICED'):
            return
        try:
            os.nice(self.increment)
            os.environ['PLUME_WORKER_NICED'] = '1'
        except OSError:
            pass

    def teardown(self, worker: Any) -> None:
        """Nothing to undo."""


def dask_engine(jobs: Sequence[Job], workers: int = 2, nice: int = 10,
                scheduler: Optional[str] = None,
                execute_fn: Optional[Callable[[Job], Row]] = None) -> Iterator[Row]:
    """Yield the row of every job as it finishes (any order).

    Parameters
    ----------
    jobs : sequence of mapping
        The runs (``run_id``, ``cell``, ``mission``, ``overrides``, ``labels``, ``tracks``).
    workers : int
        Local worker processes (ignored with a scheduler; ``<= 1``: in this process).
    nice : int
        Niceness increment of the worker processes.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running Dask scheduler (default :data:`SCHEDULER_ENV`).
    execute_fn : callable, optional
        The job function (default :func:`plume_bringup.sweep.execute`); importable by the
        workers.
    """
    if execute_fn is None:
        from plume_bringup.sweep import execute as execute_fn
    address = scheduler_address(scheduler)
    if address is None and workers <= 1:
        for job in jobs:
            try:
                yield execute_fn(job)
            except Exception as error:  # noqa: BLE001 - a run that raises is a failed row
                yield failed_row(job, error)
        return
    if not jobs:
        return
    from distributed import Client, LocalCluster, as_completed
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               host='127.0.0.1', dashboard_address=None,
                               silence_logs=logging.ERROR)
        client = Client(cluster)
    else:
        client = Client(address, timeout=30)
    try:
        client.register_plugin(NiceWorker(nice))
        token = uuid.uuid4().hex[:8]
        futures = {}
        for job in jobs:
            future = client.submit(execute_fn, job, key=f'run {job["run_id"]} {token}',
                                   pure=False)
            futures[future.key] = (future, job)
        for future in as_completed([f for f, _ in futures.values()]):
            job = futures[future.key][1]
            try:
                row = future.result()
            except Exception as error:  # noqa: BLE001 - KilledWorker, lost data ...
                row = failed_row(job, error)
            future.release()
            yield row
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
