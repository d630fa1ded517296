"""Trajectory sweeps over initial conditions and parameters: ``python -m scenarios.sweep``.

The default: the free-to-roll rig (``flightsim.free_to_roll``) with the default aircraft and
the table model (``flightsim.TableAero`` on tables built by ``aero.build_tables`` on the
paper's grid, cached as in ``scenarios.wing_rock``), over the grid release roll angle
phi_r(0) x sting angle sigma (default 2, 4, 6, 8, 10 deg x 20, 22.5, 25, 27.5, 30 deg), each
point a release from rest classified by ``scenarios.wing_rock.analyse_roll`` (decay, limit
cycle, growing, departed) with its amplitude and frequency.  Speed, travel and bearing
damping are parameters of the whole sweep.

The points run through any ``concurrent.futures.Executor`` (:func:`sweep`): by default a
local process pool (``aero.default_executor``, spawn start method, ``--workers``);
``--serial`` runs them in this process; a ``dask.distributed.Client(...).get_executor()``
can be passed to :func:`sweep` from Python (``Aircraft`` and ``TableAero`` pickle).  Each
point is a pure function of its inputs and the results are put back in grid order, so the
table is the same whichever executor ran it.

Written into ``--out``: ``sweep.csv`` (one row per point in grid order, phi0 fastest; header
``name [unit]``), ``sweep.json`` (the same rows, the grid and the settings, the wall time)
and ``sweep.png`` (the amplitude of the last cycles over the grid, each cell labelled with
its class).

Exit status 0 on success, 2 on bad input.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import flightsim as fs
from aero.build import SerialExecutor, default_executor
from flightsim.arguments import build_tables_from_args

from . import figures
from ._cli import scenario_main, write_summary
from ._roll import add_table_arguments, analyse_roll, check_release, check_release_args

#: Columns of the summary table: (key of a result row, unit in the CSV header).
COLUMNS = (
    ("index", "1"),
    ("phi0_deg", "deg"),
    ("sigma_deg", "deg"),
    ("classification", "-"),
    ("amplitude_deg", "deg"),
    ("final_amplitude_deg", "deg"),
    ("max_roll_deg", "deg"),
    ("frequency_hz", "Hz"),
    ("reduced_frequency", "omega b/2U"),
    ("cycle_ratio", "1"),
    ("final_roll_deg", "deg"),
    ("travel_chords", "chords"),
    ("status", "-"),
    ("event", "-"),
)


@dataclass(frozen=True)
class SweepPoint:
    """One trajectory of the sweep: a release from rest on the free-to-roll rig.

    Attributes
    ----------
    index : int
        Position in the grid (row of the table).
    phi0_deg : float
        Release roll angle, deg (as given; converted once, in :func:`run_point`).
    sigma_deg : float
        Sting angle, deg.
    speed_m_s : float
        Tunnel speed, m/s.
    travel_chords : float
        Chords travelled.
    damping_N_m_s : float
        Bearing damping, N m s / rad.
    last_fraction : float
        Part of the history classified (:func:`scenarios.wing_rock.analyse_roll`).
    inertia_kg_m2 : float or None
        Roll inertia of the rig, kg m^2 (None: the aircraft's).
    """

    index: int
    phi0_deg: float
    sigma_deg: float
    speed_m_s: float
    travel_chords: float
    damping_N_m_s: float = 0.0
    last_fraction: float = 0.5
    inertia_kg_m2: float | None = None


def run_point(table: fs.TableAero, point: SweepPoint) -> dict:
    """Simulate one point (compiled RK4 at c / 50U) and classify it; a row of the table.

    A module-level function of picklable arguments, so any executor can run it; the result
    depends on its arguments only.
    """
    aircraft = table.aircraft
    phi0 = math.radians(point.phi0_deg)
    rig = fs.free_to_roll(
        aircraft,
        sigma=math.radians(point.sigma_deg),
        speed=point.speed_m_s,
        damping=point.damping_N_m_s,
        inertia=point.inertia_kg_m2,
    )
    run = fs.simulate(
        rig,
        table,
        rig.initial_state(phi0, 0.0),
        travel=point.travel_chords,
        options=fs.IntegrationOptions(method="rk4"),
    )
    a = analyse_roll(run.time, run.states[:, 0], last_fraction=point.last_fraction, event=run.event)
    f = a["frequency_hz"]
    return {
        "index": point.index,
        "phi0_deg": point.phi0_deg,
        "sigma_deg": point.sigma_deg,
        "classification": a["classification"],
        "amplitude_deg": a["amplitude_deg"],
        "final_amplitude_deg": a["final_amplitude_deg"],
        "max_roll_deg": a["max_roll_deg"],
        "frequency_hz": f,
        "reduced_frequency": None if f is None else 2.0 * math.pi * f * aircraft.span / (2.0 * point.speed_m_s),
        "cycle_ratio": a["cycle_ratio"],
        "final_roll_deg": math.degrees(float(run.states[-1, 0])),
        "travel_chords": float(run.travel[-1]),
        "status": int(run.status),
        "event": run.event or "",
    }


def sweep(table: fs.TableAero, points, executor: cf.Executor | None = None, *, progress: bool = True) -> list[dict]:
    """Run ``points`` through ``executor``; the rows in the order of ``points``.

    Parameters
    ----------
    table : flightsim.TableAero
        The aero block (pickled to each worker once per point).
    points : sequence of SweepPoint
    executor : concurrent.futures.Executor, optional
        Any executor (a process pool, ``dask.distributed.Client.get_executor()``,
        :class:`aero.SerialExecutor`); None: :class:`aero.SerialExecutor`.  Not shut down here.
    progress : bool
        A tqdm bar over the finished points.

    Returns
    -------
    list of dict
        One row per point (:data:`COLUMNS`), in the order of ``points`` whatever the order
        the executor finished them in.
    """
    from tqdm import tqdm

    points = list(points)
    executor = executor or SerialExecutor()
    futures = {executor.submit(run_point, table, p): n for n, p in enumerate(points)}
    rows: list[dict | None] = [None] * len(points)
    with tqdm(total=len(points), desc="sweep", unit="run", disable=not progress) as bar:
        for fut in cf.as_completed(futures):
            rows[futures[fut]] = fut.result()
            bar.update(1)
    return rows


def grid_points(
    phi0_deg, sigma_deg, *, speed_m_s, travel_chords, damping_N_m_s=0.0, last_fraction=0.5, inertia_kg_m2=None
):
    """The grid phi0 x sigma as SweepPoints, phi0 fastest (row-major over (sigma, phi0))."""
    return [
        SweepPoint(n, float(p), float(s), speed_m_s, travel_chords, damping_N_m_s, last_fraction, inertia_kg_m2)
        for n, (s, p) in enumerate((s, p) for s in sigma_deg for p in phi0_deg)
    ]


def write_csv(path, rows) -> None:
    """The rows with a header ``name [unit]``; None as an empty field; floats to 17 digits."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{k} [{u}]" for k, u in COLUMNS])
        for r in rows:
            w.writerow(
                ["" if r[k] is None else (f"{r[k]:.17g}" if isinstance(r[k], float) else r[k]) for k, _ in COLUMNS]
            )


def _figure(path, rows, phi0_deg, sigma_deg):
    shape = (len(sigma_deg), len(phi0_deg))
    amp = np.array([r["amplitude_deg"] for r in rows], dtype=float).reshape(shape)
    ratio = np.array([np.nan if r["cycle_ratio"] is None else r["cycle_ratio"] for r in rows], dtype=float).reshape(
        shape
    )
    short = {"decay": "decay", "limit cycle": "LC", "growing": "grow", "departed": "dep.", "non-oscillatory": "n/o"}
    fig, axes = figures.subplots(1, 2, figsize=(2.4 * len(phi0_deg) + 3.0, 0.8 * len(sigma_deg) + 1.8))
    panels = (
        (amp, "amplitude of the last cycles, deg", "{:.2g}", {"vmin": 0.0, "vmax": max(1.0, float(np.nanmax(amp)))}),
        (np.log10(ratio), "log10 envelope ratio per cycle", "{:.2f}", {}),
    )
    for ax, (grid, title, fmt, lim) in zip(axes, panels):
        im = ax.pcolormesh(np.arange(shape[1] + 1), np.arange(shape[0] + 1), grid, cmap="viridis", **lim)
        for n, r in enumerate(rows):
            i, j = divmod(n, shape[1])
            ax.text(
                j + 0.5,
                i + 0.5,
                f"{short.get(r['classification'], r['classification'])}\n" + fmt.format(grid[i, j]),
                ha="center",
                va="center",
                fontsize=7,
                color="black",
            )
        ax.set_xticks(np.arange(shape[1]) + 0.5, [f"{a:g}" for a in phi0_deg])
        ax.set_yticks(np.arange(shape[0]) + 0.5, [f"{s:g}" for s in sigma_deg])
        ax.set_xlabel("release roll angle phi_r(0), deg")
        ax.set_ylabel("sting angle sigma, deg")
        ax.set_title(f"free-to-roll, table model: {title}", fontsize=8)
        fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("sweep-output"), help="output folder")
    p.add_argument(
        "--phi0-deg", type=float, nargs="+", default=[2.0, 4.0, 6.0, 8.0, 10.0], help="release roll angles, deg"
    )
    p.add_argument(
        "--sigma-deg", type=float, nargs="+", default=[20.0, 22.5, 25.0, 27.5, 30.0], help="sting angles, deg"
    )
    p.add_argument("--speed", type=float, default=15.0, help="tunnel speed, m/s")
    p.add_argument("--travel", type=float, default=30.0, help="chords travelled after the release")
    p.add_argument("--damping", type=float, default=0.0, help="bearing damping, N m s")
    p.add_argument(
        "--inertia", type=float, default=None, help="roll inertia of the rig, kg m^2 (default the aircraft's)"
    )
    p.add_argument("--last-fraction", type=float, default=0.5, help="part of each history classified")
    p.add_argument("--serial", action="store_true", help="run the points in this process (no pool)")
    add_table_arguments(p)  # --workers: the pool of the sweep too
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def run(args, executor: cf.Executor | None = None) -> dict:
    """Run the sweep (module docstring); returns the summary written to ``sweep.json``.

    ``executor``: run the points there (not shut down here); None: ``--serial`` or a local
    process pool of ``--workers`` processes, shut down at the end.
    """
    check_release_args(args)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    progress = not args.no_progress
    t0 = time.perf_counter()
    wing, tables = build_tables_from_args(args, progress)
    check_release(args.sigma_deg, args.phi0_deg, tables)
    args.out.mkdir(parents=True, exist_ok=True)
    table = fs.TableAero(tables, fs.default_aircraft(args.aspect_ratio))
    points = grid_points(
        args.phi0_deg,
        args.sigma_deg,
        speed_m_s=args.speed,
        travel_chords=args.travel,
        damping_N_m_s=args.damping,
        last_fraction=args.last_fraction,
        inertia_kg_m2=args.inertia,
    )
    t1 = time.perf_counter()
    if executor is not None:
        rows, used = sweep(table, points, executor, progress=progress), type(executor).__name__
    elif args.serial:
        rows, used = sweep(table, points, SerialExecutor(), progress=progress), "SerialExecutor"
    else:
        with default_executor(min(args.workers or 2, len(points))) as pool:
            rows, used = sweep(table, points, pool, progress=progress), "ProcessPoolExecutor (spawn)"
    t_sweep = time.perf_counter() - t1
    write_csv(args.out / "sweep.csv", rows)
    _figure(args.out / "sweep.png", rows, args.phi0_deg, args.sigma_deg)
    counts = {c: sum(r["classification"] == c for r in rows) for c in sorted({r["classification"] for r in rows})}
    summary = {
        "grid": {"phi0_deg": list(args.phi0_deg), "sigma_deg": list(args.sigma_deg), "order": "phi0 fastest"},
        "settings": {
            "speed_m_s": args.speed,
            "travel_chords": args.travel,
            "damping_N_m_s": args.damping,
            "inertia_kg_m2": args.inertia,
            "last_fraction": args.last_fraction,
            "separation": not args.attached,
            "wing": wing.describe(),
            "table_grid_deg": {"sigma": list(args.table_sigma_deg), "psi": list(args.table_psi_deg)},
            "integration": "rk4 at c/50U (compiled)",
            "executor": used,
        },
        "counts": counts,
        "rows": rows,
        "points": [asdict(p) for p in points],
        "sweep_wall_time_s": t_sweep,
        "wall_time_s": time.perf_counter() - t0,
        "files": ["sweep.csv", "sweep.json", "sweep.png"],
    }
    write_summary(args.out / "sweep.json", summary)
    return summary


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    print(
        f"done in {summary['wall_time_s']:.1f} s (sweep {summary['sweep_wall_time_s']:.1f} s, "
        f"{len(summary['rows'])} points, {summary['settings']['executor']}): "
        + ", ".join(f"{n} {c}" for c, n in summary["counts"].items())
    )


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input)."""
    return scenario_main(_parser, run, _report, argv)


if __name__ == "__main__":
    sys.exit(main())
