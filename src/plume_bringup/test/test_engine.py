"""The Dask sweep engine against a real scheduler and two workers on 127.0.0.1.

One fixture starts ``dask scheduler`` and two ``dask worker`` processes (no nanny, so a PID is
the worker itself) and ends them by PID. The sweeps' rows must equal the in-process rows
(timing columns aside), a worker killed mid-sweep must lose no run, and a resumed sweep must
run only the missing runs.
"""

import json
import os
import signal
import subprocess
import sys

import pytest

from plume_bringup import sweep
from plume_bringup.engine import dask_engine, failed_row
from plume_bringup.sweep import Cell, run_sweep
from plume_bringup.testing import wait_until

#: 2 s of sim time in the tunnel: a run costs well under a second
SHORT = {'duration': 2.0}
VARYING = ('wall_s', 'cpu_s')


def _cells(seeds=range(10)):
    return [Cell('line3/right', 'table18_1_line3', {**SHORT, 'start.recipe': 'right'},
                 tuple(seeds), {'formation': 'line3'}),
            Cell('line3/left', 'table18_1_line3', {**SHORT, 'start.recipe': 'left'},
                 tuple(seeds), {'formation': 'line3'})]


def _rows(path):
    return {rid: {k: v for k, v in row.items() if k not in VARYING}
            for rid, row in sweep.latest_rows(path).items()}


@pytest.fixture
def cluster(tmp_path, ros_env):
    """A scheduler and two workers on loopback; yields (address, worker processes)."""
    env = dict(ros_env)
    env['DASK_DISTRIBUTED__WORKER__DAEMON'] = 'False'
    scheduler_file = tmp_path / 'scheduler.json'
    dask = [sys.executable, '-m', 'dask']
    logs = [open(tmp_path / f'{name}.log', 'wb') for name in ('scheduler', 'w1', 'w2')]
    procs = [subprocess.Popen([*dask, 'scheduler', '--host', '127.0.0.1', '--port', '0',
                               '--no-dashboard', '--scheduler-file', str(scheduler_file)],
                              env=env, stdout=logs[0], stderr=subprocess.STDOUT,
                              start_new_session=True)]
    try:
        wait_until(scheduler_file.exists, 60, 'the scheduler file')
        address = json.loads(scheduler_file.read_text())['address']
        assert address.startswith('tcp://127.0.0.1:'), address
        for log in logs[1:]:
            procs.append(subprocess.Popen(
                [*dask, 'worker', '--scheduler-file', str(scheduler_file), '--nthreads', '1',
                 '--no-nanny', '--no-dashboard', '--host', '127.0.0.1'],
                env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True))
        from distributed import Client
        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address, procs[1:]
    finally:
        for proc in reversed(procs):
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGTERM)
        for proc in procs:
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        for log in logs:
            log.close()


def test_scheduler_rows_equal_in_process_rows_and_resume_only_missing(tmp_path, cluster):
    address, _ = cluster
    local, remote = tmp_path / 'local.csv', tmp_path / 'remote.csv'
    assert run_sweep(_cells(), local, workers=1, progress=False)['ran'] == 20
    # half the runs first, then the whole sweep: only the missing half runs again
    first = run_sweep(_cells(range(5)), remote, progress=False, scheduler=address)
    assert first == {'total': 10, 'skipped': 0, 'ran': 10, 'failed': 0}
    second = run_sweep(_cells(), remote, progress=False, scheduler=address)
    assert second == {'total': 20, 'skipped': 10, 'ran': 10, 'failed': 0}
    assert len(sweep.read_rows(remote)) == 20
    assert _rows(local) == _rows(remote)
    meta = json.loads(sweep.meta_path(remote).read_text())
    assert meta['invocations'][-1]['engine'] == address


def test_killed_worker_loses_no_run(tmp_path, cluster):
    address, workers = cluster
    out = tmp_path / 'killed.csv'
    cells = [Cell('slow', 'table18_1_line3', {'duration': 6.0, 'start.recipe': 'right'},
                  tuple(range(10)))]
    killed = []

    def kill_after_first_rows(jobs, workers_, nice, scheduler):
        for i, row in enumerate(dask_engine(jobs, workers_, nice, scheduler)):
            if i == 1 and not killed:
                os.kill(workers[0].pid, signal.SIGKILL)
                killed.append(workers[0].pid)
            yield row

    counts = run_sweep(cells, out, progress=False, scheduler=address,
                       engine=kill_after_first_rows)
    assert killed and workers[0].wait(timeout=10) == -signal.SIGKILL
    assert counts == {'total': 10, 'skipped': 0, 'ran': 10, 'failed': 0}
    with out.open() as f:
        ids = [line.split(',', 1)[0] for line in f.read().splitlines()[1:]]
    assert sorted(ids) == sorted(cells[0].run_ids())          # each run exactly once


def test_local_cluster_rows_equal_in_process_rows(tmp_path):
    cells = _cells(range(3))
    one, two = tmp_path / 'one.csv', tmp_path / 'two.csv'
    assert run_sweep(cells, one, workers=1, progress=False)['ran'] == 6
    assert run_sweep(cells, two, workers=2, progress=False)['ran'] == 6
    assert _rows(one) == _rows(two)
    assert json.loads(sweep.meta_path(two).read_text())['invocations'][-1]['engine'] == \
        'local dask, 2 workers'


def test_a_run_that_raises_is_a_failed_row_with_its_traceback(tmp_path, capsys):
    out = tmp_path / 'bad.csv'
    bad = Cell('bad', 'table18_1_line3', {**SHORT, 'world.overrides.no_such_key': 1.0}, (0, 1))
    counts = run_sweep([bad], out, workers=1, progress=True)
    assert counts['failed'] == 2
    err = capsys.readouterr().err
    assert '2 failed run(s)' in err and 'bad/s0' in err and 'no_such_key' in err
    assert 'Traceback' in err or 'File "' in err
    meta = json.loads(sweep.meta_path(out).read_text())
    failures = meta['invocations'][-1]['failures']
    assert [f['run_id'] for f in failures] == ['bad/s0', 'bad/s1']
    assert 'no_such_key' in failures[0]['traceback']


def test_failed_row_of_a_task_that_died():
    job = {'run_id': 'c/s4', 'cell': 'c', 'mission': 'm', 'labels': {'formation': 'x'}}
    try:
        raise RuntimeError('worker lost')
    except RuntimeError as error:
        row = failed_row(job, error)
    assert row['seed'] == 4 and row['formation'] == 'x'
    assert row['error'] == 'RuntimeError: worker lost' and 'worker lost' in row['traceback']
