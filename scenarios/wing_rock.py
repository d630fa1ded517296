"""Wing rock on the free-to-roll rig, table model against the coupled VLM: ``python -m scenarios.wing_rock``.

The default aircraft (``flightsim.default_aircraft()``) sits on the free-to-roll rig
(``flightsim.free_to_roll``) at each sting angle sigma (default the paper's 20, 25, 30 deg),
is released from a roll angle phi_r(0) (default 10 deg) at rest, and rolls freely for a
given travel (default 30 chords at 15 m/s).  Each release is run two ways:

* **table**: Eq. (1) through ``flightsim.TableAero``, with the tables built by
  ``aero.build_tables`` on the paper's grid (sigma 20, 25, 30 deg x psi 0, 5, 10 deg; the run
  cache of ``aero.default_cache_dir()`` unless ``--no-cache``), compiled RK4 at
  c / 50U;
* **coupled**: the VLM stepped with the body (``flightsim.CoupledVLMAero``), with the
  sub-iterated hand-off (``--coupling iterated``, the default: the light default model in
  separated flow makes the explicit one unstable, docs/flightsim.md section 7) or the
  explicit one (``--coupling explicit``, enough for a heavier rig, ``--inertia``).

Each roll history is classified from the envelope of its last cycles (:func:`analyse_roll`):
``decay``, ``limit cycle``, ``growing``, or ``departed`` (the run stopped on a terminal
event, e.g. it left the tables' psi range of +-10 deg); with the amplitude and the
frequency of the last part.  The cost of each way is its wall time (the table mode both
with and without its one-off compilation) and their ratio.

Written into ``--out``: ``wing_rock.json`` (per sigma and way: classification, amplitude,
frequency, cycle ratio, wall times; the settings), ``wing_rock.png`` (roll angle against
chords travelled, both ways, one panel per sigma) and one trajectory CSV per run
(``roll_<way>_sigma<deg>.csv``, header ``name [unit]``).

``--preset levin-katz`` runs the free-to-roll test of Levin & Katz (J. Aircraft 21(1), 1984)
instead: the 76 deg (AR 1) and the 80 deg (AR 0.705) deltas on a heavy rig (the reduced roll
frequency near Eq. (1)'s quasi-steady range), released at 5 deg, each way, into
``--out``/``<wing>``; in the experiment only the 80 deg wing rocked.  Options given on the
command line override the preset's.

Exit status 0 on success, 2 on bad input, 3 when a VLM run diverges.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

import flightsim as fs
import vlm
from flightsim.arguments import build_tables_from_args

from . import figures
from ._cli import scenario_main, write_summary
from ._reference import PAPER_SIGMA_DEG
from ._roll import add_table_arguments, analyse_roll, check_release, check_release_args

#: Named presets: the wings of a published free-to-roll test, each run as the scenario with
#: these defaults into its own sub-folder of --out.
PRESETS = {
    "levin-katz": {  # Levin & Katz, J. Aircraft 21(1), 1984: only the 80 deg wing rocked
        "ar1-76deg": {
            "aspect_ratio": 1.0,
            "inertia": 0.05,
            "sigma_deg": [20.0, 25.0, 30.0],
            "table_sigma_deg": [20.0, 25.0, 30.0, 35.0],
        },
        "ar0.705-80deg": {
            "aspect_ratio": 0.7053,
            "inertia": 0.036,
            "sigma_deg": [30.0, 35.0],
            "table_sigma_deg": [25.0, 30.0, 35.0, 40.0],  # its rock reaches 40-55 deg of roll
            "table_psi_deg": [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0, 60.0],
        },
    },
}
#: Settings every wing of a preset shares: release, length, heavy-rig coupling, the tables' psi.
PRESET_COMMON = {
    "phi0_deg": 5.0,
    "travel": 120.0,
    "coupling": "explicit",
    "table_psi_deg": [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0],
}


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.wing_rock", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("wing-rock-output"), help="output folder")
    p.add_argument("--sigma-deg", type=float, nargs="+", default=list(PAPER_SIGMA_DEG), help="sting angles, deg")
    p.add_argument("--phi0-deg", type=float, default=10.0, help="release roll angle, deg")
    p.add_argument("--speed", type=float, default=15.0, help="tunnel speed, m/s")
    p.add_argument("--travel", type=float, default=30.0, help="chords travelled after the release")
    p.add_argument("--damping", type=float, default=0.0, help="bearing damping of the rig, N m s")
    p.add_argument(
        "--inertia",
        type=float,
        default=None,
        help="roll inertia of the rig, kg m^2 (default the aircraft's Ixx; a heavier model rolls at a "
        "lower reduced frequency, nearer Eq. (1)'s quasi-steady range)",
    )
    p.add_argument("--last-fraction", type=float, default=0.5, help="part of the history classified")
    p.add_argument("--no-coupled", action="store_true", help="table model only")
    p.add_argument(
        "--coupling",
        choices=("iterated", "explicit"),
        default="iterated",
        help="coupled mode's hand-off: sub-iterated (default; needed by the light model, whose "
        "coupling strength mu is 1.8) or explicit (enough for mu < 1/3, e.g. with --inertia)",
    )
    p.add_argument("--repeats", type=int, default=3, help="timed repeats of each table run (after compiling)")
    p.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default=None,
        help="run a published free-to-roll test instead (levin-katz: the 76 and 80 deg deltas, "
        "one sub-folder of --out each; a few minutes); options given override the preset's",
    )
    add_table_arguments(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def _check_args(args) -> None:
    check_release_args(args)
    if args.repeats < 1:
        raise ValueError(f"--repeats must be >= 1, got {args.repeats}")


def _figure(path, results, phi0_deg):
    n = len(results)
    fig, axes = figures.subplots(n, 1, figsize=(7.0, 2.4 * n), sharex=True, squeeze=False)
    for ax, r in zip(axes[:, 0], results):
        for way, style in (("table", "-"), ("coupled", "--")):
            if way in r:
                h = r[way]["history"]
                c = r[way]["analysis"]
                ax.plot(
                    h["travel"],
                    np.degrees(h["phi_r"]),
                    style,
                    lw=1.0,
                    label=f"{way}: {c['classification']}, last peaks {c['amplitude_deg']:.2g} deg, "
                    + (f"{c['frequency_hz']:.3g} Hz" if c["frequency_hz"] is not None else "no oscillation"),
                )
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.set_ylabel("roll angle phi_r, deg")
        ax.set_title(f"sigma = {r['sigma_deg']:g} deg, released at {phi0_deg:g} deg", fontsize=9)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("chords travelled, U t / c")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _history(run) -> dict:
    return {"travel": np.asarray(run.travel), "time": np.asarray(run.time), "phi_r": np.asarray(run.states[:, 0])}


def run(args) -> dict:
    """Run the scenario (module docstring); returns the summary written to ``wing_rock.json``."""
    _check_args(args)
    progress = not args.no_progress
    t0 = time.perf_counter()
    wing, tables = build_tables_from_args(args, progress)
    t_build = time.perf_counter() - t0
    check_release(args.sigma_deg, args.phi0_deg, tables)
    args.out.mkdir(parents=True, exist_ok=True)
    aircraft = fs.default_aircraft(args.aspect_ratio)
    table = fs.TableAero(tables, aircraft)
    separation = not args.attached
    x0_phi = math.radians(args.phi0_deg)
    results = []
    from tqdm import tqdm

    for sigma_deg in tqdm(args.sigma_deg, desc="wing rock", unit="sigma", disable=not progress):
        rig = fs.free_to_roll(
            aircraft, sigma=math.radians(sigma_deg), speed=args.speed, damping=args.damping, inertia=args.inertia
        )
        x0 = rig.initial_state(x0_phi, 0.0)
        r = {"sigma_deg": sigma_deg}
        # table: compile once (timed), then the timed repeats on the same system
        options = fs.IntegrationOptions(method="rk4")
        t1 = time.perf_counter()
        system = fs.FlightSystem(rig, table)
        tr = fs.simulate(system, None, x0, travel=args.travel, options=options)
        first = time.perf_counter() - t1
        times = []
        for _ in range(args.repeats):
            t1 = time.perf_counter()
            tr = fs.simulate(system, None, x0, travel=args.travel, options=options)
            times.append(time.perf_counter() - t1)
        tr.to_csv(args.out / f"roll_table_sigma{sigma_deg:g}.csv")
        r["table"] = {
            "history": _history(tr),
            "wall_time_s": float(np.median(times)),
            "wall_time_first_s": first,
            "status": tr.status,
            "event": tr.event,
            "message": tr.message,
            "analysis": analyse_roll(tr.time, tr.states[:, 0], last_fraction=args.last_fraction, event=tr.event),
        }
        if not args.no_coupled:
            block = fs.CoupledVLMAero(wing, aircraft, separation=separation, speed=args.speed)
            t1 = time.perf_counter()
            cr = fs.simulate(rig, block, x0, travel=args.travel, coupling=fs.CouplingOptions(scheme=args.coupling))
            wall = time.perf_counter() - t1
            if cr.status == -1:
                raise vlm.VLMDivergenceError(f"coupled run at sigma {sigma_deg:g} deg failed: {cr.message}")
            cr.to_csv(args.out / f"roll_coupled_sigma{sigma_deg:g}.csv")
            # the coupled samples start at t_1 = h; put the release in front for the analysis
            t_c = np.concatenate([[0.0], cr.time])
            phi_c = np.concatenate([[x0_phi], cr.states[:, 0]])
            r["coupled"] = {
                "history": {"travel": t_c * args.speed / aircraft.chord, "time": t_c, "phi_r": phi_c},
                "wall_time_s": wall,
                "status": cr.status,
                "event": cr.event,
                "message": cr.message,
                "analysis": analyse_roll(t_c, phi_c, last_fraction=args.last_fraction, event=cr.event),
            }
            r["cost_ratio_coupled_over_table"] = wall / r["table"]["wall_time_s"]
            r["cost_ratio_coupled_over_table_first"] = wall / first
        results.append(r)
    _figure(args.out / "wing_rock.png", results, args.phi0_deg)

    def clean(way):
        return {k: v for k, v in way.items() if k != "history"}

    summary = {
        "settings": {
            "sigma_deg": list(args.sigma_deg),
            "phi0_deg": args.phi0_deg,
            "speed_m_s": args.speed,
            "travel_chords": args.travel,
            "damping_N_m_s": args.damping,
            "inertia_kg_m2": args.inertia,
            "last_fraction": args.last_fraction,
            "separation": separation,
            "wing": wing.describe(),
            "aircraft": aircraft.name,
            "table_grid_deg": {"sigma": list(args.table_sigma_deg), "psi": list(args.table_psi_deg)},
            "table_method": "rk4 at c/50U (compiled)",
            "coupling": args.coupling,
        },
        "results": [
            {
                "sigma_deg": r["sigma_deg"],
                **{w: clean(r[w]) for w in ("table", "coupled") if w in r},
                **{k: r[k] for k in r if k.startswith("cost_ratio")},
            }
            for r in results
        ],
        "tables_wall_time_s": t_build,
        "wall_time_s": time.perf_counter() - t0,
        "files": ["wing_rock.json", "wing_rock.png"] + sorted(p.name for p in args.out.glob("roll_*_sigma*.csv")),
    }
    write_summary(args.out / "wing_rock.json", summary)
    return summary


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    print(f"done in {summary['wall_time_s']:.1f} s (tables {summary['tables_wall_time_s']:.1f} s)")
    for r in summary["results"]:
        parts = []
        for w in ("table", "coupled"):
            if w in r:
                a = r[w]["analysis"]
                f = f"{a['frequency_hz']:.3g} Hz" if a["frequency_hz"] is not None else "-"
                parts.append(
                    f"{w}: {a['classification']}, amplitude {a['amplitude_deg']:.3g} deg, {f}, "
                    f"{r[w]['wall_time_s']:.3g} s"
                )
        ratio = (
            f"; coupled / table {r['cost_ratio_coupled_over_table']:.0f} x"
            if "cost_ratio_coupled_over_table" in r
            else ""
        )
        print(f"  sigma {r['sigma_deg']:g} deg: " + "; ".join(parts) + ratio)


def _preset_parser(preset: str, wing: str):
    """The scenario's parser with the defaults of one wing of ``preset``."""

    def parser():
        p = _parser()
        p.set_defaults(**{**PRESET_COMMON, **PRESETS[preset][wing]})
        return p

    return parser


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence).
    With ``--preset``, one run per wing of the preset (each into ``--out``/``<wing>``)."""
    args = _parser().parse_args(argv)
    if args.preset is None:
        return scenario_main(_parser, run, _report, argv)
    argv = list(sys.argv[1:] if argv is None else argv)
    for wing in PRESETS[args.preset]:
        print(f"{args.preset}: {wing}")
        code = scenario_main(_preset_parser(args.preset, wing), run, _report, argv + ["--out", str(args.out / wing)])
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main())
