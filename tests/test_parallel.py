"""fowt_tune.parallel: Dask LocalCluster, a scheduler address, a process pool and serial runs
give the same results in task order; failures are recorded; finished tasks are resumed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fowt_tune.parallel import map_tasks


def damped_peak(task):
    """A deterministic task: the largest |x| of a damped oscillator integrated by RK4.

    Closed form to compare: x(t) = exp(-zeta*w*t)*cos(wd*t) for x(0)=1, x'(0)=-zeta*w
    """
    w, zeta, seed = task
    if w < 0:
        raise ValueError(f"negative frequency {w}")
    rng = np.random.default_rng(seed)
    t_end = 5.0 + rng.uniform(0.0, 1.0)
    dt = 1e-3
    n = int(t_end / dt)
    x, v = 1.0, -zeta * w

    def f(x, v):
        return v, -2 * zeta * w * v - w * w * x

    for _ in range(n):
        k1 = f(x, v)
        k2 = f(x + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1])
        k3 = f(x + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1])
        k4 = f(x + dt * k3[0], v + dt * k3[1])
        x += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    wd = w * math.sqrt(1 - zeta**2)
    exact = math.exp(-zeta * w * n * dt) * math.cos(wd * n * dt)
    return {"x_end": x, "exact": exact, "t_end": n * dt}


TASKS = [(1.0 + 0.5 * i, 0.05 + 0.02 * i, i) for i in range(6)] + [(-1.0, 0.1, 9)]


def _values(results):
    return [(r.ok, r.value, r.error) for r in results]


@pytest.fixture(scope="module")
def serial():
    return map_tasks(damped_peak, TASKS, backend="serial")


def test_serial_results_match_the_closed_form(serial):
    assert [r.index for r in serial] == list(range(len(TASKS)))
    for r in serial[:-1]:
        assert r.ok
        assert r.value["x_end"] == pytest.approx(r.value["exact"], abs=1e-9)
    bad = serial[-1]
    assert not bad.ok and bad.value is None
    assert bad.error == "ValueError: negative frequency -1.0"


def test_local_cluster_two_workers_equals_serial(serial):
    seen = []
    results = map_tasks(damped_peak, TASKS, workers=2, backend="dask", processes=False,
                        progress=seen.append)
    assert _values(results) == _values(serial)
    assert sorted(r.index for r in seen) == list(range(len(TASKS)))


def test_scheduler_address_equals_serial(serial):
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  protocol="tcp://", host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        results = map_tasks(damped_peak, TASKS, scheduler=address)
    assert _values(results) == _values(serial)


def test_scheduler_from_environment(serial, monkeypatch):
    import distributed
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  protocol="tcp://", host="127.0.0.1", dashboard_address=None) as cluster:
        monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", cluster.scheduler_address)
        results = map_tasks(damped_peak, TASKS[:3])
        seen = set(cluster.scheduler.task_prefixes)
    assert _values(results) == _values(serial[:3])
    assert seen      # the tasks went through this scheduler


def test_process_pool_equals_serial(serial):
    results = map_tasks(damped_peak, TASKS, workers=2, backend="processes")
    assert _values(results) == _values(serial)


def test_resume_skips_finished_tasks(tmp_path, serial):
    first = map_tasks(damped_peak, TASKS[:3], backend="serial", result_dir=tmp_path)
    assert not any(r.resumed for r in first)
    assert sorted(p.name for p in tmp_path.glob("*.pkl")) == [
        "task_00000.pkl", "task_00001.pkl", "task_00002.pkl"]
    again = map_tasks(damped_peak, TASKS, backend="serial", result_dir=tmp_path)
    assert [r.resumed for r in again] == [True] * 3 + [False] * 4
    assert _values(again) == _values(serial)
    # the failed task left no result file, so it is tried again next time
    assert not (tmp_path / "task_00006.pkl").exists()


def test_duplicate_keys_rejected():
    with pytest.raises(ValueError, match="unique"):
        map_tasks(damped_peak, TASKS[:2], keys=["a", "a"], backend="serial")


def _square(x):
    return x * x


def test_task_pool_maps_in_order_on_every_backend():
    from fowt_tune.parallel import TaskPool

    tasks = list(range(7))
    for backend in ("serial", "processes"):
        with TaskPool(workers=2, backend=backend) as pool:
            assert pool.map(_square, tasks) == [t * t for t in tasks]
            assert pool.share(3) == 3


def _malloc_environ(_):
    import os

    from fowt_tune.parallel import WORKER_MALLOC

    return {k: os.environ.get(k) for k in WORKER_MALLOC}


def test_dask_workers_keep_their_heap():
    """The embedded cluster's workers get WORKER_MALLOC, not Dask's 64 kB trim threshold
    (which pins glibc's mmap threshold at 128 kB: a page fault per fresh array)."""
    import pytest

    from fowt_tune.parallel import WORKER_MALLOC, TaskPool, dask_available

    if not dask_available():
        pytest.skip("distributed not installed")
    with TaskPool(workers=2, backend="dask") as pool:
        seen = pool.map(_malloc_environ, [0, 1])
    assert seen == [{k: str(v) for k, v in WORKER_MALLOC.items()}] * 2


def test_task_pool_raises_a_failed_task():
    import pytest

    from fowt_tune.parallel import TaskPool

    with TaskPool(workers=1) as pool:
        with pytest.raises(RuntimeError, match="ZeroDivisionError"):
            pool.map(lambda x: 1 / x, [1, 0])
