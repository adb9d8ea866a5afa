"""The process pool of ``robowalk batch``: workers forked from a preloaded server, and that die with the batch.

A worker forks from a clean, single-threaded fork server that imported the package once (:data:`PRELOAD`),
so it starts without ~2 s of imports. It ends when the batch process ends, however it ends
(:func:`_init_worker`: ``PR_SET_PDEATHSIG`` on Linux and a watchdog thread everywhere); an interrupted batch
terminates its workers instead of waiting for their trials (:func:`terminate_workers`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import sys
import time

from ..io.report_dir import pid_alive

__all__ = ["PRELOAD", "WATCHDOG_INTERVAL_S", "process_pool", "terminate_workers"]


#: Modules the fork server imports once, so that every worker starts with them (multiprocessing ignores a
#: name that fails to import: ``tests/test_layout.py`` imports each).
PRELOAD = ["pinocchio", "robowalk_pin.pipeline.trial", "robowalk_pin.dynamics.comparison",
           "robowalk_pin.report.files", "robowalk_pin.pipeline.batch", "robowalk_pin.pipeline._preload"]


def process_pool(max_workers: int, initializer=None, initargs: tuple = ()) -> cf.Executor:
    """A process pool whose workers fork from a clean, single-threaded server that has imported the package.

    The ``forkserver`` start method never forks the (possibly multi-threaded) parent; with the heavy
    imports preloaded (Pinocchio, the toolkit) a worker starts without paying ~2 s of imports. Where
    forkserver is unavailable, spawn is used. ``initializer(*initargs)``, if given, runs in each worker after
    its own set-up (a streamed trial loads its models there once per worker).
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # one BLAS thread per worker:
        os.environ.setdefault(var, "1")  # the workers are the parallelism (no oversubscribed cores)
    try:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
    except ValueError:
        ctx = multiprocessing.get_context("spawn")
    return cf.ProcessPoolExecutor(max_workers=max_workers, mp_context=ctx, initializer=_init_worker,
                                  initargs=(os.getpid(), initializer, tuple(initargs)))


#: How often a worker checks that the batch that started it is alive [s].
WATCHDOG_INTERVAL_S = 0.5


def _init_worker(batch_pid: int, then=None, args: tuple = ()) -> None:
    """Worker initializer: the worker ends when the batch process ends, however it ends.

    A worker's parent is the fork server (itself a child of the batch, which exits when the batch's end
    of its pipe closes). On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` kills the worker when its parent
    dies; on every system a daemon thread checks every :data:`WATCHDOG_INTERVAL_S` seconds that the batch
    process ``batch_pid`` and the worker's parent are still there, and ends the worker (``os._exit``)
    when one is gone. So a SIGKILLed batch leaves no worker computing a trial nobody will collect.
    """
    import threading

    parent = os.getppid()
    _set_parent_death_signal()

    def watch() -> None:
        while True:
            time.sleep(WATCHDOG_INTERVAL_S)
            if os.getppid() != parent or not pid_alive(batch_pid):
                os._exit(1)

    threading.Thread(target=watch, name="robowalk-batch-watchdog", daemon=True).start()
    if then is not None:
        then(*args)


def _set_parent_death_signal() -> None:
    """Linux: have the kernel SIGKILL this process when its parent dies (best effort; no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    with contextlib.suppress(OSError, AttributeError):
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)


def terminate_workers(pool: cf.Executor) -> None:
    """SIGTERM the worker processes of a :class:`~concurrent.futures.ProcessPoolExecutor` (others: nothing).

    Without it an interrupted batch would wait at exit for every running trial to finish (the executor's
    exit hook joins its workers); a killed trial leaves no marker, so a re-run redoes it.
    """
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()
