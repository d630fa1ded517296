"""Where the runs of a table build execute: in the calling thread, or in a process pool whose
workers die with their parent.

:func:`default_executor` is a spawn process pool (:class:`WorkerPool`): each worker fixes its
numba thread count and polls its parent, exiting when the parent is gone (a SIGKILL to the
parent leaves no worker holding its pipes); inside a ``with`` block in the main thread,
SIGTERM exits with status 143 after the workers are killed.  :class:`SerialExecutor` runs each
call at once.  :func:`unguarded_main_script` tells whether a process pool can be started from
the running ``__main__`` at all.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import sys
import threading
import time


class SerialExecutor(cf.Executor):
    """An executor that runs each call at once, in the calling thread (debugging, one core)."""

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - an executor hands any error to its future; KeyboardInterrupt goes up
            future.set_exception(exc)
        return future


#: Seconds between a pool worker's checks that the process that started it still runs.
PARENT_POLL_SECONDS = 0.25


def _exit_with_parent(parent: int, interval: float = PARENT_POLL_SECONDS) -> threading.Thread:
    """Start a daemon thread that ends this process (``os._exit``) once ``parent`` is no longer
    its parent: the parent died, even by SIGKILL, and the process was re-parented.

    A polling thread rather than Linux's ``PR_SET_PDEATHSIG``: that signal fires when the
    *thread* that started the worker ends, and a pool starts its workers from whichever thread
    submits, so a pool shared between threads would lose workers while its process lives.
    """

    def watch():
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(1)

    thread = threading.Thread(target=watch, name="aero.executors: exit with the parent", daemon=True)
    thread.start()
    return thread


def _init_worker(numba_threads: int, parent: int | None = None) -> None:
    """Process-pool initializer: the worker exits when process ``parent`` dies
    (:func:`_exit_with_parent`), and runs one numba thread (two workers on two cores)."""
    if parent is not None:
        _exit_with_parent(parent)
    import numba

    numba.set_num_threads(min(int(numba_threads), numba.config.NUMBA_NUM_THREADS))


def _sigterm_exits():
    """Make SIGTERM raise ``SystemExit(128 + SIGTERM)`` in this (main) thread, or call the
    Python handler that was there; returns what :func:`_restore_sigterm` puts back, or None
    where nothing was changed (not the main thread, SIGTERM ignored, or a handler not set
    from Python)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = signal.getsignal(signal.SIGTERM)
    if previous is None or previous == signal.SIG_IGN:
        return None

    def handler(signum, frame):
        if callable(previous):
            previous(signum, frame)
        else:
            raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, handler)
    return handler, previous


def _restore_sigterm(installed) -> None:
    if installed is not None and signal.getsignal(signal.SIGTERM) is installed[0]:
        signal.signal(signal.SIGTERM, installed[1])


class WorkerPool(cf.ProcessPoolExecutor):
    """The process pool of :func:`default_executor`: its workers never outlive this process.

    Each worker exits within ``PARENT_POLL_SECONDS`` of the death of the process that made the
    pool, however it died (SIGKILL included).  Used as a context manager (``with``), in the
    main thread: SIGTERM exits the process with status 128 + 15 (``SystemExit``, so
    ``finally`` blocks run) or calls the Python handler that was there, which is put back on
    leaving the block; and leaving the block on an exception (that one, Ctrl-C, a failed run)
    kills the workers instead of waiting for the runs in flight, whose results would be thrown
    away.
    """

    _sigterm = None

    def __enter__(self):
        self._sigterm = _sigterm_exits()
        return self

    def __exit__(self, kind, value, traceback):
        try:
            if kind is not None:
                self.kill_workers()
            self.shutdown(wait=True, cancel_futures=kind is not None)
        finally:
            _restore_sigterm(self._sigterm)
            self._sigterm = None
        return False

    def kill_workers(self) -> None:
        """Kill the worker processes now: the runs in flight are lost, the pool is broken."""
        for process in list((getattr(self, "_processes", None) or {}).values()):
            if process.is_alive():
                process.kill()


def default_executor(workers: int | None = None, numba_threads: int = 1) -> WorkerPool:
    """A local process pool: ``workers`` processes (default: all cores), 'spawn' start method.

    'spawn', not 'fork': forking after numba's threaded kernels have run kills workers with GNU
    OpenMP (docs/traps.md).  Each worker runs ``numba_threads`` numba threads, and exits when
    this process dies; in a ``with`` block SIGTERM stops the pool and the process
    (:class:`WorkerPool`).
    As with any spawn pool, a script that uses it must guard its entry point with
    ``if __name__ == "__main__":``; :func:`build_tables` builds in-process instead of starting
    one for a script that does not (:func:`unguarded_main_script`).
    """
    workers = (os.cpu_count() or 1) if workers is None else workers
    return WorkerPool(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_init_worker,
        initargs=(numba_threads, os.getpid()),
    )


def unguarded_main_script() -> str | None:
    """The path of the running ``__main__`` script if a spawn pool would re-run it in every
    worker: a script file with no top-level ``if __name__ == "__main__":`` block.  None for a
    guarded script, an interactive session, a notebook or ``python -c`` (nothing to re-run)."""
    import ast

    path = getattr(sys.modules.get("__main__"), "__file__", None)
    if not path or not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read(), filename=path)
    except (OSError, SyntaxError, UnicodeDecodeError, ValueError):
        return None
    for node in tree.body:
        if isinstance(node, ast.If) and "__name__" in ast.unparse(node.test) and "__main__" in ast.unparse(node.test):
            return None
    return path
