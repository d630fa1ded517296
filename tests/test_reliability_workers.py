"""The default process pool's workers never outlive the process that started them.

A real ``python -m aero.build`` (the paper's 3 x 3 grid on the default lattice, about a minute
on two cores) is started with its output on pipes and, once its two workers are computing (the
first run is in the cache), killed by SIGKILL, SIGTERM or SIGINT.  Within ``DEADLINE`` seconds
no child may be left (workers, multiprocessing's resource tracker) and both pipes must reach
end of file, which is what a caller waiting for the output (``subprocess.run``, a CI step)
needs.  Each case takes 5 to 10 s.  Linux only: children are found through /proc.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from aero.build import default_executor, load_record

ROOT = Path(__file__).resolve().parents[1]
#: Seconds the workers and the pipes get after the kill (they take about 0.3 s).
DEADLINE = 10.0
#: Seconds the build gets to start its workers and finish a first run (about 4 s).
START = 40.0
BUILD = [
    sys.executable,
    "-m",
    "aero.build",
    "--sigma-deg",
    "20",
    "25",
    "30",
    "--psi-deg",
    "0",
    "5",
    "10",
    "--workers",
    "2",
    "--no-progress",
]

linux = pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="finds child processes through /proc (Linux)")
main_thread = pytest.mark.skipif(
    threading.current_thread() is not threading.main_thread(), reason="signal handlers are set in the main thread only"
)


def _children(pid: int) -> list[int]:
    kids = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as fh:
                kids += [int(k) for k in fh.read().split()]
    except (FileNotFoundError, ProcessLookupError):
        pass
    return kids


def _alive(pid: int) -> bool:
    """Running, as opposed to gone or a zombie (dead, waiting for a parent to reap it)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False


def _cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return fh.read().replace(b"\0", b" ").decode(errors="replace")
    except (FileNotFoundError, ProcessLookupError):
        return "<gone>"


class _Drain:
    """Reads a pipe to its end in a thread; ``done`` is set at end of file."""

    def __init__(self, pipe):
        self.data, self.done = b"", threading.Event()
        threading.Thread(target=self._read, args=(pipe,), daemon=True).start()

    def _read(self, pipe):
        self.data = pipe.read()
        self.done.set()


@linux
@pytest.mark.parametrize(
    "sig, status",
    [(signal.SIGKILL, -signal.SIGKILL), (signal.SIGTERM, 128 + signal.SIGTERM), (signal.SIGINT, -signal.SIGINT)],
)
def test_a_killed_build_leaves_no_process_and_closes_its_pipes(tmp_path, sig, status):
    if sig == signal.SIGINT and signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        pytest.skip("SIGINT is ignored here, so the build would ignore it too")
    cache = tmp_path / "cache"
    proc = subprocess.Popen(
        BUILD + ["--cache-dir", str(cache), "--out", str(tmp_path / "t.npz")],
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    out, err = _Drain(proc.stdout), _Drain(proc.stderr)
    seen = set()
    try:
        deadline = time.monotonic() + START
        while time.monotonic() < deadline and proc.poll() is None:
            kids = _children(proc.pid)
            seen.update(kids)
            workers = [k for k in kids if "spawn_main" in _cmdline(k)]
            if len(workers) == 2 and any(cache.glob("run-*.npz")):
                break
            time.sleep(0.05)
        else:
            pytest.fail(
                f"the build did not get two workers computing within {START:g} s (exit status "
                f"{proc.poll()}): {err.data[-2000:].decode(errors='replace')}"
            )
        seen.update(_children(proc.pid))
        killed = time.monotonic()
        os.kill(proc.pid, sig)
        proc.wait(DEADLINE)
        while time.monotonic() - killed < DEADLINE and (
            any(_alive(k) for k in seen) or not out.done.is_set() or not err.done.is_set()
        ):
            time.sleep(0.05)
        left = {k: _cmdline(k) for k in seen if _alive(k)}
        assert not left, f"still running {time.monotonic() - killed:.1f} s after {sig.name}: {left}"
        assert out.done.is_set() and err.done.is_set(), (
            f"the build's pipes are still open {DEADLINE:g} s after {sig.name}"
        )
        assert proc.returncode == status, err.data[-2000:].decode(errors="replace")
        # what was stored is whole, so a rerun resumes from it; no temporary file is left behind
        entries = sorted(cache.glob("run-*.npz"))
        assert entries
        for entry in entries:
            record, why = load_record(cache, entry.stem.removeprefix("run-"))
            assert record is not None, (entry, why)
        if sig != signal.SIGKILL:
            assert not list(cache.glob(".tmp-*")), "an interrupted write was left in the cache"
    finally:
        for pid in [proc.pid, *seen]:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        proc.wait(5)


def test_leaving_the_pool_on_an_error_kills_the_runs_in_flight_instead_of_waiting():
    """An abort (an exception, Ctrl-C, SIGTERM) throws away the runs in flight, so the pool's
    ``with`` block does not wait for them: a 60 s call ends at once."""
    start = time.monotonic()
    with pytest.raises(RuntimeError, match="abort"), default_executor(1) as pool:
        future = pool.submit(time.sleep, 60)
        cf.wait([future], timeout=2.0)  # let the worker start and take the call
        raise RuntimeError("abort")
    assert time.monotonic() - start < 20.0
    assert future.done()


@main_thread
def test_the_pool_restores_the_sigterm_handler_and_calls_one_that_was_set():
    """In its ``with`` block the pool owns SIGTERM: a Python handler that was there is called on
    SIGTERM (the pool keeps running if it returns) and put back afterwards; an ignored SIGTERM
    stays ignored."""
    calls = []

    def handler(signum, frame):
        calls.append(signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        with default_executor(1) as pool:
            assert signal.getsignal(signal.SIGTERM) is not handler
            os.kill(os.getpid(), signal.SIGTERM)
            assert pool.submit(abs, -3).result(timeout=60) == 3
        assert calls == [signal.SIGTERM]
        assert signal.getsignal(signal.SIGTERM) is handler
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        with default_executor(1):
            assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, previous)


@main_thread
@pytest.mark.skipif(os.name != "posix", reason="sends itself SIGTERM (POSIX)")
def test_sigterm_in_the_pool_exits_with_status_143_after_the_finally_blocks(tmp_path):
    """With the default SIGTERM action, SIGTERM inside the block is SystemExit(143): the
    ``finally`` blocks run (here one writes a file) and the process exits 128 + 15."""
    marker = tmp_path / "finally-ran"
    script = (
        "import os, signal, time\n"
        "from aero.build import default_executor\n"
        "if __name__ == '__main__':\n"
        "    try:\n"
        "        with default_executor(1) as pool:\n"
        "            os.kill(os.getpid(), signal.SIGTERM)\n"
        "            time.sleep(30)\n"
        "    finally:\n"
        f"        open({str(marker)!r}, 'w').close()\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr.decode(errors="replace")
    assert marker.exists()
