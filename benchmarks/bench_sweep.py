"""Sweep throughput on Dask: tasks per second with 1 and 2 local workers, and the overhead.

A task is one seed of ``hold_and_press --quick`` (its ``run_seed``, the unit of every
sweep). Reported: the task's own time run in this process (the baseline), the sweep's
tasks per second on a LocalCluster of 1 and of 2 single-threaded worker processes
(cluster start-up excluded: it is timed apart), the scaling from 1 to 2 workers, and the
per-task overhead of the cluster (scheduling, the record's transfer and its fsynced
write) against the bare task. Wall-clock medians; the machine's other load shows in
them, so read the ratios.

Batched tasks: ``otoole2010 --quick`` seeds per second in this process, one seed per
task (its scalar ``run_seed``) against batches of several seeds (``run_batch``: every
case one array batch over the batch's seeds), and the batch size from which batching
pays.

Run ``python benchmarks/bench_sweep.py [--quick]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from distributed import Client, LocalCluster

from interact.sweep import (
    SweepStore,
    SweepTask,
    run_batch_task,
    run_task,
    sweep_batches,
    sweep_tasks,
)


def bare_task_seconds(repeats: int) -> float:
    """Median wall time of one task run in this process (s)."""
    samples = []
    for seed in range(repeats):
        started = time.perf_counter()
        run_task(SweepTask("hold_and_press", seed, (), True))
        samples.append(time.perf_counter() - started)
    return statistics.median(samples)


def cluster_rate(workers: int, tasks: int) -> tuple[float, float]:
    """Return (tasks/s on a LocalCluster of ``workers``, its start-up time in s)."""
    started = time.perf_counter()
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = Client(cluster)
    client.run(run_task, SweepTask("hold_and_press", 999, (), True))  # warm every worker
    startup = time.perf_counter() - started
    with tempfile.TemporaryDirectory() as folder:
        store = SweepStore(folder)
        todo = sweep_tasks("hold_and_press", list(range(tasks)), {}, True)
        from distributed import as_completed

        started = time.perf_counter()
        for future in as_completed([client.submit(run_task, t, pure=False) for t in todo]):
            store.append(future.result())
        rate = tasks / (time.perf_counter() - started)
    client.close()
    cluster.close()
    return rate, startup


def batched_seeds_per_second(sizes: tuple[int, ...]) -> dict[int, float]:
    """otoole2010 --quick seeds/s in-process: size 1 is the scalar task, larger a batch."""
    rates = {}
    for size in sizes:
        tasks = sweep_tasks("otoole2010", list(range(size)), {}, True)
        started = time.perf_counter()
        if size == 1:
            run_task(tasks[0])
        else:
            (batch,) = sweep_batches(tasks, size)
            run_batch_task(batch)
        rates[size] = size / (time.perf_counter() - started)
    return rates


def main() -> int:
    """Print the table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer tasks")
    quick = parser.parse_args().quick
    tasks = 6 if quick else 16
    bare = bare_task_seconds(3)
    print(f"one task in-process: {bare:.2f} s  ({1 / bare:.2f} task/s, the baseline)")
    rates = {}
    for workers in (1, 2):
        rate, startup = cluster_rate(workers, tasks)
        rates[workers] = rate
        overhead = 1.0 / rate * workers - bare
        print(
            f"{workers} worker(s): {rate:.2f} task/s over {tasks} tasks "
            f"(start-up {startup:.1f} s; per task {1000 * overhead:+.0f} ms against the bare run)"
        )
    print(f"scaling 1 -> 2 workers: {rates[2] / rates[1]:.2f}x")
    batched = batched_seeds_per_second((1, 10) if quick else (1, 10, 50, 200))
    scalar = batched[1]
    for size, rate in batched.items():
        kind = "one seed per task (scalar)" if size == 1 else f"a batch of {size} seeds"
        print(f"otoole2010 --quick, {kind}: {rate:.3f} seed/s ({rate / scalar:.2f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
