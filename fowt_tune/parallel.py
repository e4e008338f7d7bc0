"""Map a task function over tasks on Dask distributed, a process pool, or serially.

:func:`map_tasks` (sweeps of ``simulate``, ``batch``, the OpenFAST campaigns) runs each task
once, records a failure instead of raising, returns results in task order and, with
``result_dir``, resumes from the pickled results of an earlier call. :class:`TaskPool` keeps
one set of those workers for many calls (the generations of ``optimize``). The backend: the
user's Dask scheduler (``scheduler`` or ``$DASK_SCHEDULER_ADDRESS``), else an embedded
``LocalCluster`` when ``distributed`` is installed, else a process pool; one worker runs
serially. dask is imported only when a cluster is used.
"""

from __future__ import annotations

import os
import pickle
import time
from dataclasses import dataclass
from pathlib import Path

#: Environment variable Dask itself uses for a scheduler address.
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
#: glibc malloc settings of the embedded Dask cluster's workers (environment variables).
#: Dask's own (MALLOC_TRIM_THRESHOLD_ 65536) also fixes glibc's mmap threshold at 128 kB, so
#: every array above it is mapped afresh and page-faulted on first touch: the optimiser's
#: workers spent a third of their CPU in the kernel (17 million minor faults for 640
#: designs). Arrays up to 32 MiB (glibc's largest mmap threshold) come from the heap and
#: are reused instead. [bytes]
WORKER_MALLOC = {"MALLOC_TRIM_THRESHOLD_": 256 * 2**20, "MALLOC_MMAP_THRESHOLD_": 32 * 2**20}


@dataclass
class TaskResult:
    """The outcome of one task.

    Attributes
    ----------
    index : int
        Position in the task list.
    key : str
        The task's name (result file stem).
    ok : bool
        True when the task returned.
    value : object
        What it returned (None on failure).
    error : str
        ``ExceptionType: message`` when it raised ("" otherwise).
    wall_time : float
        Time the task took (0 when loaded from a result file). [s]
    resumed : bool
        True when the value was loaded from ``result_dir``.
    """

    index: int
    key: str
    ok: bool
    value: object = None
    error: str = ""
    wall_time: float = 0.0
    resumed: bool = False


def _call(fn, task):
    """Run one task, catching its failure: (ok, value, error, wall_time)."""
    start = time.perf_counter()
    try:
        value = fn(task)
    except Exception as exc:  # noqa: BLE001 - a task's failure is recorded, not fatal
        return False, None, f"{type(exc).__name__}: {exc}", time.perf_counter() - start
    return True, value, "", time.perf_counter() - start


def default_workers() -> int:
    """One worker per core available to this process.

    Returns
    -------
    int
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def dask_available() -> bool:
    """True when ``distributed`` can be imported.

    Returns
    -------
    bool
    """
    import importlib.util

    return importlib.util.find_spec("distributed") is not None


def _save(path: Path, value) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        pickle.dump(value, f)
    os.replace(tmp, path)


def map_tasks(fn, tasks, *, scheduler=None, workers=None, progress=None, result_dir=None,
              keys=None, backend="auto", processes=True) -> list:
    """Run ``fn(task)`` for every task, in parallel, results in task order (module docstring).

    Parameters
    ----------
    fn : callable
        Picklable function of one task.
    tasks : iterable
        Picklable task descriptions.
    scheduler : str, optional
        Dask scheduler address ``tcp://HOST:PORT`` (default ``$DASK_SCHEDULER_ADDRESS``).
    workers : int, optional
        Local workers (default: one per core); 1 runs serially.
    progress : callable, optional
        Called with each :class:`TaskResult` as it finishes (resumed ones first).
    result_dir : str or Path, optional
        Folder of per-task result files for resuming.
    keys : list of str, optional
        Names of the tasks' result files (default ``task_00000``, ...); must be unique.
    backend : str
        ``auto`` (as described), ``dask``, ``processes`` or ``serial``.
    processes : bool
        Embedded LocalCluster with worker processes (True) or threads (False).

    Returns
    -------
    list of TaskResult

    Raises
    ------
    ValueError
        Duplicate keys, an unknown backend, or ``backend="dask"`` without distributed.
    """
    tasks = list(tasks)
    n = len(tasks)
    keys = list(keys) if keys is not None else [f"task_{i:05d}" for i in range(n)]
    if len(keys) != n or len(set(keys)) != n:
        raise ValueError("map_tasks: keys must be unique, one per task")
    if backend not in ("auto", "dask", "processes", "serial"):
        raise ValueError(f"map_tasks: unknown backend {backend!r}")
    results: list = [None] * n
    folder = Path(result_dir) if result_dir is not None else None
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        for i, key in enumerate(keys):
            path = folder / f"{key}.pkl"
            if path.is_file():
                try:
                    with open(path, "rb") as f:
                        value = pickle.load(f)
                except (OSError, pickle.UnpicklingError, EOFError):
                    continue
                results[i] = TaskResult(i, key, True, value, resumed=True)
                if progress is not None:
                    progress(results[i])
    todo = [i for i in range(n) if results[i] is None]

    def finish(i, outcome):
        ok, value, error, wall = outcome
        results[i] = TaskResult(i, keys[i], ok, value, error, wall)
        if ok and folder is not None:
            _save(folder / f"{keys[i]}.pkl", value)
        if progress is not None:
            progress(results[i])

    if todo:
        with TaskPool(scheduler=scheduler, workers=min(workers or default_workers(), len(todo)),
                      backend=backend, processes=processes) as pool:
            for j, outcome in pool.completed(fn, [tasks[i] for i in todo]):
                finish(todo[j], outcome)
    return results


class TaskPool:
    """One set of workers kept for many :meth:`map` calls (an optimiser's generations).

    The backends of :func:`map_tasks` (a Dask scheduler, an embedded ``LocalCluster``, a
    process pool, or this process), started once on entering the ``with`` block instead of
    once per call; results come back in task order and a failed task raises.

    Parameters
    ----------
    scheduler : str, optional
        Dask scheduler address (default ``$DASK_SCHEDULER_ADDRESS``).
    workers : int, optional
        Local workers (default one per core); 1 (or 0) runs in this process.
    backend : str
        ``auto`` (Dask where a scheduler is given or distributed is installed, else
        processes; serial for one worker), ``dask``, ``processes`` or ``serial``.
    processes : bool
        Embedded LocalCluster with worker processes (True) or threads (False).
    """

    def __init__(self, *, scheduler=None, workers=None, backend="auto", processes=True):
        if backend not in ("auto", "dask", "processes", "serial"):
            raise ValueError(f"TaskPool: unknown backend {backend!r}")
        self.address = scheduler or os.environ.get(SCHEDULER_ENV) or None
        self.workers = default_workers() if workers is None else max(1, int(workers))
        if backend == "auto":
            if self.address:
                backend = "dask"
            elif self.workers == 1:
                backend = "serial"
            else:
                backend = "dask" if dask_available() else "processes"
        self.backend, self.processes = backend, processes
        self._client = self._cluster = self._pool = None

    def __enter__(self):
        if self.backend == "dask":
            if not dask_available():
                raise ValueError("Dask is not installed: pip install 'fowt-tune[distributed]' "
                                 "(or leave out the scheduler to use a local process pool)")
            from distributed import Client, LocalCluster

            if self.address:
                self._client = Client(self.address)
            else:
                import logging

                import dask

                # (a task's failure comes back through its result, not the workers' log)
                environ = {f"distributed.nanny.pre-spawn-environ.{k}": v
                           for k, v in WORKER_MALLOC.items()}
                with dask.config.set(environ):
                    self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                                 processes=self.processes,
                                                 dashboard_address=None,
                                                 silence_logs=logging.CRITICAL)
                self._client = Client(self._cluster)
        elif self.backend == "processes":
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        return self

    def __exit__(self, *exc):
        import logging

        # the embedded cluster's workers log their lost heartbeat while it shuts down (a
        # loaded machine): the shutdown is ours and complete, so it is not the user's news
        quiet = [logging.getLogger(n) for n in ("distributed", "tornado")]
        levels = [q.level for q in quiet]
        for q in quiet:
            q.setLevel(logging.CRITICAL)
        try:
            if self._client is not None:
                self._client.close()
            if self._cluster is not None:
                self._cluster.close()
        finally:
            for q, level in zip(quiet, levels):
                q.setLevel(level)
        if self._pool is not None:
            self._pool.shutdown()
        self._client = self._cluster = self._pool = None
        return False

    def share(self, value):
        """A handle to pass ``value`` to every task without sending it with each one.

        Dask: the value scattered to every worker once (a future the workers resolve);
        otherwise the value itself.

        Parameters
        ----------
        value : object
            Picklable.

        Returns
        -------
        object
        """
        if self._client is not None:
            return self._client.scatter(value, broadcast=True)
        return value

    @property
    def size(self) -> int:
        """Workers that run at once (1 in this process)."""
        return 1 if self.backend == "serial" else self.workers

    def map(self, fn, tasks) -> list:
        """``[fn(t) for t in tasks]`` on the pool's workers, in task order.

        Parameters
        ----------
        fn : callable
            Picklable function of one task.
        tasks : iterable
            Picklable tasks.

        Returns
        -------
        list

        Raises
        ------
        RuntimeError
            A task failed (its ``ExceptionType: message``).
        """
        tasks = list(tasks)
        done = dict(self.completed(fn, tasks)) if len(tasks) > 1 else {0: _call(fn, t)
                                                                       for t in tasks}
        outcomes = [done[i] for i in range(len(tasks))]
        for ok, _, error, _ in outcomes:
            if not ok:
                raise RuntimeError(f"a task failed: {error}")
        return [value for _, value, _, _ in outcomes]

    def completed(self, fn, tasks):
        """``(index, (ok, value, error, wall_time))`` of every task of :meth:`map`'s
        arguments, as each one finishes; a task that raised (or whose worker died) has ``ok``
        False and its ``ExceptionType: message`` as ``error``."""
        tasks = list(tasks)
        if self.backend == "serial":
            for i, t in enumerate(tasks):
                yield i, _call(fn, t)
            return
        if self._client is not None:
            from distributed import as_completed

            futures = self._client.map(_call, [fn] * len(tasks), tasks, pure=False)
            index = {fut.key: i for i, fut in enumerate(futures)}
        elif self._pool is not None:
            from concurrent.futures import as_completed

            futures = [self._pool.submit(_call, fn, t) for t in tasks]
            index = {fut: i for i, fut in enumerate(futures)}
        else:
            raise RuntimeError("TaskPool used outside its with block")
        for fut in as_completed(futures):
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. a worker that died
                outcome = (False, None, f"{type(exc).__name__}: {exc}", 0.0)
            yield index[fut.key if self._client is not None else fut], outcome
