"""run_tasks: map a picklable function over tasks on local processes or a dask.distributed cluster.

(The lead's ``peel_ros.core.sweep.run_tasks`` did not exist when this was written; same signature, so the
two can be merged.)"""
from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed


def _bar(total: int, progress: bool, desc: str):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, dynamic_ncols=True)


def run_tasks(fn, tasks, workers: int | None = None, scheduler: str | None = None, progress: bool = True,
              desc: str = "sims") -> list:
    """[fn(t) for t in tasks], in order. workers=1 runs in-process; scheduler = a dask scheduler address
    (or a dask.distributed Client / LocalCluster object) runs on that cluster."""
    tasks = list(tasks)
    if not tasks:
        return []
    bar = _bar(len(tasks), progress, desc)
    out: list = [None] * len(tasks)
    try:
        if scheduler is not None:
            from dask.distributed import Client, as_completed as das_completed

            own = isinstance(scheduler, str)
            client = Client(scheduler) if own else (scheduler if hasattr(scheduler, "submit") else Client(scheduler))
            try:
                futs = client.map(fn, tasks, pure=False)
                index = {f.key: i for i, f in enumerate(futs)}
                for f in das_completed(futs):
                    out[index[f.key]] = f.result()
                    if bar:
                        bar.update(1)
            finally:
                if own:
                    client.close()
            return out
        workers = workers or min(len(tasks), os.cpu_count() or 1)
        if workers <= 1 or len(tasks) == 1:
            for i, t in enumerate(tasks):
                out[i] = fn(t)
                if bar:
                    bar.update(1)
            return out
        with ProcessPoolExecutor(max_workers=workers) as ex:
            futs = {ex.submit(fn, t): i for i, t in enumerate(tasks)}
            for f in as_completed(futs):
                out[futs[f]] = f.result()
                if bar:
                    bar.update(1)
        return out
    finally:
        if bar:
            bar.close()
