"""Building ``aero.Tables`` from VLM runs of the characteristic motions: the build and its command line.

:func:`build_tables` plans the runs of a (sigma, psi) grid (``aero.characteristic``), takes
what it can from a run cache (:mod:`aero.cache`), executes the rest through a
``concurrent.futures.Executor`` (by default a local process pool, :mod:`aero.executors`),
stores each finished run in the cache on completion, and extracts the Eq. (1) terms into
:class:`aero.Tables`.

Determinism: a run depends only on its inputs (vlm's kernels give bitwise the same results
whatever the thread count, and each run's numba thread count is fixed anyway), records travel
unchanged through pickling and the cache's ``.npz`` files, and the extraction runs in the
calling process in grid order.  So the same inputs give bitwise identical tables whichever
executor ran the runs and whatever came from the cache.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import itertools
import math
import os
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import vlm
from vlm import _checks
from vlm.simulate import validated_range_warning

from .characteristic import UNSETTLED_WINDOW, CharacteristicMotions, CharacteristicRun, RunRecord, plan_runs
from .extraction import extract_terms, summarize_diagnostics
from .cache import (  # noqa: F401  (the cache's names stay importable from aero.build)
    CACHE_ENV,
    CACHE_SCHEMA,
    _entry_path,
    _wing_identity,
    code_fingerprint,
    default_cache_dir,
    load_record,
    run_key,
    store_record,
)
from .executors import (  # noqa: F401  (likewise the executors')
    PARENT_POLL_SECONDS,
    SerialExecutor,
    WorkerPool,
    default_executor,
    unguarded_main_script,
)
from .tables import Tables, angle_grid


# ---------------------------------------------------------------------------- errors, events
class RunDivergedError(vlm.VLMDivergenceError):
    """A characteristic run diverged: names the run (motion, grid point) and vlm's message.

    Subclass of ``vlm.VLMDivergenceError``; ``run`` is the run's description, ``step`` and
    ``quantity`` are vlm's.
    """

    def __init__(self, run: str, step: int, quantity: str, message: str):
        RuntimeError.__init__(self, f"{run}: {message}")
        self.run, self.step, self.quantity, self.message = run, step, quantity, message

    def __reduce__(self):
        return type(self), (self.run, self.step, self.quantity, self.message)


@dataclass(frozen=True)
class RunEvent:
    """What the ``on_run`` hook of :func:`build_tables` is told after each run is available.

    Attributes
    ----------
    run : CharacteristicRun
    source : {"cache", "computed"}
    seconds : float or None
        Wall time of the VLM run in its worker (None for cached runs).
    done, total : int
        Runs available so far (this one included) and in the build.
    record : RunRecord
        The run's histories (times, chords travelled, coefficients).
    """

    run: CharacteristicRun
    source: str
    seconds: float | None
    done: int
    total: int
    record: RunRecord


@dataclass(frozen=True)
class _Failure:
    """A run's divergence, sent back from the worker (vlm's exception does not unpickle)."""

    step: int
    quantity: str
    message: str


def _execute(
    wing: vlm.Wing,
    run: CharacteristicRun,
    options: vlm.SolverOptions,
    separation: bool,
    speed: float,
    numba_threads: int | None,
):
    """Worker side of one run: (RunRecord or _Failure, seconds)."""
    previous = None
    if numba_threads is not None:
        import numba

        # numba's thread count is per calling thread: set it for this run and put it back, so a
        # thread-based executor or the caller's own thread keeps its setting.
        previous = numba.get_num_threads()
        numba.set_num_threads(min(int(numba_threads), numba.config.NUMBA_NUM_THREADS))
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():  # the build warns once for its whole grid (_validate)
            warnings.simplefilter("ignore", vlm.OutsideValidatedRangeWarning)
            result = vlm.simulate(
                wing,
                run.motion,
                travel=run.travel,
                separation=separation,
                speed=speed,
                options=options,
                steady_tolerance=run.steady_tolerance,
                max_travel=run.max_travel,
            )
        outcome = RunRecord.from_result(result)
    except vlm.VLMDivergenceError as exc:
        outcome = _Failure(int(exc.step), str(exc.quantity), str(exc))
    finally:
        if previous is not None:
            numba.set_num_threads(previous)
    return outcome, time.perf_counter() - start


# ---------------------------------------------------------------------------- validation
def _validate(
    wing, sigma, psi, executor, motions, options, separation, speed, workers, numba_threads, cache_dir, on_run
):
    if not isinstance(wing, vlm.Wing):
        raise TypeError(f"wing must be a vlm.Wing (from vlm.delta_wing, ...), got {type(wing).__name__}")
    sigma, psi = angle_grid("sigma", sigma, strict=True), angle_grid("psi", psi, strict=True)
    if executor is not None and not isinstance(executor, cf.Executor):
        raise TypeError(
            f"executor must be a concurrent.futures.Executor (or None for a local process pool), "
            f"got {type(executor).__name__}"
        )
    motions = CharacteristicMotions() if motions is None else motions
    if not isinstance(motions, CharacteristicMotions):
        raise TypeError(f"motions must be an aero.CharacteristicMotions, got {type(motions).__name__}")
    options = vlm.SolverOptions() if options is None else options
    if not isinstance(options, vlm.SolverOptions):
        raise TypeError(f"options must be a vlm.SolverOptions, got {type(options).__name__}")
    _checks.flag("separation", separation)
    _checks.positive("speed", speed, " of m/s")
    for name, v in (("workers", workers), ("numba_threads", numba_threads)):
        if v is not None:
            _checks.integer(f"{name} (or None)", v, 1)
    if on_run is not None and not callable(on_run):
        raise TypeError(f"on_run must be a callable taking an aero.build.RunEvent, got {on_run!r}")
    if cache_dir is not None and not isinstance(cache_dir, (str, os.PathLike)):
        raise TypeError(f"cache_dir must be a folder path, None or False, got {cache_dir!r}")
    if cache_dir is not None and Path(cache_dir).exists() and not Path(cache_dir).is_dir():
        raise ValueError(f"cache_dir must be a directory (created if missing), got the file {os.fspath(cache_dir)!r}")
    worst = float(np.max(np.abs(sigma))) + motions.pitch_amplitude
    if worst >= np.pi / 2:
        raise ValueError(f"sigma grid with the pitch amplitude reaches |sigma| = {worst:.6g} rad >= pi/2")
    validated_range_warning(worst, "this table build (the sigma grid with the pitch amplitude)")
    return sigma, psi, motions, options, bool(separation), float(speed)


# ---------------------------------------------------------------------------- the build
def build_tables(
    wing: vlm.Wing,
    sigma,
    psi,
    executor: cf.Executor | None = None,
    *,
    motions: CharacteristicMotions | None = None,
    options: vlm.SolverOptions | None = None,
    separation: bool = True,
    speed: float = 1.0,
    cache_dir=None,
    progress: bool = True,
    workers: int | None = None,
    numba_threads: int | None = 1,
    enforce_parity: bool = True,
    on_run: Callable[[RunEvent], None] | None = None,
) -> Tables:
    """Tables of the Eq. (1) terms from VLM runs of the four characteristic motions.

    Per grid point: a steady run until steady (static term), steady coning at each of
    ``motions.coning_rates`` (slope at zero rate), a pitch and a roll oscillation (Fourier
    integrals, Eqs. 4-6 and 8, over the last cycle after the transient).  See
    ``aero.characteristic`` for the maths and docs/tables.md for the chosen parameters.

    Parameters
    ----------
    wing : vlm.Wing
        The planform.
    sigma, psi : array_like, shape (n_sigma,), (n_psi,)
        Strictly increasing grids of the resultant angle of attack and the aerodynamic roll
        angle, rad, within +-pi/2.  A grid on psi >= 0 covers negative psi through the mirror
        parities (``Tables.mirrored``).
    executor : concurrent.futures.Executor, optional
        Where the runs go: e.g. ``dask.distributed.Client.get_executor()``, a process pool, or
        :class:`SerialExecutor`.  Default: a local process pool (:func:`default_executor`,
        ``workers`` processes, spawn start method), started only if some run is not cached
        and shut down at the end.
    motions : CharacteristicMotions, optional
        Amplitudes, frequencies, coning rates, transient, cycles, steady-state test.
    options : vlm.SolverOptions, optional
        Solver settings (default ``vlm.SolverOptions()``).
    separation : bool
        Leading-edge separation (True) or attached flow.
    speed : float
        Flight speed U, m/s (coefficients do not depend on it; rates and times do).
    cache_dir : path or False, optional
        Run cache (created if needed).  None (default): ``$HIALPHA_CACHE`` if it is set (as
        the command lines do), else no cache; False: no cache.  An interrupted build rerun
        with the same inputs recomputes only the runs it lacks.
    progress : bool
        Show a tqdm progress bar of the runs.
    workers : int, optional
        Processes of the default pool (default: all cores).  Ignored with ``executor``.
    numba_threads : int or None
        numba threads of each run (set in the worker for the run, then restored; the default
        pool's initializer sets it too).  1 by default: one thread per worker, one worker per
        core.  None leaves each worker's setting.
    enforce_parity : bool
        At psi = 0 set the terms that are odd in psi to zero (and symmetrise psi, -psi pairs);
        the raw residuals stay in ``diagnostics["parity/<term>/<k>"]``.
    on_run : callable, optional
        Called in this process with a :class:`RunEvent` after each run is available (cached or
        computed); an exception it raises stops the build (finished runs stay cached).

    Returns
    -------
    aero.Tables
        Terms on the grid (rate terms per unit dimensionless rate), ``settings`` recording the
        resolved motions (the frequencies actually used), solver options and code, and
        ``diagnostics`` (``aero.extraction.extract_terms`` lists them): the steady-state
        tests, coning linearity, cycle-to-cycle convergence, mean and slope cross-checks,
        parity residuals.

    Raises
    ------
    ValueError
        Invalid input (the message names the value and what was expected).
    RunDivergedError
        A run diverged (a ``vlm.VLMDivergenceError`` naming the motion and grid point).

    Warns
    -----
    RuntimeWarning
        When steady or coning runs stopped at ``max_travel`` without passing the steady-state
        test (recorded in ``diagnostics["steady/met"]``, ``["coning/met"]``), and when a cache
        entry is unusable and recomputed.
    """
    if cache_dir is None:
        cache_dir = os.environ.get(CACHE_ENV) or None
    elif cache_dir is False:
        cache_dir = None
    sigma, psi, motions, options, separation, speed = _validate(
        wing, sigma, psi, executor, motions, options, separation, speed, workers, numba_threads, cache_dir, on_run
    )
    runs, plans = plan_runs(wing, sigma, psi, motions, options, separation, speed)
    fingerprint = code_fingerprint()
    identity = _wing_identity(wing)
    keys = [run_key(run, identity, options, separation, speed, fingerprint) for run in runs]
    cache = Path(cache_dir) if cache_dir is not None else None
    records = [None] * len(runs)

    from tqdm.auto import tqdm

    bar = tqdm(total=len(runs), desc="characteristic runs", unit="run", disable=not progress, leave=True)
    counter = itertools.count(1)

    def deliver(i, record, source, seconds):
        records[i] = record
        bar.update(1)
        done = next(counter)
        if on_run is not None:
            on_run(RunEvent(runs[i], source, seconds, done, len(runs), record))

    try:
        missing = _deliver_cached(cache, runs, keys, deliver, wing, options)
        if missing:

            def finished(i, outcome, seconds):
                if isinstance(outcome, _Failure):
                    raise RunDivergedError(runs[i].describe(), outcome.step, outcome.quantity, outcome.message)
                if cache is not None:
                    store_record(cache, keys[i], outcome)
                deliver(i, outcome, "computed", seconds)

            # longest first, so the pool's last runs are short ones (order never changes results)
            missing.sort(key=lambda i: -runs[i].expected_steps(wing, options))
            _compute(executor, workers, numba_threads, missing, runs, (wing, options, separation, speed), finished)
    finally:
        bar.close()

    extracted = extract_terms(sigma, psi, runs, records, enforce_parity=enforce_parity)
    _warn_unsteady(extracted.diagnostics, sigma, psi)
    settings = _settings(wing, motions, plans, options, separation, speed, enforce_parity, len(runs), fingerprint)
    return Tables(
        sigma,
        psi,
        **extracted.terms,
        wing=wing.describe(),
        moment_reference=wing.moment_reference,
        settings=settings,
        diagnostics=extracted.diagnostics,
    )


def _deliver_cached(cache, runs, keys, deliver, wing, options) -> list:
    """Hand over every usable cache entry; returns the indices of the runs still to compute."""
    missing = []
    for i, key in enumerate(keys):
        record, why = (None, "missing") if cache is None else load_record(cache, key)
        steps = runs[i].expected_steps(wing, options) if runs[i].travel is not None else None
        if record is not None and steps is not None and len(record.time) != steps:
            record, why = None, f"{len(record.time)} steps, the run has {steps}"
        if record is not None:
            deliver(i, record, "cache", None)
            continue
        if why != "missing":
            warnings.warn(
                f"cache entry {_entry_path(cache, key)} for the {runs[i].describe()} ignored: {why}; recomputing",
                RuntimeWarning,
                stacklevel=3,
            )
        missing.append(i)
    return missing


def _compute(executor, workers, numba_threads, order, runs, case, finished) -> None:
    """Run ``order``'s runs on ``executor`` (or a pool of our own, shut down at the end)."""
    own = executor is None
    n_workers = min(workers or os.cpu_count() or 1, len(order))
    script = unguarded_main_script() if own and n_workers > 1 else None
    if script is not None:
        warnings.warn(
            f"building the tables in this process, one run at a time: {script} has no "
            f"'if __name__ == \"__main__\":' block, and the default process pool would re-run the "
            f"script in every worker; put the script's work under that block to build in parallel",
            RuntimeWarning,
            stacklevel=3,
        )
        own, executor = False, SerialExecutor()
    # A bounded window lets an abort cancel the runs not yet started, and makes a synchronous
    # executor run (and store) them one at a time; a foreign executor schedules them all.
    if own:  # an abort kills the workers; SIGTERM exits (WorkerPool)
        with default_executor(n_workers, numba_threads or 1) as pool:
            _run_window(pool, order, runs, (*case, numba_threads), 2 * n_workers, finished)
        return
    window = 1 if isinstance(executor, SerialExecutor) else len(order)
    _run_window(executor, order, runs, (*case, numba_threads), window, finished)


def _settings(wing, motions, plans, options, separation, speed, enforce_parity, n_runs, fingerprint) -> dict:
    """The JSON-friendly record of what produced the tables (``Tables.settings``)."""
    return {
        "builder": "aero.build.build_tables",
        "cache_schema": CACHE_SCHEMA,
        "separation": separation,
        "speed": speed,
        "solver_options": dataclasses.asdict(options),
        "time_step_chords": options.chords_per_step(wing),
        "motions": motions.to_dict(),
        "transient_chords": motions.transient_chords(separation, options),
        "pitch": plans["pitch"].to_dict(),
        "roll": plans["roll"].to_dict(),
        "coning": {
            "rates": list(motions.coning_rates),
            "omega": [r * 2.0 * speed / wing.span for r in motions.coning_rates],
        },
        "enforce_parity": bool(enforce_parity),
        "runs": n_runs,
        "code": fingerprint,
    }


def _run_window(pool, order, runs, submit_args, window, finished):
    """Submit ``order``'s runs keeping at most ``window`` in flight; hand each to ``finished``."""
    wing, options, separation, speed, numba_threads = submit_args
    queue = iter(order)
    in_flight = {}

    def top_up():
        while len(in_flight) < window:
            i = next(queue, None)
            if i is None:
                return
            in_flight[pool.submit(_execute, wing, runs[i], options, separation, speed, numba_threads)] = i

    try:
        top_up()
        while in_flight:
            ready, _ = cf.wait(list(in_flight), return_when=cf.FIRST_COMPLETED)
            for future in sorted(ready, key=lambda f: in_flight[f]):
                i = in_flight.pop(future)
                outcome, seconds = future.result()
                finished(i, outcome, seconds)
            top_up()
    except BaseException:
        for future in in_flight:
            future.cancel()
        raise


def _warn_unsteady(diag: dict, sigma, psi) -> None:
    for run in ("steady", "coning"):
        met = diag[f"{run}/met"]
        if not np.all(met):
            where = ", ".join(f"({np.degrees(sigma[i]):g}, {np.degrees(psi[j]):g})" for i, j in zip(*np.nonzero(~met)))
            warnings.warn(
                f"{int((~met).sum())} of {met.size} {run} runs stopped at max_travel without passing the "
                f"steady-state test (sigma, psi = {where} deg: diagnostics['{run}/met'], ['{run}/travel']); "
                f"their terms use the mean of the last {UNSETTLED_WINDOW:g} chords",
                RuntimeWarning,
                stacklevel=3,
            )


# ---------------------------------------------------------------------------- command line
def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m aero.build", description=main.__doc__)
    p.add_argument("--sigma-deg", type=float, nargs="+", default=[20.0, 25.0, 30.0], help="sigma grid, deg")
    p.add_argument(
        "--psi-deg",
        type=float,
        nargs="+",
        default=[0.0, 5.0, 10.0],
        help="psi grid, deg (>= 0 covers negative psi by parity)",
    )
    p.add_argument(
        "--rows",
        type=int,
        default=vlm.DEFAULT_ROWS,
        help=f"chordwise rows of the AR 1 delta wing (default {vlm.DEFAULT_ROWS}; {vlm.PAPER_ROWS}: the paper's 30 panels)",
    )
    p.add_argument("--attached", action="store_true", help="no leading-edge separation")
    p.add_argument("--workers", type=int, default=None, help="processes for the VLM runs (default: all cores)")
    p.add_argument(
        "--cache-dir", type=Path, default=None, help="VLM run cache (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)"
    )
    p.add_argument("--no-cache", action="store_true", help="do not read or write the run cache")
    p.add_argument(
        "--coning-rates",
        type=float,
        nargs="+",
        default=None,
        help="coning rates phi_dot b/2U of the coning runs (default aero.CharacteristicMotions's, 0.05)",
    )
    p.add_argument("--pitch-frequency", type=float, default=None, help="reduced frequency omega b/2U")
    p.add_argument("--roll-frequency", type=float, default=None, help="reduced frequency omega b/2U")
    p.add_argument("--pitch-amplitude-deg", type=float, default=None, help="pitch oscillation amplitude, deg (< 2)")
    p.add_argument("--roll-amplitude-deg", type=float, default=None, help="roll oscillation amplitude, deg (< 2)")
    p.add_argument("--transient", type=float, default=None, help="chords before the analysed cycles")
    p.add_argument("--out", default=None, help="write the tables here (.npz)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv=None) -> int:
    """``python -m aero.build``: build tables on a grid given in degrees and save them."""
    p = _parser()
    a = p.parse_args(argv)
    given = {
        "coning_rates": None if a.coning_rates is None else tuple(a.coning_rates),
        "pitch_frequency": a.pitch_frequency,
        "roll_frequency": a.roll_frequency,
        "pitch_amplitude": None if a.pitch_amplitude_deg is None else math.radians(a.pitch_amplitude_deg),
        "roll_amplitude": None if a.roll_amplitude_deg is None else math.radians(a.roll_amplitude_deg),
        "transient": a.transient,
    }
    if a.out:  # before the build: a bad path must not cost the whole build
        out = Path(a.out)
        parent = out.parent if str(out.parent) else Path(".")
        if out.is_dir() or not parent.is_dir() or not os.access(parent, os.W_OK):
            why = "is a folder" if out.is_dir() else f"folder {str(parent)!r} does not exist or cannot be written"
            print(f"error: --out {a.out}: {why}; give a writable .npz file path", file=sys.stderr)
            return 2
    start = time.perf_counter()
    try:
        motions = CharacteristicMotions(**{k: v for k, v in given.items() if v is not None})
        tables = build_tables(
            vlm.delta_wing(rows=a.rows),
            np.radians(a.sigma_deg),
            np.radians(a.psi_deg),
            motions=motions,
            separation=not a.attached,
            cache_dir=False if a.no_cache else (a.cache_dir or default_cache_dir()),
            workers=a.workers,
            progress=not a.no_progress,
        )
    except vlm.VLMDivergenceError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    except (TypeError, ValueError) as exc:  # bad input
        print(f"error: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    print(f"{tables.settings['runs']} runs in {wall:.2f} s")
    print(summarize_diagnostics(tables.diagnostics))
    if a.out:
        tables.save(a.out)
        print(f"tables written to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
