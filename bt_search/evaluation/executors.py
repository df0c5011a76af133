"""Executors f(b) runs on: anything with the ``concurrent.futures.Executor`` interface.

- ``serial``: in this process (``None``: the evaluator calls the worker function directly);
- ``process`` (default): a local pool of worker processes (pebble) that kills and replaces
  a worker whose evaluation runs past the timeout, and replaces one that dies;
- ``dask``: ``distributed.Client.get_executor(pure=False)``; with no address a local
  cluster on the loopback address, shut down at the end (extra ``bt-search[dask]``);
- ``ray``: a thin adapter over ``ObjectRef.future()``; with no address a local Ray started
  with ``num_cpus=workers`` (extra ``bt-search[ray]``).

Work travels as text (the task spec JSON and the tree text), so nothing of the user's is
pickled. Results are consumed in submission order by the evaluator, so every executor gives
the same search.

Timeouts: ``process`` kills a hung worker itself. On Dask and Ray the evaluator stops
waiting and calls :func:`cancel`: Ray kills the worker running the task
(``ray.cancel(force=True)``) and starts another; Dask releases the task, so a queued one
never starts, but cannot interrupt one already running (it finishes in the background and
its result is dropped). ``serial`` cannot stop an evaluation, so it refuses a timeout.
"""

from __future__ import annotations

import contextlib
import os
import weakref
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future
from typing import Any

from bt_search.errors import UserInputError

EXECUTORS = ("serial", "process", "dask", "ray")


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else (os.cpu_count() or 1))


def _ignore_interrupts() -> None:
    """Workers leave Ctrl-C to the parent, which stops at an evaluation boundary."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


class PebbleExecutor(Executor):
    """A process pool whose tasks have a timeout: a hung task's worker is killed and
    replaced, and its future raises ``TimeoutError``; a dead worker is replaced too."""

    enforces_timeout = True

    def __init__(self, workers: int, timeout: float | None = None):
        import pebble

        self._pool = pebble.ProcessPool(max_workers=workers, initializer=_ignore_interrupts)
        self._timeout = timeout
        self._shut = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        fut: Future[Any] = self._pool.schedule(fn, args=args, kwargs=kwargs,
                                               timeout=self._timeout)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Wait for the tasks, or (``cancel_futures`` or not ``wait``) kill the workers at
        once; a second call does nothing."""
        if self._shut:
            return
        self._shut = True
        if cancel_futures or not wait:
            self._pool.stop()
        else:
            self._pool.close()
        self._pool.join()


class RayExecutor(Executor):
    """``concurrent.futures`` on Ray: each submit is a remote task, its ``.future()``."""

    def __init__(self, address: str | None, workers: int):
        ray = _import_extra("ray", "ray")
        self._ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                         _node_ip_address="127.0.0.1")
        self._remote: dict[Callable[..., Any], Any] = {}
        self._refs: weakref.WeakKeyDictionary[Future[Any], Any] = weakref.WeakKeyDictionary()

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._ray.remote(fn)
            self._remote[fn] = remote
        ref = remote.remote(*args, **kwargs)
        fut: Future[Any] = ref.future()
        self._refs[fut] = ref
        return fut

    def cancel(self, future: Future[Any]) -> None:
        """Stop the task behind ``future``, killing its worker if it is running."""
        ref = self._refs.pop(future, None)
        if ref is not None and not future.done():
            self._ray.cancel(ref, force=True)
        future.cancel()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if self._own:
            self._ray.shutdown()


def cancel(executor: Executor, future: Future[Any]) -> None:
    """Stop the work behind ``future`` (an evaluation given up on), so that its worker is
    free for the next one: the executor's own ``cancel(future)`` if it has one, else
    ``future.cancel()`` (which on Dask releases the task on the cluster)."""
    stop = getattr(executor, "cancel", None)
    if callable(stop):
        stop(future)
    else:
        future.cancel()


def _import_extra(module: str, extra: str) -> Any:
    try:
        return __import__(module)
    except ImportError:
        raise UserInputError(f"executor {extra!r} needs the optional dependency: "
                             f"pip install 'bt-search[{extra}]'") from None


def check_executor(kind: str, timeout: float | None = None) -> None:
    """Refuse an unknown executor, or a timeout the executor cannot enforce (``serial``);
    call it before writing anything, :func:`make_executor` calls it too."""
    if kind not in EXECUTORS:
        raise UserInputError(f"unknown executor {kind!r}; allowed: "
                             f"{', '.join(EXECUTORS)}")
    if kind == "serial" and timeout is not None:
        raise UserInputError(
            f"executor 'serial' cannot stop an evaluation, so it cannot enforce the timeout of "
            f"{timeout:g} s (learning.evaluation_timeout_s): use executor 'process' (also with "
            "one worker), or drop the timeout")


@contextlib.contextmanager
def make_executor(kind: str = "process", workers: int | None = None,
                  address: str | None = None,
                  timeout: float | None = None) -> Iterator[Executor | None]:
    """The executor named ``kind`` for the duration of a ``with`` block.

    ``timeout`` (seconds per evaluation) is refused for ``serial``, which cannot stop one.
    """
    check_executor(kind, timeout)
    workers = workers or default_workers()
    if kind == "serial" or (kind == "process" and workers == 1 and timeout is None):
        yield None
        return
    if kind == "process":
        pool = PebbleExecutor(workers, timeout)
        try:
            yield pool
        finally:
            pool.shutdown(wait=False, cancel_futures=True)
        return
    if kind == "dask":
        distributed = _import_extra("distributed", "dask")
        if address:
            client = distributed.Client(address)
            cluster = None
        else:
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                               processes=True, host="127.0.0.1",
                                               dashboard_address=None)
            client = distributed.Client(cluster)
        try:
            yield client.get_executor(pure=False)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return
    ray_pool = RayExecutor(address, workers)
    try:
        yield ray_pool
    finally:
        ray_pool.shutdown()
