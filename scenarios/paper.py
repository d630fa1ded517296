"""Reproduce the paper's validation on the default delta wing: ``python -m scenarios.paper``.

Katz & Schiff's procedure, end to end:

1. build the Eq. (1) tables from the four characteristic motions on the paper's grid (sigma
   20, 25, 30 deg x psi 0, 5, 10 deg; 36 VLM runs), reusing the run cache;
2. run the six complex motions of the paper's Figs. 9-14 (``aero.validation.paper_cases``)
   directly with the VLM and through the model;
3. write, into ``--out``: ``tables.npz``; figures in the manner of the paper's Fig. 5 (Fourier
   reduction of a pitch oscillation), Figs. 6-8 (the terms against sigma), Figs. 9-14
   (model against direct histories) and, with separation, the leading-edge sheets of a steady
   run at 25 deg (crossflow cuts, spanwise loading beside attached flow); and ``summary.json`` (errors per case and coefficient
   after the start-up transient, the window, the settings, wall times, the code version).

Exit status 0 on success, 2 on bad arguments, 3 when a VLM run diverges.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

import vlm
from vlm import plotting as vlm_plotting
from aero import validation
from aero.build import build_tables, default_cache_dir, default_executor
from aero.characteristic import CharacteristicMotions
from aero.extraction import fourier_integrals
from aero.model import TobakSchiffModel
from aero.tables import code_version

from . import figures, report
from ._cli import scenario_main, write_summary
from ._reference import PAPER_PSI_DEG, PAPER_SIGMA_DEG

#: The steady run whose leading-edge sheets the figures show: sigma (deg) and chords of travel.
SHEET_SIGMA_DEG, SHEET_TRAVEL = 25.0, 8.0


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.paper", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("paper-output"), help="output folder (default ./paper-output)")
    p.add_argument(
        "--cache-dir", type=Path, default=None, help="VLM run cache (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)"
    )
    p.add_argument("--no-cache", action="store_true", help="do not read or write the run cache")
    p.add_argument(
        "--rows",
        type=int,
        default=vlm.DEFAULT_ROWS,
        help=f"chordwise rows of the delta lattice (default {vlm.DEFAULT_ROWS}; paper: {vlm.PAPER_ROWS}, 30 panels)",
    )
    p.add_argument("--aspect-ratio", type=float, default=1.0, help="delta wing aspect ratio (paper: 1)")
    p.add_argument("--sigma-deg", type=float, nargs="+", default=list(PAPER_SIGMA_DEG), help="sigma grid, deg")
    p.add_argument(
        "--psi-deg", type=float, nargs="+", default=list(PAPER_PSI_DEG), help="psi grid, deg (>= 0 covers negative psi)"
    )
    p.add_argument("--travel", type=float, default=25.0, help="chords of travel of each complex motion")
    p.add_argument("--transient", type=float, default=5.0, help="chords excluded from the errors (impulsive start)")
    p.add_argument("--workers", type=int, default=None, help="processes for the VLM runs (default: all cores)")
    p.add_argument("--attached", action="store_true", help="attached flow (no leading-edge separation)")
    p.add_argument(
        "--shed-core",
        type=float,
        default=None,
        metavar="FRACTION",
        help="core of newly shed vorticity as a fraction of the core, in (0, 1] "
        "(vlm.NumericalScheme.shed_core; default 1: one core)",
    )
    p.add_argument(
        "--precision",
        choices=("double", "mixed"),
        default="mixed",
        help="arithmetic of the free-vorticity sums (vlm.SolverOptions.precision; default mixed: float32 "
        "sums, about twice as fast, the validation's errors the same as with double to 4 digits; "
        "double: the library's default)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument(
        "--report", action="store_true", help="also write report.html: one self-contained page (scenarios.report)"
    )
    return p


def unsettled_points(tables) -> list:
    """The table points whose steady or coning runs did not pass the steady-state test (their
    terms use the mean of the last chords, ``aero.characteristic.UNSETTLED_WINDOW``): one
    entry per point and motion, with sigma, psi (deg) and the chords the run lasted."""
    d = tables.diagnostics
    points = []
    for motion in ("steady", "coning"):
        met, travel = d.get(f"{motion}/met"), d.get(f"{motion}/travel")
        if met is None:
            continue
        for i, j in zip(*np.nonzero(~np.asarray(met, dtype=bool))):
            points.append(
                {
                    "motion": motion,
                    "sigma_deg": float(np.degrees(tables.sigma[i])),
                    "psi_deg": float(np.degrees(tables.psi[j])),
                    "travel_chords": float(travel[i, j]),
                }
            )
    return points


def _sheet_task(out, wing, options, sigma_deg=SHEET_SIGMA_DEG, travel=SHEET_TRAVEL):
    """The leading-edge sheets of a steady separated run at ``sigma_deg`` after ``travel``
    chords: crossflow cuts at x/c 0.5, 0.8, 1 and the spanwise loading beside attached flow.
    One pool task (the runs' wakes stay in the worker); returns the file names."""
    motion = vlm.Steady(np.radians(sigma_deg))
    separated = vlm.simulate(wing, motion, travel=travel, options=options, snapshots=[travel])
    attached = vlm.simulate(wing, motion, travel=travel, options=options, separation=False)
    title = f"steady, sigma = {sigma_deg:g} deg"
    vlm_plotting.plot_crossflow(separated.snapshots[-1], wing, out / "sheet_crossflow.png", title=title)
    vlm_plotting.plot_spanwise_loading(
        {"separated": separated, "attached": attached}, out / "spanwise_loading.png", title=title
    )
    return ["sheet_crossflow.png", "spanwise_loading.png"]


def _fourier_point(sigma, psi):
    """Grid indices of Fig. 5's pitch oscillation: the point nearest (25, 5) deg."""
    return int(np.argmin(np.abs(sigma - np.radians(25.0)))), int(np.argmin(np.abs(psi - np.radians(5.0))))


def _fourier_figure(out, tables, record):
    """Fig. 5: the last cycle of the table build's pitch oscillation at :func:`_fourier_point`,
    reduced as in Eqs. (4)-(6)."""
    i, j = _fourier_point(tables.sigma, tables.psi)
    plan = tables.settings["pitch"]
    n, per_cycle = plan["transient_steps"] + plan["cycles"] * plan["steps_per_cycle"], plan["steps_per_cycle"]
    last = slice(n - per_cycle, n)
    theta = plan["omega"] * record.time[last]
    cn = record.coefficients["CN"][last]
    f = fourier_integrals(cn, theta)
    recon = f.mean + f.sine * np.sin(theta) + f.cosine * np.cos(theta)
    path = out / "fig05_fourier.png"
    figures.fourier_figure(
        path,
        record.travel[last],
        cn,
        recon,
        f"Fourier reduction, pitch oscillation at sigma0 = {np.degrees(tables.sigma[i]):.0f}, "
        f"psi0 = {np.degrees(tables.psi[j]):.0f} deg, amplitude {np.degrees(plan['amplitude']):.1f} deg, "
        f"k = {plan['reduced_frequency']:.3f}",
    )
    return path.name


def run(args) -> dict:
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    wing = vlm.delta_wing(args.aspect_ratio, rows=args.rows)
    chosen = {"shed_core": args.shed_core, "precision": args.precision}  # None: the library default
    options = vlm.SolverOptions().replace(**{k: v for k, v in chosen.items() if v is not None})
    separation = not args.attached
    motions = CharacteristicMotions()
    progress = not args.no_progress
    cache_dir = False if args.no_cache else (args.cache_dir or default_cache_dir())

    # One process pool for everything: the direct runs (the complex motions and the sheet
    # runs) are submitted first and run beside the table build.  Fig. 5 shows one of the
    # build's own pitch oscillations.
    fourier_point = _fourier_point(np.radians(args.sigma_deg), np.radians(args.psi_deg))
    fourier = {}

    def keep_fourier_run(event):
        if event.run.kind == "pitch" and tuple(event.run.index) == fourier_point:
            fourier["record"] = event.record

    cases = validation.paper_cases(wing, travel=args.travel, transient=args.transient)
    with default_executor(args.workers) as pool:
        t0 = time.perf_counter()
        direct = [
            pool.submit(vlm.simulate, wing, c.motion, travel=c.travel, separation=separation, options=options)
            for c in cases
        ]
        sheets = pool.submit(_sheet_task, out, wing, options) if separation else None
        tables = build_tables(
            wing,
            np.radians(args.sigma_deg),
            np.radians(args.psi_deg),
            pool,
            motions=motions,
            options=options,
            separation=separation,
            cache_dir=cache_dir,
            progress=progress,
            on_run=keep_fourier_run,
        )
        t_build = time.perf_counter() - t0
        results = validation.gather(direct, progress)
        t_total = time.perf_counter() - t0
        tables.save(out / "tables.npz")
        model = TobakSchiffModel(tables)
        comparisons = [validation.comparison_from_run(model, c, r) for c, r in zip(cases, results)]
        # The figures are drawn by the pool too, side by side: {file name: future}.
        terms = {f"{fig}_{k}_terms.png": k for k, fig in (("Cl", "fig06"), ("CN", "fig07"), ("Cm", "fig08"))}
        drawn = {name: pool.submit(figures.terms_figure, out / name, tables, k) for name, k in terms.items()}
        drawn["fig05_fourier.png"] = pool.submit(_fourier_figure, out, tables, fourier["record"])
        drawn.update(
            (
                f"{c.case.name}_histories.png",
                pool.submit(figures.comparison_figure, out / f"{c.case.name}_histories.png", c),
            )
            for c in comparisons
        )
        for f in drawn.values():
            f.result()
        written = list(drawn)
        if sheets is not None:
            written[4:4] = sheets.result()  # after Figs. 5-8, before Figs. 9-14

    summary = {
        "code_version": code_version(),
        "wing": wing.describe(),
        "separation": separation,
        "solver_options": dataclasses.asdict(options),
        "characteristic_motions": motions.to_dict(),
        "grid_deg": {"sigma": list(args.sigma_deg), "psi": list(args.psi_deg)},
        "wall_time_s": {"tables": t_build, "all_vlm_runs": t_total},
        "cases": [c.summary() for c in comparisons],
        "unsettled": unsettled_points(tables),
        "figures": written,
        "tables_file": "tables.npz",
    }
    write_summary(out / "summary.json", summary, default=float)
    if args.report:
        report.write_report(out)
    return summary


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    t = summary["wall_time_s"]
    print(
        f"tables built in {t['tables']:.1f} s, all VLM runs (tables and direct) in {t['all_vlm_runs']:.1f} s; "
        f"results in {args.out}/"
    )
    print(f"{'case':8s} " + " ".join(f"{'RMS ' + k:>10s}" for k in figures.PAPER_COEFFICIENTS))
    for c in summary["cases"]:
        print(f"{c['case']:8s} " + " ".join(f"{c['rms'][k]:10.4f}" for k in figures.PAPER_COEFFICIENTS))


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence)."""
    return scenario_main(_parser, run, _report, argv)


if __name__ == "__main__":
    sys.exit(main())
