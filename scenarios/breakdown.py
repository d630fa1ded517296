"""Where does the Eq. (1) model stop being valid?  ``python -m scenarios.breakdown``.

The paper's complex motions do not show the model's limits (its Discussion says so: the
damping terms were almost negligible at its rates).  This scenario maps the model's error
against the two things Eq. (1) assumes small: the reduced frequency k = omega b / 2U of a
pitch oscillation (the model is quasi-steady in the rates) and its amplitude (the rate terms
are linear), for a pitch oscillation superimposed on steady coning (the paper's Figs. 11-12
family, sigma0 = 25 deg, psi0 = 0).

For every (k, amplitude) the motion is run directly with the VLM and through the model, and
two errors of each coefficient are measured after the start-up transient, both relative to
the RMS of the direct history's oscillating part (its deviation from its own mean over the
same window): the *total* error, RMS of (model - direct), and the *dynamic* error, the same
with each history's mean removed.  Their difference is the mean offset, which here comes
mostly from the coning response's nonlinearity in the rate at psi = 0 (CN and Cm are even in
the coning rate there, so Eq. 1's linear coning term is zero).  A relative error of 1 means
the model misses the dynamics entirely.
Written into ``--out``: ``breakdown.json`` (the map, the threshold crossing per amplitude,
settings) and ``breakdown.png`` (the map of the relative CN and Cm errors).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import vlm
from aero import validation
from aero.build import build_tables, default_cache_dir
from aero.characteristic import CharacteristicMotions
from aero.model import TobakSchiffModel

from . import figures
from ._cli import scenario_main, write_summary

COEFFS = ("CN", "Cm", "Cl")


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.breakdown", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--out", type=Path, default=Path("breakdown-output"), help="output folder (default ./breakdown-output)"
    )
    p.add_argument(
        "--cache-dir",
        type=Path,
        default=None,
        help="VLM run cache of the table build (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)",
    )
    p.add_argument("--no-cache", action="store_true", help="do not read or write the run cache")
    p.add_argument(
        "--rows",
        type=int,
        default=vlm.DEFAULT_ROWS,
        help=f"chordwise rows of the delta lattice (default {vlm.DEFAULT_ROWS})",
    )
    p.add_argument(
        "--sigma-deg",
        type=float,
        nargs="+",
        default=[15.0, 20.0, 25.0, 30.0, 35.0],
        help="table grid in sigma, deg (must cover sigma0 +- the largest amplitude)",
    )
    p.add_argument(
        "--psi-deg",
        type=float,
        nargs="+",
        default=[0.0, 5.0, 10.0],
        help="table grid in psi, deg (>= 0; covers -psi by parity)",
    )
    p.add_argument("--sigma0-deg", type=float, default=25.0, help="mean sigma of the pitch oscillations, deg")
    p.add_argument(
        "--frequencies",
        type=float,
        nargs="+",
        default=[0.05, 0.1, 0.2, 0.4, 0.8],
        help="reduced frequencies k = omega b / 2U",
    )
    p.add_argument(
        "--amplitudes-deg", type=float, nargs="+", default=[1.0, 3.0, 6.0, 9.0], help="pitch amplitudes, deg"
    )
    p.add_argument("--coning", type=float, default=0.1, help="coning rate phi_dot b / 2U")
    p.add_argument("--cycles", type=float, default=1.5, help="cycles after the transient in each direct run")
    p.add_argument("--transient", type=float, default=5.0, help="chords excluded from the errors")
    p.add_argument("--min-travel", type=float, default=15.0, help="shortest direct run, chords")
    p.add_argument("--threshold", type=float, default=0.2, help="relative error that counts as breakdown")
    p.add_argument("--attached", action="store_true", help="attached flow (no leading-edge separation)")
    p.add_argument("--workers", type=int, default=None, help="processes for the VLM runs (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def cases(wing, sigma0, frequencies, amplitudes, coning, cycles, transient, min_travel, speed=1.0):
    """The (k, amplitude) family of pitch oscillations with coning, one ValidationCase each."""
    b2u = wing.span / (2.0 * speed)
    out = []
    for a in amplitudes:
        for k in frequencies:
            omega = k / b2u
            period = 2.0 * np.pi / omega * speed / wing.root_chord  # chords
            travel = max(min_travel, transient + cycles * period)
            motion = vlm.CombinedMotion(sigma0, a, omega, 0.0, 0.0, 0.0, coning / b2u)
            out.append(
                validation.ValidationCase(
                    f"k{k:g}_a{np.degrees(a):g}",
                    f"k = {k:g}, amplitude {np.degrees(a):g} deg",
                    motion,
                    travel,
                    transient,
                )
            )
    return out


def relative_errors(comparison, dynamic: bool = False) -> dict:
    """RMS(model - direct) over RMS(direct - mean(direct)), over the comparison's window.

    ``dynamic``: remove each history's mean first (the error of the oscillating part only).
    """
    w = comparison.window
    rel = {}
    for k in COEFFS:
        d = np.asarray(comparison.direct[k])[w]
        m = np.asarray(comparison.model[k])[w]
        scale = float(np.sqrt(np.mean((d - d.mean()) ** 2)))
        diff = (m - m.mean()) - (d - d.mean()) if dynamic else m - d
        rel[k] = float(np.sqrt(np.mean(diff**2)) / scale) if scale > 0 else float("inf")
    return rel


def _figure(path, frequencies, amplitudes_deg, maps, threshold):
    fig, axes = figures.subplots(1, len(maps), figsize=(4.2 * len(maps), 3.6))
    for ax, (k, grid) in zip(np.atleast_1d(axes), maps.items()):
        im = ax.pcolormesh(
            np.arange(len(frequencies) + 1),
            np.arange(len(amplitudes_deg) + 1),
            grid,
            cmap="viridis",
            vmin=0.0,
            vmax=max(1.0, float(np.nanmax(grid))),
        )
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                ax.text(
                    j + 0.5,
                    i + 0.5,
                    f"{grid[i, j]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if grid[i, j] < 0.5 else "black",
                )
        ax.contour(
            np.arange(len(frequencies)) + 0.5,
            np.arange(len(amplitudes_deg)) + 0.5,
            grid,
            levels=[threshold],
            colors="red",
            linewidths=1.0,
        )
        ax.set_xticks(np.arange(len(frequencies)) + 0.5, [f"{f:g}" for f in frequencies])
        ax.set_yticks(np.arange(len(amplitudes_deg)) + 0.5, [f"{a:g}" for a in amplitudes_deg])
        ax.set_xlabel("reduced frequency k = omega b / 2U")
        ax.set_ylabel("pitch amplitude, deg")
        ax.set_title(f"{k}: RMS error / RMS of the dynamics", fontsize=9)
        fig.colorbar(im, ax=ax)
    fig.suptitle(f"Eq. (1) model against direct VLM (red: relative error {threshold})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(args) -> dict:
    args.out.mkdir(parents=True, exist_ok=True)
    wing = vlm.delta_wing(1.0, rows=args.rows)
    options = vlm.SolverOptions()
    separation = not args.attached
    progress = not args.no_progress
    cache_dir = False if args.no_cache else (args.cache_dir or default_cache_dir())
    t0 = time.perf_counter()
    tables = build_tables(
        wing,
        np.radians(args.sigma_deg),
        np.radians(args.psi_deg),
        motions=CharacteristicMotions(),
        options=options,
        separation=separation,
        cache_dir=cache_dir,
        progress=progress,
        workers=args.workers,
    )
    model = TobakSchiffModel(tables)
    amplitudes = np.radians(args.amplitudes_deg)
    family = cases(
        wing,
        np.radians(args.sigma0_deg),
        args.frequencies,
        amplitudes,
        args.coning,
        args.cycles,
        args.transient,
        args.min_travel,
    )
    comparisons = validation.compare_cases(
        model, wing, family, separation=separation, options=options, progress=progress
    )
    maps = {k: np.zeros((len(amplitudes), len(args.frequencies))) for k in COEFFS}
    dynamic_maps = {k: np.zeros_like(v) for k, v in maps.items()}
    points = []
    for n, c in enumerate(comparisons):
        i, j = divmod(n, len(args.frequencies))
        rel, dyn = relative_errors(c), relative_errors(c, dynamic=True)
        for k in COEFFS:
            maps[k][i, j] = rel[k]
            dynamic_maps[k][i, j] = dyn[k]
        points.append(
            {
                "reduced_frequency": args.frequencies[j],
                "amplitude_deg": args.amplitudes_deg[i],
                "relative_rms": rel,
                "relative_rms_dynamic": dyn,
                "rms": {k: c.rms[k] for k in COEFFS},
                "travel": c.case.travel,
            }
        )

    def first_over(grid):
        out = {}
        for i, a in enumerate(args.amplitudes_deg):
            over = np.nonzero(grid[i] > args.threshold)[0]
            out[f"{a:g}"] = float(args.frequencies[over[0]]) if over.size else None
        return out

    crossing = {k: first_over(maps[k]) for k in COEFFS}
    crossing_dynamic = {k: first_over(dynamic_maps[k]) for k in COEFFS}
    _figure(
        args.out / "breakdown.png",
        args.frequencies,
        args.amplitudes_deg,
        {
            "CN total": maps["CN"],
            "CN dynamic": dynamic_maps["CN"],
            "Cm dynamic": dynamic_maps["Cm"],
            "Cl dynamic": dynamic_maps["Cl"],
        },
        args.threshold,
    )
    summary = {
        "sigma0_deg": args.sigma0_deg,
        "coning_rate": args.coning,
        "threshold": args.threshold,
        "frequencies": list(args.frequencies),
        "amplitudes_deg": list(args.amplitudes_deg),
        "first_frequency_over_threshold": crossing,
        "first_frequency_over_threshold_dynamic": crossing_dynamic,
        "points": points,
        "separation": separation,
        "wing": wing.describe(),
        "wall_time_s": time.perf_counter() - t0,
    }
    write_summary(args.out / "breakdown.json", summary)
    return summary


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    print(
        f"done in {summary['wall_time_s']:.1f} s; first reduced frequency with relative error > {args.threshold}"
        " (total / oscillating part only):"
    )
    for k, row in summary["first_frequency_over_threshold"].items():
        dyn = summary["first_frequency_over_threshold_dynamic"][k]
        print(
            f"  {k}: "
            + ", ".join(
                f"{a} deg -> {v if v is not None else 'none'} / {dyn[a] if dyn[a] is not None else 'none'}"
                for a, v in row.items()
            )
        )


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence)."""
    return scenario_main(_parser, run, _report, argv)


if __name__ == "__main__":
    sys.exit(main())
